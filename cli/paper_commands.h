// CLI glue of two subcommands, kept out of cli/main.cc:
//
//   bopeval bop24 --datasets-path D --results F.csv [--out DIR]      BOP'24 6D detection
//   bopeval bop24 --datasets-path D --result-dir DIR [--results F.csv] (scores of an error tree)
//   bopeval paper --datasets-path D --results F.csv [--sym-convention paper|bop]
//                 [--targets FILE] [--auc vocap|gdrnpp]               ADD(-S), AUC (spec §7)
//
// Use from main():
//   PaperCommandArgs paper_args;
//   AddPaperCommands(app, &paper_args);            // before app.parse()
//   if (auto rc = RunPaperCommands(paper_args)) return *rc;   // after it
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bopeval {

// Options shared by the two subcommands.
struct PaperCommonArgs {
  std::string datasets_path;
  std::string out = "eval";
  int threads = 0;
  bool quiet = false;
  double rot_tol = 2e-2;
  double max_sym_disc_step = 0.01;
  std::optional<int> im_width, im_height;
  std::string sym_obj_ids;
  std::string obj_ids;  // replaces the dataset's object list (e.g. a partial dataset)
  std::string split_type;
};

struct PaperCommandArgs {
  CLI::App* bop24 = nullptr;
  CLI::App* paper = nullptr;

  PaperCommonArgs bop24_common;
  std::vector<std::string> bop24_results;
  std::string bop24_result_dir;
  std::string bop24_targets = "test_targets_bop24.json";
  bool bop24_posedetr = false;
  std::optional<int> bop24_max_estimates;
  std::string bop24_gt_from_matches;
  std::string bop24_scores_dir;
  bool bop24_no_matches = false;

  PaperCommonArgs paper_common;
  std::vector<std::string> paper_results;
  std::string paper_targets = "test_targets_bop19.json";
  std::string paper_sym_convention = "auto";
  std::string paper_auc = "vocap";
  bool paper_instances = false;
};

// Adds the `bop24` and `paper` subcommands; `args` must outlive parsing.
void AddPaperCommands(CLI::App& app, PaperCommandArgs* args);

// After app.parse(): runs the subcommand that was given and returns its exit
// code (0; 2 for bad input with one line "bopeval: error: FILE:LINE: field
// 'F': ..." on stderr; 3 for an internal error), or nullopt when neither of
// these subcommands was selected.
std::optional<int> RunPaperCommands(const PaperCommandArgs& args);

}  // namespace bopeval

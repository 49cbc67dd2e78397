// `bopeval ablate`: runs every variant of an ablation config (ablation/ablation.h,
// data_specs/ablation.md), scores each with the BOP'19 protocol and writes one report with
// the variants side by side.
//
//   bopeval ablate CONFIG.json [--out DIR] [--threads N] [--quiet] [--no-timestamp]
//                  [--format html,md,tex,json]
//
// writes DIR/results/<variant>_<dataset>-<split>.csv, DIR/eval/<variant>_<dataset>-<split>/
// and DIR/report/. Exit codes: 0 = written, 2 = bad input (one line naming the file and
// field), 3 = internal error.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace bopeval {

struct AblateCommandArgs {
  std::string config;
  std::string out = "ablation";
  int threads = 0;
  bool quiet = false;
  bool no_timestamp = false;
  std::string formats = "html,md,tex,json";
};

// Adds the `ablate` subcommand to app; its values land in *args (which must outlive parsing).
CLI::App* AddAblateCommand(CLI::App* app, AblateCommandArgs* args);

// Runs it; prints one line per variant (AR_VSD, AR_MSSD, AR_MSPD, AR) and the report folder
// on stdout. Returns the exit code.
int RunAblateCommand(const AblateCommandArgs& args);

}  // namespace bopeval

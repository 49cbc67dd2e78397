// bopeval: score 6D pose estimates exactly like bop_toolkit.
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "cli/ablate_command.h"
#include "cli/cli_util.h"
#include "cli/gt_info_command.h"
#include "cli/paper_commands.h"
#include "cli/report_commands.h"
#include "cli/run_command.h"
#include "cli/synth_command.h"
#include "core/input_error.h"
#include "dataset/json_io.h"
#include "eval/bop19.h"

namespace bopeval {
namespace {

struct CommonArgs {
  std::string datasets_path;
  std::string out = "eval";
  std::string errors = "vsd,mssd,mspd";
  std::string targets = "test_targets_bop19.json";
  int threads = 0;
  bool quiet = false;
  int n_top = -1;
  double visib_gt_min = -1;
  double rot_tol = 2e-2;
  double max_sym_disc_step = 0.01;
  std::optional<double> vsd_delta;
  std::optional<int> im_width, im_height;
  std::string sym_obj_ids;
  std::string split_type;
};

std::vector<int> ParseIntList(const std::string& s) {
  std::vector<int> v;
  size_t p = 0;
  while (p < s.size()) {
    size_t c = s.find(',', p);
    const std::string tok = s.substr(p, c == std::string::npos ? std::string::npos : c - p);
    if (!tok.empty()) v.push_back(std::stoi(tok));
    if (c == std::string::npos) break;
    p = c + 1;
  }
  return v;
}

void AddCommon(CLI::App* app, CommonArgs* a, bool errors_default_all = false) {
  app->add_option("--datasets-path", a->datasets_path, "Folder holding the BOP datasets")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--out", a->out, "Output folder (bop_toolkit's eval_path)")
      ->capture_default_str();
  app->add_option("--errors", a->errors,
                  "Comma-separated error types: vsd,mssd,mspd,ad,add,adi,re,te,proj")
      ->capture_default_str();
  (void)errors_default_all;
  app->add_option("--targets-filename", a->targets, "Targets file in the dataset folder")
      ->capture_default_str();
  app->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
  app->add_flag("--quiet,-q", a->quiet, "No progress line on stderr");
  app->add_option("--n-top", a->n_top, "Estimates per target: -1 = inst_count, 0 = all")
      ->capture_default_str();
  app->add_option("--visib-gt-min", a->visib_gt_min, "Minimum GT visibility (-1 = BOP'19 rule)")
      ->capture_default_str();
  app->add_option("--rotation-tolerance", a->rot_tol,
                  "Max |R^T R - I| element accepted as a rotation")
      ->capture_default_str();
  app->add_option("--max-sym-disc-step", a->max_sym_disc_step,
                  "Discretisation step of continuous symmetries (rad)")
      ->capture_default_str();
  app->add_option("--vsd-delta", a->vsd_delta, "VSD misalignment tolerance (mm) override");
  app->add_option("--im-width", a->im_width, "Image width override (unknown datasets)");
  app->add_option("--im-height", a->im_height, "Image height override (unknown datasets)");
  app->add_option("--sym-obj-ids", a->sym_obj_ids,
                  "Comma-separated symmetric object ids for 'ad' (override)");
  app->add_option("--split-type", a->split_type, "Split type override (e.g. primesense)");
}

EvalOptions ToOptions(const CommonArgs& a) {
  EvalOptions o;
  o.datasets_path = a.datasets_path;
  o.out_dir = a.out;
  o.errors = ParseErrorTypes(a.errors);
  o.targets_filename = a.targets;
  o.n_top = a.n_top;
  o.visib_gt_min = a.visib_gt_min;
  o.vsd_delta = a.vsd_delta;
  o.csv.rotation_tolerance = a.rot_tol;
  o.symmetry.max_sym_disc_step = a.max_sym_disc_step;
  o.quiet = a.quiet;
  o.overrides.im_width = a.im_width;
  o.overrides.im_height = a.im_height;
  if (!a.sym_obj_ids.empty()) o.overrides.symmetric_obj_ids = ParseIntList(a.sym_obj_ids);
  if (!a.split_type.empty()) o.overrides.split_type = a.split_type;
  return o;
}

void PrintSummary(const EvalSummary& s) {
  std::printf("%s\n", s.result_name.c_str());
  for (const ErrorTypeScores& t : s.types) {
    std::printf("  AR_%-5s %.6f\n", ErrorTypeName(t.type).c_str(), t.average_recall);
  }
  const Json j = s.Bop19Json();
  if (j.contains("bop19_average_recall"))
    std::printf("  AR       %.6f\n", j["bop19_average_recall"].get<double>());
  std::printf("  time/im  %s s\n", PyFloatRepr(s.average_time_per_image).c_str());
  std::printf("  -> %s\n", (s.result_dir / "scores_bop19.json").c_str());
}

}  // namespace
}  // namespace bopeval

int main(int argc, char** argv) {
  using namespace bopeval;
  CLI::App app{"bopeval: BOP 6D pose evaluation, numerically identical to bop_toolkit"};
  app.set_version_flag("--version", std::string(BOPEVAL_VERSION));
  app.require_subcommand(1);

  CommonArgs eval_args, err_args, score_args;
  std::vector<std::string> eval_results, err_results;
  std::string score_dir, score_results;

  CLI::App* eval = app.add_subcommand("eval", "Errors + scores + BOP'19 average recalls");
  AddCommon(eval, &eval_args);
  eval->add_option("--results", eval_results, "Results CSV(s): METHOD_DATASET-SPLIT.csv")
      ->required()
      ->check(CLI::ExistingFile);

  CLI::App* errs = app.add_subcommand("errors", "The errors stage only (errors_*.json files)");
  AddCommon(errs, &err_args);
  errs->add_option("--results", err_results, "Results CSV(s)")
      ->required()
      ->check(CLI::ExistingFile);

  CLI::App* scores =
      app.add_subcommand("scores", "Scores from an existing error tree (ours or bop_toolkit's)");
  AddCommon(scores, &score_args);
  scores
      ->add_option("--result-dir", score_dir,
                   "Folder <out>/<result_name> holding error=... folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  scores->add_option("--results", score_results, "Results CSV, to read per-image times from")
      ->check(CLI::ExistingFile);

  const auto gt_info = AddGtInfoCommand(app);
  PaperCommandArgs paper_args;
  AddPaperCommands(app, &paper_args);
  SynthCommand synth(&app);
  const auto report_cmds = AddReportCommands(&app);
  RunCommandArgs run_args;
  CLI::App* run_cmd = AddRunCommand(&app, &run_args);
  AblateCommandArgs ablate_args;
  CLI::App* ablate_cmd = AddAblateCommand(&app, &ablate_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  auto run = [&](const CommonArgs& a, auto&& body) -> int {
    const auto limit = LimitThreads(a.threads);
    return GuardedRun([&] {
      body(ToOptions(a));
      return 0;
    });
  };

  if (const int rc = RunGtInfoCommand(*gt_info); rc >= 0) return rc;
  if (auto rc = RunPaperCommands(paper_args)) return *rc;
  if (auto rc = RunReportCommands(*report_cmds)) return *rc;
  if (*run_cmd) return RunRunCommand(run_args);
  if (*ablate_cmd) return RunAblateCommand(ablate_args);
  if (synth.selected()) return synth.Run();
  if (*eval) {
    return run(eval_args, [&](const EvalOptions& o) {
      for (const auto& csv : eval_results) PrintSummary(RunEval(csv, o));
    });
  }
  if (*errs) {
    return run(err_args, [&](const EvalOptions& o) {
      for (const auto& csv : err_results)
        for (const auto& d : RunErrors(csv, o)) std::printf("%s\n", d.c_str());
    });
  }
  if (*scores) {
    return run(score_args, [&](EvalOptions o) {
      if (!score_results.empty()) o.times_csv = score_results;
      PrintSummary(RunScores(score_dir, o));
    });
  }
  return 0;
}

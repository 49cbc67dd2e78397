#include "cli/run_command.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>

#include "cli/cli_util.h"
#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "eval/bop19.h"
#include "model_runner/driver.h"
#include "model_runner/registry.h"

namespace bopeval {

CLI::App* AddRunCommand(CLI::App* app, RunCommandArgs* a) {
  CLI::App* run = app->add_subcommand(
      "run", "Run a pose estimator (csv, command, mrcnet or a plugin's) on detections -> CSV");
  run->add_option("--runner", a->runner, "Runner name: csv, command, mrcnet, or a plugin's")
      ->required();
  run->add_option("--datasets-path", a->datasets_path, "Folder holding the BOP datasets")
      ->required()
      ->check(CLI::ExistingDirectory);
  run->add_option("--dataset", a->dataset, "BOP dataset name (lmo, tless, ycbv, itodd, ...)")
      ->required();
  run->add_option("--split", a->split, "Split")->capture_default_str();
  run->add_option("--split-type", a->split_type, "Split type override (e.g. primesense)");
  run->add_option("--detections", a->detections,
                  "BOP'22 default detections JSON (scene_id, image_id, category_id, score, bbox)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--model", a->model,
                  "Runner model: mrcnet = export folder (model.json), csv = predictions CSV");
  run->add_option("--tta", a->tta, "Test-time augmentation (4 in-plane rotations): on|off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  run->add_option("--out", a->out, "Output CSV (default <runner>[-ttaoff]_<dataset>-<split>.csv)");
  run->add_flag("--eval", a->eval, "Score the CSV with the BOP'19 protocol afterwards");
  run->add_option("--eval-out", a->eval_out, "Output folder of --eval")->capture_default_str();
  run->add_option("--errors", a->errors, "Error types of --eval")->capture_default_str();
  run->add_option("--plugin", a->plugins, "Runner plugin (shared library), repeatable")
      ->check(CLI::ExistingFile);
  run->add_option("--option", a->options, "Runner option key=value, repeatable");
  run->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
  run->add_flag("--quiet,-q", a->quiet, "No progress line on stderr");
  run->add_flag("--skip-other-objects", a->skip_other_objects,
                "Drop detections of objects that are not the dataset's (official MRC-Net "
                "behaviour; default: error)");
  return run;
}

namespace {

int RunImpl(const RunCommandArgs& a) {
  const auto limit = LimitThreads(a.threads);
  RunnerRegistry registry;
  RegisterBuiltinRunners(&registry);
  for (const std::string& p : a.plugins) LoadRunnerPlugin(p, &registry);

  RunOptions o;
  o.datasets_path = a.datasets_path;
  o.dataset = a.dataset;
  o.split = a.split;
  o.split_type = a.split_type;
  o.detections = a.detections;
  o.model = a.model;
  o.tta = a.tta == "on";
  o.threads = a.threads;
  o.quiet = a.quiet;
  o.skip_other_objects = a.skip_other_objects;
  for (const std::string& kv : a.options) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("--option expects key=value, got '" + kv + "'");
    o.options[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  std::unique_ptr<PoseRunner> runner = registry.Create(a.runner);
  const RunSummary s = RunPoseRunner(runner.get(), o);

  std::filesystem::path out = a.out;
  if (out.empty())
    out = fmt::format("{}{}_{}-{}.csv", a.runner, o.tta ? "" : "-ttaoff", a.dataset, a.split);
  WriteFileAtomic(out, ResultsCsvText(s.estimates));
  if (!a.quiet && s.skipped_detections > 0)
    std::fprintf(stderr, "run: skipped %d detections of other objects\n", s.skipped_detections);
  std::printf("%s: %zu estimates, %d images, %d detections, %.3f s (%.3f s/image)\n", out.c_str(),
              s.estimates.size(), s.num_images, s.num_detections, s.total_time_s,
              s.num_images ? s.total_time_s / s.num_images : 0.0);
  if (a.eval) {
    EvalOptions eo;
    eo.datasets_path = a.datasets_path;
    eo.out_dir = a.eval_out;
    eo.errors = ParseErrorTypes(a.errors);
    eo.quiet = a.quiet;
    if (!a.split_type.empty()) eo.overrides.split_type = a.split_type;
    const EvalSummary es = RunEval(out, eo);
    std::printf("%s\n", es.result_name.c_str());
    for (const ErrorTypeScores& t : es.types)
      std::printf("  AR_%-5s %.6f\n", ErrorTypeName(t.type).c_str(), t.average_recall);
    const Json j = es.Bop19Json();
    if (j.contains("bop19_average_recall"))
      std::printf("  AR       %.6f\n", j["bop19_average_recall"].get<double>());
    std::printf("  -> %s\n", (es.result_dir / "scores_bop19.json").c_str());
  }
  return 0;
}

}  // namespace

int RunRunCommand(const RunCommandArgs& a) {
  return GuardedRun([&] { return RunImpl(a); });
}

}  // namespace bopeval

// `bopeval run`: runs a pose-estimation runner over a detections file and writes a BOP'19
// results CSV (optionally scoring it with `--eval`).
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "core/names.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "eval/bop19.h"
#include "model_runner/driver.h"
#include "model_runner/registry.h"

namespace bopeval {
namespace {

// The command line's values; the runner's part is bound into a RunOptions directly.
struct RunArgs {
  RunOptions run;  // datasets_path, dataset, split, split_type, detections, model, options
  std::string runner;
  std::string tta = "on";
  std::string out;  // default: <runner>[-ttaoff]_<dataset>-<split>.csv
  bool eval = false;
  std::string eval_out = "eval";
  std::string errors = "vsd,mssd,mspd";
  std::vector<std::string> plugins;
  std::vector<std::string> options;  // key=value
};

// The same file (a link or another spelling of it included), or the same path once made
// absolute where `a` does not exist yet.
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (a.empty() || b.empty()) return false;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(fs::absolute(a), ec) == fs::weakly_canonical(fs::absolute(b), ec);
}

// --out (and its parts folder) must not be one of the run's inputs: writing it would replace
// the input (before or after the runner read it).
void CheckOutputIsNoInput(const std::filesystem::path& out, const RunOptions& o,
                          const std::vector<std::string>& plugins) {
  std::vector<std::pair<std::string, std::filesystem::path>> inputs = {
      {"--model", o.model}, {"--detections", o.detections}};
  for (const std::string& p : plugins) inputs.push_back({"--plugin", p});
  for (const auto& [flag, path] : inputs) {
    if (SameFile(out, path))
      throw std::invalid_argument(fmt::format(
          "--out: '{}' is the {} file (an input); name another output", out.string(), flag));
    if (SameFile(out.string() + ".parts", path))
      throw std::invalid_argument(
          fmt::format("--out: its parts folder '{}.parts' is the {} input", out.string(), flag));
  }
  if (std::filesystem::is_directory(out))
    throw std::invalid_argument(
        fmt::format("--out: '{}' is a folder; name the output CSV", out.string()));
}

class RunCommand : public Command {
 public:
  explicit RunCommand(CLI::App* parent)
      : Command(parent, "run",
                "Run a pose estimator (csv, command, mrcnet, clf-ceiling or a plugin's) on "
                "detections -> CSV") {
    app_->add_option("--runner", a_.runner,
                     "Runner name: csv, command, mrcnet, clf-ceiling, or a plugin's")
        ->required();
    AddDatasetsPathOption(app_, &a_.run.datasets_path);
    app_->add_option("--dataset", a_.run.dataset, "BOP dataset name (lmo, tless, ycbv, itodd, ...)")
        ->required();
    app_->add_option("--split", a_.run.split, "Split")->capture_default_str();
    app_->add_option("--split-type", a_.run.split_type, "Split type override (e.g. primesense)");
    app_->add_option(
            "--detections", a_.run.detections,
            "BOP'22 default detections JSON (scene_id, image_id, category_id, score, bbox)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--model", a_.run.model,
                     "Runner model: mrcnet = export folder (model.json), clf-ceiling = optional "
                     "export folder (its grids), csv = predictions CSV");
    app_->add_option("--tta", a_.tta, "Test-time augmentation (4 in-plane rotations): on|off")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    app_->add_option("--out", a_.out,
                     "Output CSV (default <runner>[-ttaoff]_<dataset>-<split>.csv)");
    app_->add_flag("--eval", a_.eval, "Score the CSV with the BOP'19 protocol afterwards");
    app_->add_option("--eval-out", a_.eval_out, "Output folder of --eval")->capture_default_str();
    app_->add_option("--errors", a_.errors, "Error types of --eval")->capture_default_str();
    app_->add_option("--plugin", a_.plugins, "Runner plugin (shared library), repeatable")
        ->check(CLI::ExistingFile);
    app_->add_option("--option", a_.options,
                     "Runner option key=value, repeatable (mrcnet: stage=1|2, "
                     "persp_correction=on|off, fov_mode=official|training, backend=opencv|torch; "
                     "clf-ceiling: K=576|1944|4608, input_size, xy_cells, depth_bins, "
                     "depth_range=near,far; command: command, out)");
    AddThreadsAndQuiet();
    app_->add_flag("--skip-other-objects", a_.run.skip_other_objects,
                   "Drop detections of objects that are not the dataset's (official MRC-Net "
                   "behaviour; default: error)");
    AddShardOptions();
  }

 private:
  int Execute() override {
    RunOptions o = a_.run;
    o.tta = a_.tta == "on";
    o.threads = threads_;
    o.quiet = quiet_;
    for (const std::string& kv : a_.options) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument("--option expects key=value, got '" + kv + "'");
      o.options[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    if (a_.out.empty()) {  // the default output name is built from these
      for (const auto& [flag, value] : {std::pair{"--dataset", o.dataset}, {"--split", o.split}})
        if (const std::string p = NamePartProblem(value); !p.empty())
          throw std::invalid_argument(fmt::format("{}: {} (or name the file with --out)", flag, p));
    }
    const std::optional<ShardRun> shard = ShardRunOf();
    const std::optional<std::filesystem::path> merge = MergeParts();
    std::filesystem::path out = a_.out;
    if (out.empty())
      out = fmt::format("{}{}_{}-{}.csv", a_.runner, o.tta ? "" : "-ttaoff", o.dataset, o.split);
    // --eval's options and the CSV's name checked before the runner runs (nothing written yet).
    std::optional<EvalOptions> eval;
    if (a_.eval) {
      EvalOptions& eo = eval.emplace();
      eo.input.datasets_path = o.datasets_path;
      eo.out_dir = a_.eval_out;
      eo.errors = ParseErrorTypes(a_.errors);
      eo.quiet = quiet_;
      if (!o.split_type.empty()) eo.input.overrides.split_type = o.split_type;
      eo.Check();
      ParseResultFileName(out);
    }
    CheckOutputIsNoInput(out, o, a_.plugins);
    RunSummary s;
    if (merge) {  // the rows of the parts, the runner not even configured (nor its plugins loaded)
      s = MergeRunParts(LoadPartSet(*merge), o);
    } else {
      RunnerRegistry registry;
      RegisterBuiltinRunners(&registry);
      for (const std::string& p : a_.plugins) LoadRunnerPlugin(p, &registry);
      if (shard) o.shard = shard->shard;
      std::unique_ptr<PoseRunner> runner = registry.Create(a_.runner);
      s = RunPoseRunner(runner.get(), o);
    }
    if (shard) {  // the part; `bopeval merge` writes the CSV (and runs --eval)
      const std::filesystem::path part =
          std::filesystem::path(out.string() + ".parts") / ShardPartName(shard->shard);
      WriteRunPart(s, part, *shard, o.detections);
      std::printf("%s: %zu estimates, %d images, %d detections, %.3f s\n", part.c_str(),
                  s.estimates.size(), s.num_images, s.num_detections, s.total_time_s);
      return 0;
    }
    RemoveStaleTemporaries(out.has_parent_path() ? out.parent_path() : ".");
    WriteFileAtomic(out, ResultsCsvText(s.estimates));
    if (!quiet_ && s.skipped_detections > 0)
      std::fprintf(stderr, "run: skipped %d detections of other objects\n", s.skipped_detections);
    std::printf("%s: %zu estimates, %d images, %d detections, %.3f s (%.3f s/image)\n", out.c_str(),
                s.estimates.size(), s.num_images, s.num_detections, s.total_time_s,
                s.num_images ? s.total_time_s / s.num_images : 0.0);
    if (eval) PrintEvalSummary(RunEval(out, *eval));
    return 0;
  }

  RunArgs a_;
};

}  // namespace

void AddRunCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<RunCommand>(app));
}

}  // namespace bopeval

// `bopeval eval`, `bopeval errors` and `bopeval scores`: the BOP'19 protocol (eval/bop19.h).
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "eval/bop19.h"

namespace bopeval {
namespace {}  // namespace

void PrintEvalSummary(const EvalSummary& s) {
  std::printf("%s\n", s.result_name.c_str());
  for (const ErrorTypeScores& t : s.types) {
    std::printf("  AR_%-5s %s\n", ErrorTypeName(t.type).c_str(),
                ConsoleNumber(t.average_recall).c_str());
  }
  const Json j = s.Bop19Json();
  if (j.contains("bop19_average_recall"))
    std::printf("  AR       %s\n", ConsoleNumber(j["bop19_average_recall"].get<double>()).c_str());
  if (s.average_time_per_image >= 0)
    std::printf("  time/im  %s s\n", ConsoleNumber(s.average_time_per_image).c_str());
  std::printf("  -> %s\n", (s.result_dir / "scores_bop19.json").c_str());
}

namespace {

// The options that eval, errors and scores share.
class Bop19Command : public Command {
 protected:
  Bop19Command(CLI::App* parent, const std::string& name, const std::string& description)
      : Command(parent, name, description) {
    AddDatasetOptions(app_, &dataset_);
    app_->add_option("--out", out_,
                     name == "scores" ? "Output folder: scores go to OUT/<result_name>/ (default: "
                                        "into --result-dir)"
                                      : "Output folder (bop_toolkit's eval_path)")
        ->capture_default_str();
    app_->add_option("--errors", errors_,
                     "Comma-separated error types: vsd,mssd,mspd,ad,add,adi,re,te,proj")
        ->capture_default_str();
    AddThreadsAndQuiet();
    app_->add_option("--n-top", n_top_, "Estimates per target: -1 = inst_count, 0 = all")
        ->capture_default_str();
    app_->add_option("--visib-gt-min", visib_gt_min_, "Minimum GT visibility (-1 = BOP'19 rule)")
        ->capture_default_str();
    app_->add_option("--vsd-delta", vsd_delta_, "VSD misalignment tolerance (mm) override");
  }

  // eval and errors with --shard: shard K's part of the errors (merged by `bopeval merge`).
  int RunShard(const std::vector<std::string>& results) {
    EvalOptions o = Options();
    o.shard = ShardRunOf();
    CheckOneResultsFile(results.size());
    for (const auto& d : RunErrors(results.front(), o)) std::printf("%s\n", d.c_str());
    return 0;
  }

  EvalOptions Options() const {
    EvalOptions o;
    o.input = dataset_.Resolve();
    o.out_dir = out_;
    o.errors = ParseErrorTypes(errors_);
    o.n_top = n_top_;
    o.visib_gt_min = visib_gt_min_;
    o.vsd_delta = vsd_delta_;
    o.quiet = quiet_;
    o.merge_parts = MergeParts();
    return o;  // RunEval / RunErrors / RunScores check it first
  }

 private:
  DatasetArgs dataset_;
  std::string out_ = "eval";
  std::string errors_ = "vsd,mssd,mspd";
  int n_top_ = -1;
  double visib_gt_min_ = -1;
  std::optional<double> vsd_delta_;
};

class EvalCommand : public Bop19Command {
 public:
  explicit EvalCommand(CLI::App* parent)
      : Bop19Command(parent, "eval", "Errors + scores + BOP'19 average recalls") {
    app_->add_option("--results", results_, "Results CSV(s): METHOD_DATASET-SPLIT.csv")
        ->required()
        ->check(CLI::ExistingFile);
    AddShardOptions();
  }

 private:
  int Execute() override {
    if (ShardRunOf()) return RunShard(results_);
    CheckOneResultsFile(results_.size());
    const EvalOptions o = Options();
    o.Check();
    ForEachResultsFile(results_, o.input,
                       [&](const std::string& csv) { PrintEvalSummary(RunEval(csv, o)); });
    return 0;
  }
  std::vector<std::string> results_;
};

class ErrorsCommand : public Bop19Command {
 public:
  explicit ErrorsCommand(CLI::App* parent)
      : Bop19Command(parent, "errors", "The errors stage only (errors_*.json files)") {
    app_->add_option("--results", results_, "Results CSV(s)")->required()->check(CLI::ExistingFile);
    AddShardOptions();
  }

 private:
  int Execute() override {
    if (ShardRunOf()) return RunShard(results_);
    CheckOneResultsFile(results_.size());
    const EvalOptions o = Options();
    o.Check();
    ForEachResultsFile(results_, o.input, [&](const std::string& csv) {
      for (const auto& d : RunErrors(csv, o)) std::printf("%s\n", d.c_str());
    });
    return 0;
  }
  std::vector<std::string> results_;
};

class ScoresCommand : public Bop19Command {
 public:
  explicit ScoresCommand(CLI::App* parent)
      : Bop19Command(parent, "scores",
                     "Scores from an existing error tree (ours or bop_toolkit's)") {
    app_->add_option("--result-dir", result_dir_,
                     "Folder <out>/<result_name> holding error=... folders")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--results", results_, "Results CSV, to read per-image times from")
        ->check(CLI::ExistingFile);
  }

 private:
  int Execute() override {
    EvalOptions o = Options();
    if (!results_.empty()) o.times_csv = results_;
    // Without --out the scores go next to the errors (the result folder), as before.
    if (app_->count("--out") > 0) o.scores_out_dir = o.out_dir;
    PrintEvalSummary(RunScores(result_dir_, o));
    return 0;
  }
  std::string result_dir_, results_;
};

}  // namespace

void AddEvalCommands(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<EvalCommand>(app));
  commands->push_back(std::make_unique<ErrorsCommand>(app));
  commands->push_back(std::make_unique<ScoresCommand>(app));
}

}  // namespace bopeval

// `bopeval bop24` (BOP'24 6D detection mAP, eval/bop24.h) and `bopeval paper` (ADD(-S)
// recall and AUC, eval/paper_metrics.h).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "eval/bop24.h"
#include "eval/paper_metrics.h"

namespace bopeval {
namespace {

void PrintBop24(const Bop24Summary& s) {
  std::printf("%s\n", s.result_name.c_str());
  const Json j = s.Bop24Json();
  for (auto it = j.begin(); it != j.end(); ++it)
    std::printf("  %-30s %s\n", it.key().c_str(), ConsoleNumber(it.value().get<double>()).c_str());
  std::printf("  -> %s\n", (s.result_dir / "scores_bop24.json").c_str());
}

std::string Pct(double v) { return std::isnan(v) ? "nan" : fmt::format("{:6.2f}", 100.0 * v); }

void PrintPaper(const PaperSummary& s) {
  std::printf("%s  (AUC: %s, ADD(-S) symmetric: %s)\n", s.result_name.c_str(),
              AucVariantName(s.options.auc).c_str(),
              fmt::format("{}", fmt::join(s.symmetric_obj_ids, ",")).c_str());
  std::printf("  %-6s %6s %9s %9s %9s %9s\n", "obj", "n", "AUC ADD-S", "AUC ADD(-S)", "ADD(-S)",
              "ADD-S");
  auto row = [](const std::string& name, const PaperScores& r) {
    std::printf("  %-6s %6ld %9s %11s %9s %9s\n", name.c_str(), r.n_instances,
                Pct(r.auc_adds).c_str(), Pct(r.auc_add_s).c_str(), Pct(r.recall_add_s).c_str(),
                Pct(r.recall_adds).c_str());
  };
  for (const auto& [obj_id, r] : s.objects) row(std::to_string(obj_id), r);
  row("mean", s.mean_over_objects);
  row("all", s.all_instances);
  std::printf("  -> %s\n", s.output_path.c_str());
}

class Bop24Command : public Command {
 public:
  explicit Bop24Command(CLI::App* parent)
      : Command(parent, "bop24",
                "BOP'24 6D detection: per-image cap, mssd/mssd_mm/mspd, COCO AP, mAP") {
    DatasetOptionSet set;
    set.targets_default = "test_targets_bop24.json";
    set.targets_help = "Targets file in the dataset folder (a bop19 file is used as an image list)";
    AddDatasetOptions(app_, &dataset_, set);
    app_->add_option("--out", out_, "Output folder (bop_toolkit's eval_path)")
        ->capture_default_str();
    AddThreadsAndQuiet();
    app_->add_option("--results", results_,
                     "Results CSV(s) (METHOD_DATASET-SPLIT.csv); with --result-dir: the CSV to "
                     "read the per-image times from")
        ->check(CLI::ExistingFile);
    app_->add_option("--result-dir", result_dir_,
                     "Score an existing error tree <out>/<result_name> (error=..._ntop=0 folders)")
        ->check(CLI::ExistingDirectory);
    app_->add_flag("--posedetr", posedetr_,
                   "As eval_bop24_posedetr.py: also ad (0.1 d) and ad_mm (100 mm), pandas means");
    app_->add_option("--max-estimates-per-image", max_estimates_,
                     "Per-image cap (default 100, 200 for xyzibd)");
    app_->add_option("--gt-from-matches", gt_from_matches_,
                     "With --result-dir: read the target images' GT (obj_id, visib_fract) from "
                     "this matches_*.json instead of the dataset's scene files")
        ->check(CLI::ExistingFile);
    app_->add_option("--scores-dir", scores_dir_,
                     "With --result-dir: write the scores here instead of into the result dir");
    app_->add_flag("--no-matches", no_matches_, "Do not write matches_*.json");
    AddShardOptions();
  }

 private:
  int Execute() override {
    Bop24Options o;
    o.input = dataset_.Resolve();
    o.out_dir = out_;
    o.errors = posedetr_ ? Bop24PoseDetrErrors() : Bop24DefaultErrors();
    o.means = posedetr_ ? Bop24Means::kPandas : Bop24Means::kNumpy;
    o.max_estimates_per_image = max_estimates_;
    o.write_matches = !no_matches_;
    o.quiet = quiet_;
    o.shard = ShardRunOf();
    o.merge_parts = MergeParts();
    if (!result_dir_.empty()) {
      if (o.shard || o.merge_parts)
        throw std::invalid_argument("--shard: not with --result-dir (shard the --results run)");
      if (results_.size() > 1)
        throw std::invalid_argument("--result-dir takes at most one --results (for the times)");
      if (!results_.empty()) o.times_csv = results_.front();
      if (!gt_from_matches_.empty()) o.gt_from_matches = gt_from_matches_;
      if (!scores_dir_.empty()) o.scores_dir = scores_dir_;
      PrintBop24(ScoreBop24FromErrors(result_dir_, o));
      return 0;
    }
    if (results_.empty())
      throw std::invalid_argument("bop24 needs --results FILE.csv or --result-dir DIR");
    if (!gt_from_matches_.empty() || !scores_dir_.empty())
      throw std::invalid_argument("--gt-from-matches and --scores-dir need --result-dir");
    CheckOneResultsFile(results_.size());
    if (o.shard) {
      std::printf("%s\n", RunBop24(results_.front(), o).result_dir.c_str());
      return 0;
    }
    ForEachResultsFile(results_, o.input,
                       [&](const std::string& csv) { PrintBop24(RunBop24(csv, o)); });
    return 0;
  }

  DatasetArgs dataset_;
  std::string out_ = "eval";
  std::vector<std::string> results_;
  std::string result_dir_;
  bool posedetr_ = false;
  std::optional<int> max_estimates_;
  std::string gt_from_matches_, scores_dir_;
  bool no_matches_ = false;
};

class PaperCommand : public Command {
 public:
  explicit PaperCommand(CLI::App* parent)
      : Command(parent, "paper",
                "ADD, ADD-S, ADD(-S) recall at 0.1 d and AUC up to 10 cm (YCB-V / LM-O papers)") {
    DatasetOptionSet set;
    set.targets_flag = "--targets";
    set.targets_help =
        "Targets (BOP'19 format with inst_count): file in the dataset folder or a path, e.g. a "
        "keyframe list";
    set.symmetry = false;
    set.sym_obj_ids = false;  // the paper metrics' own list, below
    AddDatasetOptions(app_, &dataset_, set);
    app_->add_option("--out", out_, "Output folder (bop_toolkit's eval_path)")
        ->capture_default_str();
    AddThreadsAndQuiet();
    app_->add_option("--results", results_, "Results CSV(s)")->required()->check(CLI::ExistingFile);
    app_->add_option("--sym-convention", sym_convention_,
                     "Symmetric objects of ADD(-S): paper (YCB-V 13,16,19,20,21; LM-O 10,11), "
                     "bop (bop_toolkit's list) or auto (paper where known, else bop)")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "paper", "bop"}));
    app_->add_option("--sym-obj-ids", sym_obj_ids_,
                     "Comma-separated symmetric object ids (replaces the convention's list)");
    app_->add_option("--auc", auc_,
                     "AUC: vocap (YCB-Video toolbox) or gdrnpp (mean recall at 1..10 cm)")
        ->capture_default_str()
        ->check(CLI::IsMember({"vocap", "gdrnpp"}));
    app_->add_flag("--instances", instances_, "Per-instance errors in the JSON");
    AddShardOptions();
  }

 private:
  int Execute() override {
    PaperOptions o;
    o.input = dataset_.Resolve();
    o.out_dir = out_;
    o.sym_convention = ParseSymConvention(sym_convention_);
    if (!sym_obj_ids_.empty()) o.symmetric_obj_ids = ParseIdList(sym_obj_ids_, "--sym-obj-ids");
    o.auc = ParseAucVariant(auc_);
    o.write_instances = instances_;
    o.quiet = quiet_;
    o.shard = ShardRunOf();
    o.merge_parts = MergeParts();
    CheckOneResultsFile(results_.size());
    if (o.shard) {
      std::printf("%s\n", RunPaperMetrics(results_.front(), o).output_path.c_str());
      return 0;
    }
    ForEachResultsFile(results_, o.input,
                       [&](const std::string& csv) { PrintPaper(RunPaperMetrics(csv, o)); });
    return 0;
  }

  DatasetArgs dataset_;
  std::string out_ = "eval";
  std::vector<std::string> results_;
  std::string sym_convention_ = "auto";
  std::string sym_obj_ids_;
  std::string auc_ = "vocap";
  bool instances_ = false;
};

}  // namespace

void AddPaperCommands(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<Bop24Command>(app));
  commands->push_back(std::make_unique<PaperCommand>(app));
}

}  // namespace bopeval

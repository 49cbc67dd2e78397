// `bopeval report` and `bopeval compare` (reports/). Exit codes: report 0 = written,
// 2 = bad input; compare 0 = no metric dropped by more than --max-drop, 1 = some did (the
// printed table names them), 2 = bad input, runs of different datasets or splits (without
// --allow-different-data) or a metric of the base missing in the candidate; 3 = internal
// error. --json and --markdown are written whatever the verdict (not on bad input). `bopeval
// vis`: pose overlays of chosen images (0 = written, 2 = bad input).

#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/input_error.h"
#include "dataset/json_io.h"
#include "reports/compare.h"
#include "reports/overlay.h"
#include "reports/report.h"

namespace bopeval {
namespace {

std::vector<PlotFormat> ParsePlotFormats(const std::string& list) {
  std::vector<PlotFormat> out;
  size_t s = 0;
  while (s <= list.size()) {
    const size_t c = list.find(',', s);
    const std::string tok = list.substr(s, c == std::string::npos ? std::string::npos : c - s);
    if (tok == "png")
      out.push_back(PlotFormat::kPng);
    else if (tok == "pdf")
      out.push_back(PlotFormat::kPdf);
    else if (tok == "svg")
      out.push_back(PlotFormat::kSvg);
    else if (!tok.empty() && tok != "none")
      throw std::invalid_argument("unknown plot format '" + tok + "' (valid: png, pdf, svg, none)");
    if (c == std::string::npos) break;
    s = c + 1;
  }
  return out;
}

class ReportCommand : public Command {
 public:
  explicit ReportCommand(CLI::App* parent)
      : Command(parent, "report",
                "Report of eval folders: HTML, Markdown, LaTeX and JSON tables, plots, overlays") {
    app_->add_option("eval_dirs", eval_dirs_, "Eval folders OUT/<result_name> of `eval`")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--out", out_, "Report folder")->capture_default_str();
    app_->add_option("--format", formats_, "Comma-separated: html,md,tex,json")
        ->capture_default_str();
    app_->add_option("--plots", plots_, "Figure files under plots/: png,pdf,svg or none")
        ->capture_default_str();
    app_->add_option("--overlays", overlays_,
                     "Pose overlays of the N worst images per run (needs --datasets-path, "
                     "--results)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    AddDatasetsPathOption(app_, &datasets_path_, false,
                          "BOP datasets folder (normalised error histograms, overlays)");
    app_->add_option("--results", results_, "Results CSVs of the runs (for overlays)")
        ->check(CLI::ExistingFile);
    app_->add_flag("--no-timestamp", no_timestamp_,
                   "Leave out the 'Generated ...' line (byte-identical reruns)");
    app_->add_option("--label", labels_,
                     "Method name per eval folder, in their order (default: the METHOD part of "
                     "METHOD_DATASET-SPLIT)");
    app_->add_flag("--percent", percent_,
                   "Recalls and APs in % in the HTML, Markdown and LaTeX tables (JSON keeps "
                   "fractions)");
  }

 private:
  int Execute() override {
    ReportOptions o;
    o.out_dir = out_;
    o.formats = ParseReportFormats(formats_);
    o.plot_formats = ParsePlotFormats(plots_);
    o.no_timestamp = no_timestamp_;
    o.overlays = overlays_;
    o.labels = labels_;
    o.table_format.percent = percent_;
    if (!datasets_path_.empty()) o.datasets_path = datasets_path_;
    for (const std::string& r : results_) o.results_csvs.push_back(r);
    std::vector<std::filesystem::path> dirs(eval_dirs_.begin(), eval_dirs_.end());
    const ReportResult res = WriteReport(dirs, o);
    for (const Table& t : res.tables)
      if (t.id == "leaderboard" || t.id.rfind("bop19", 0) == 0 || t.id.rfind("bop24", 0) == 0 ||
          t.id.rfind("paper", 0) == 0)
        std::printf("%s",
                    (percent_ ? PlainTextTable(t, 2, "-", 100.0) : PlainTextTable(t)).c_str());
    for (const auto& f : res.files)
      if (f.parent_path() == o.out_dir) std::printf("-> %s\n", f.c_str());
    return 0;
  }

  std::vector<std::string> eval_dirs_;
  std::string out_ = "report";
  std::string formats_ = "html,md,tex,json";
  std::string plots_ = "png,pdf";
  int overlays_ = 0;
  std::string datasets_path_;
  std::vector<std::string> results_;
  bool no_timestamp_ = false;
  std::vector<std::string> labels_;
  bool percent_ = false;
};

class CompareCommand : public Command {
 public:
  explicit CompareCommand(CLI::App* parent)
      : Command(parent, "compare",
                "Compare two eval folders; exit 1 when a metric drops more than --max-drop") {
    app_->add_option("base_dir", base_dir_, "Baseline eval folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("cand_dir", cand_dir_, "Candidate eval folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--max-drop", max_drop_, "Largest allowed drop of any metric")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    app_->add_flag("--per-object", per_object_, "Compare the per-object AR too");
    app_->add_flag("--allow-different-data", allow_different_data_,
                   "Compare runs of different datasets or splits (an error otherwise)");
    app_->add_option("--json", json_,
                     "Write the comparison as JSON (metric, base, candidate, delta, verdict; "
                     "data_specs/compare_json.md)");
    app_->add_option("--markdown", markdown_, "Write a Markdown table (pull-request comment)");
  }

 private:
  int Execute() override {
    CompareOptions o;
    o.max_drop = max_drop_;
    o.per_object = per_object_;
    o.allow_different_data = allow_different_data_;
    const CompareResult r = Compare(base_dir_, cand_dir_, o);
    if (!json_.empty()) WriteFileAtomic(json_, r.ToJson().dump(1) + "\n");
    if (!markdown_.empty()) WriteFileAtomic(markdown_, r.Markdown());
    std::printf("%s", r.Text().c_str());
    if (r.missing) {
      std::fflush(stdout);
      std::fprintf(stderr, "bopeval: error: %s\n", r.MissingMessage().c_str());
      return 2;
    }
    return r.failed ? 1 : 0;
  }

  std::string base_dir_, cand_dir_;
  double max_drop_ = 0.005;
  bool per_object_ = false;
  bool allow_different_data_ = false;
  std::string json_, markdown_;
};

// Pose overlays of chosen images (bop_toolkit's vis_est_poses.py).
class VisCommand : public Command {
 public:
  explicit VisCommand(CLI::App* parent)
      : Command(parent, "vis",
                "Pose overlays of chosen images: GT and estimates of result files, one PNG each") {
    AddDatasetsPathOption(app_, &datasets_path_);
    app_->add_option("--results", results_, "Results CSV(s): METHOD_DATASET-SPLIT.csv")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--scene", scene_, "Scene id")->required();
    app_->add_option("--images", images_, "Comma-separated image ids of the scene")->required();
    app_->add_option("--objects", objects_, "Comma-separated object ids (default: all)");
    app_->add_option("--eval", eval_,
                     "Eval folder (OUT of `bopeval eval`) holding <result_name>/: errors in the "
                     "labels, missed GT in red")
        ->check(CLI::ExistingDirectory);
    app_->add_option("--targets-filename", targets_, "Targets file in the dataset folder")
        ->capture_default_str();
    app_->add_option("--out", out_, "Output folder")->capture_default_str();
  }

 private:
  int Execute() override {
    VisSelection sel;
    sel.scene_id = scene_;
    sel.im_ids = ParseIdList(images_, "--images");
    if (sel.im_ids.empty()) throw std::invalid_argument("--images: no image id given");
    sel.obj_ids = ParseIdList(objects_, "--objects");
    OverlayOptions o;
    o.targets_filename = targets_;
    for (const std::string& csv : results_) {
      std::optional<EvalRun> run;
      if (!eval_.empty()) {
        const std::string name = ParseResultFileName(csv).result_name;
        std::filesystem::path dir = std::filesystem::path(eval_) / name;
        if (std::filesystem::path(eval_).filename() == name) dir = eval_;
        LoadRunOptions lo;
        lo.datasets_path = datasets_path_;
        lo.load_errors = false;
        run = LoadEvalRun(dir, lo);
      }
      for (const OverlayImage& im :
           WriteChosenOverlays(csv, datasets_path_, out_, sel, run ? &*run : nullptr, o))
        std::printf("-> %s (%zu estimates, %zu missed GT)\n", im.file.c_str(), im.estimates.size(),
                    im.misses.size());
    }
    return 0;
  }

  std::string datasets_path_;
  std::vector<std::string> results_;
  int scene_ = 0;
  std::string images_, objects_, eval_;
  std::string targets_ = "test_targets_bop19.json";
  std::string out_ = "vis";
};

}  // namespace

void AddReportCommands(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<ReportCommand>(app));
  commands->push_back(std::make_unique<CompareCommand>(app));
  commands->push_back(std::make_unique<VisCommand>(app));
}

}  // namespace bopeval

#include "cli/report_commands.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_util.h"
#include "core/input_error.h"
#include "reports/compare.h"
#include "reports/report.h"

namespace bopeval {

struct ReportCommands {
  CLI::App* report = nullptr;
  CLI::App* compare = nullptr;
  // report
  std::vector<std::string> eval_dirs;
  std::string out = "report";
  std::string formats = "html,md,tex,json";
  std::string plots = "png,pdf";
  int overlays = 0;
  std::string datasets_path;
  std::vector<std::string> results;
  bool no_timestamp = false;
  // compare
  std::string base_dir, cand_dir;
  double max_drop = 0.005;
  bool per_object = false;
};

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

template <typename Body>
int Guarded(Body&& body) {
  return GuardedRun(body);
}

int RunReport(const ReportCommands& c) {
  ReportOptions o;
  o.out_dir = c.out;
  o.formats = ParseReportFormats(c.formats);
  o.plot_formats = ParsePlotFormats(c.plots);
  o.no_timestamp = c.no_timestamp;
  o.overlays = c.overlays;
  if (!c.datasets_path.empty()) o.datasets_path = c.datasets_path;
  for (const std::string& r : c.results) o.results_csvs.push_back(r);
  std::vector<std::filesystem::path> dirs(c.eval_dirs.begin(), c.eval_dirs.end());
  const ReportResult res = WriteReport(dirs, o);
  for (const Table& t : res.tables)
    if (t.id == "bop19" || t.id == "other_errors") std::printf("%s", PlainTextTable(t).c_str());
  for (const auto& f : res.files)
    if (f.parent_path() == o.out_dir) std::printf("-> %s\n", f.c_str());
  return 0;
}

int RunCompare(const ReportCommands& c) {
  CompareOptions o;
  o.max_drop = c.max_drop;
  o.per_object = c.per_object;
  const CompareResult r = Compare(c.base_dir, c.cand_dir, o);
  std::printf("%s", r.Text().c_str());
  return r.failed ? 1 : 0;
}

}  // namespace

std::shared_ptr<ReportCommands> AddReportCommands(CLI::App* app) {
  auto c = std::make_shared<ReportCommands>();
  c->report = app->add_subcommand(
      "report", "Report of eval folders: HTML, Markdown, LaTeX and JSON tables, plots, overlays");
  c->report->add_option("eval_dirs", c->eval_dirs, "Eval folders OUT/<result_name> of `eval`")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->report->add_option("--out", c->out, "Report folder")->capture_default_str();
  c->report->add_option("--format", c->formats, "Comma-separated: html,md,tex,json")
      ->capture_default_str();
  c->report->add_option("--plots", c->plots, "Figure files under plots/: png,pdf,svg or none")
      ->capture_default_str();
  c->report
      ->add_option("--overlays", c->overlays,
                   "Pose overlays of the N worst images per run (needs --datasets-path, "
                   "--results)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->report
      ->add_option("--datasets-path", c->datasets_path,
                   "BOP datasets folder (normalised error histograms, overlays)")
      ->check(CLI::ExistingDirectory);
  c->report->add_option("--results", c->results, "Results CSVs of the runs (for overlays)")
      ->check(CLI::ExistingFile);
  c->report->add_flag("--no-timestamp", c->no_timestamp,
                      "Leave out the 'Generated ...' line (byte-identical reruns)");

  c->compare = app->add_subcommand(
      "compare", "Compare two eval folders; exit 1 when a metric drops more than --max-drop");
  c->compare->add_option("base_dir", c->base_dir, "Baseline eval folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->compare->add_option("cand_dir", c->cand_dir, "Candidate eval folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->compare->add_option("--max-drop", c->max_drop, "Largest allowed drop of any metric")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->compare->add_flag("--per-object", c->per_object, "Compare the per-object AR too");
  return c;
}

std::optional<int> RunReportCommands(const ReportCommands& c) {
  if (c.report && c.report->parsed()) return Guarded([&] { return RunReport(c); });
  if (c.compare && c.compare->parsed()) return Guarded([&] { return RunCompare(c); });
  return std::nullopt;
}

}  // namespace bopeval

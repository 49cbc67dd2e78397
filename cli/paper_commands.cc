#include "cli/paper_commands.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "cli/cli_util.h"
#include "core/input_error.h"
#include "dataset/json_io.h"
#include "eval/bop24.h"
#include "eval/paper_metrics.h"

namespace bopeval {
namespace {

std::vector<int> ParseIds(const std::string& s, const std::string& option) {
  std::vector<int> v;
  size_t p = 0;
  while (p <= s.size()) {
    const size_t c = s.find(',', p);
    const std::string tok = s.substr(p, c == std::string::npos ? std::string::npos : c - p);
    if (!tok.empty()) {
      size_t used = 0;
      int id = 0;
      try {
        id = std::stoi(tok, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != tok.size())
        throw std::invalid_argument(fmt::format("{}: '{}' is not an integer", option, tok));
      v.push_back(id);
    }
    if (c == std::string::npos) break;
    p = c + 1;
  }
  return v;
}

void AddCommon(CLI::App* app, PaperCommonArgs* a, bool symmetries) {
  app->add_option("--datasets-path", a->datasets_path, "Folder holding the BOP datasets")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--out", a->out, "Output folder (bop_toolkit's eval_path)")
      ->capture_default_str();
  app->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
  app->add_flag("--quiet,-q", a->quiet, "No progress line on stderr");
  app->add_option("--rotation-tolerance", a->rot_tol,
                  "Max |R^T R - I| element accepted as a rotation")
      ->capture_default_str();
  if (symmetries)
    app->add_option("--max-sym-disc-step", a->max_sym_disc_step,
                    "Discretisation step of continuous symmetries (rad)")
        ->capture_default_str();
  app->add_option("--im-width", a->im_width, "Image width override (unknown datasets)");
  app->add_option("--im-height", a->im_height, "Image height override (unknown datasets)");
  app->add_option("--split-type", a->split_type, "Split type override (e.g. primesense)");
  app->add_option("--obj-ids", a->obj_ids,
                  "Comma-separated object ids replacing the dataset's list (partial datasets)");
}

DatasetOverrides Overrides(const PaperCommonArgs& a) {
  DatasetOverrides o;
  o.im_width = a.im_width;
  o.im_height = a.im_height;
  if (!a.split_type.empty()) o.split_type = a.split_type;
  if (!a.obj_ids.empty()) o.obj_ids = ParseIds(a.obj_ids, "--obj-ids");
  return o;
}

int Guarded(const PaperCommonArgs& a, const std::function<void()>& body) {
  const auto limit = LimitThreads(a.threads);
  return GuardedRun([&] {
    body();
    return 0;
  });
}

void PrintBop24(const Bop24Summary& s) {
  std::printf("%s\n", s.result_name.c_str());
  const Json j = s.Bop24Json();
  for (auto it = j.begin(); it != j.end(); ++it)
    std::printf("  %-30s %s\n", it.key().c_str(), PyFloatRepr(it.value().get<double>()).c_str());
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

}  // namespace

void AddPaperCommands(CLI::App& app, PaperCommandArgs* a) {
  a->bop24 = app.add_subcommand(
      "bop24", "BOP'24 6D detection: per-image cap, mssd/mssd_mm/mspd, COCO AP, mAP");
  AddCommon(a->bop24, &a->bop24_common, true);
  a->bop24
      ->add_option("--results", a->bop24_results,
                   "Results CSV(s) (METHOD_DATASET-SPLIT.csv); with --result-dir: the CSV to "
                   "read the per-image times from")
      ->check(CLI::ExistingFile);
  a->bop24
      ->add_option("--result-dir", a->bop24_result_dir,
                   "Score an existing error tree <out>/<result_name> (error=..._ntop=0 folders)")
      ->check(CLI::ExistingDirectory);
  a->bop24
      ->add_option("--targets-filename", a->bop24_targets,
                   "Targets file in the dataset folder (a bop19 file is used as an image list)")
      ->capture_default_str();
  a->bop24->add_flag("--posedetr", a->bop24_posedetr,
                     "As eval_bop24_posedetr.py: also ad (0.1 d) and ad_mm (100 mm), pandas means");
  a->bop24->add_option("--max-estimates-per-image", a->bop24_max_estimates,
                       "Per-image cap (default 100, 200 for xyzibd)");
  a->bop24
      ->add_option("--gt-from-matches", a->bop24_gt_from_matches,
                   "With --result-dir: read the target images' GT (obj_id, visib_fract) from "
                   "this matches_*.json instead of the dataset's scene files")
      ->check(CLI::ExistingFile);
  a->bop24->add_option("--scores-dir", a->bop24_scores_dir,
                       "With --result-dir: write the scores here instead of into the result dir");
  a->bop24->add_flag("--no-matches", a->bop24_no_matches, "Do not write matches_*.json");
  a->bop24->add_option("--sym-obj-ids", a->bop24_common.sym_obj_ids,
                       "Comma-separated symmetric object ids for 'ad' (override)");

  a->paper = app.add_subcommand(
      "paper", "ADD, ADD-S, ADD(-S) recall at 0.1 d and AUC up to 10 cm (YCB-V / LM-O papers)");
  AddCommon(a->paper, &a->paper_common, false);
  a->paper->add_option("--results", a->paper_results, "Results CSV(s)")
      ->required()
      ->check(CLI::ExistingFile);
  a->paper
      ->add_option("--targets", a->paper_targets,
                   "Targets (BOP'19 format with inst_count): file in the dataset folder or a path, "
                   "e.g. a keyframe list")
      ->capture_default_str();
  a->paper
      ->add_option("--sym-convention", a->paper_sym_convention,
                   "Symmetric objects of ADD(-S): paper (YCB-V 13,16,19,20,21; LM-O 10,11), "
                   "bop (bop_toolkit's list) or auto (paper where known, else bop)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "paper", "bop"}));
  a->paper->add_option("--sym-obj-ids", a->paper_common.sym_obj_ids,
                       "Comma-separated symmetric object ids (replaces the convention's list)");
  a->paper
      ->add_option("--auc", a->paper_auc,
                   "AUC: vocap (YCB-Video toolbox) or gdrnpp (mean recall at 1..10 cm)")
      ->capture_default_str()
      ->check(CLI::IsMember({"vocap", "gdrnpp"}));
  a->paper->add_flag("--instances", a->paper_instances, "Per-instance errors in the JSON");
}

std::optional<int> RunPaperCommands(const PaperCommandArgs& a) {
  if (a.bop24 && *a.bop24) {
    const PaperCommonArgs& c = a.bop24_common;
    return Guarded(c, [&] {
      Bop24Options o;
      o.datasets_path = c.datasets_path;
      o.out_dir = c.out;
      o.targets_filename = a.bop24_targets;
      o.overrides = Overrides(c);
      if (!c.sym_obj_ids.empty())
        o.overrides.symmetric_obj_ids = ParseIds(c.sym_obj_ids, "--sym-obj-ids");
      o.symmetry.max_sym_disc_step = c.max_sym_disc_step;
      o.csv.rotation_tolerance = c.rot_tol;
      o.errors = a.bop24_posedetr ? Bop24PoseDetrErrors() : Bop24DefaultErrors();
      o.means = a.bop24_posedetr ? Bop24Means::kPandas : Bop24Means::kNumpy;
      o.max_estimates_per_image = a.bop24_max_estimates;
      o.write_matches = !a.bop24_no_matches;
      o.quiet = c.quiet;
      if (!a.bop24_result_dir.empty()) {
        if (a.bop24_results.size() > 1)
          throw std::invalid_argument("--result-dir takes at most one --results (for the times)");
        if (!a.bop24_results.empty()) o.times_csv = a.bop24_results.front();
        if (!a.bop24_gt_from_matches.empty()) o.gt_from_matches = a.bop24_gt_from_matches;
        if (!a.bop24_scores_dir.empty()) o.scores_dir = a.bop24_scores_dir;
        PrintBop24(ScoreBop24FromErrors(a.bop24_result_dir, o));
        return;
      }
      if (a.bop24_results.empty())
        throw std::invalid_argument("bop24 needs --results FILE.csv or --result-dir DIR");
      if (!a.bop24_gt_from_matches.empty() || !a.bop24_scores_dir.empty())
        throw std::invalid_argument("--gt-from-matches and --scores-dir need --result-dir");
      for (const std::string& csv : a.bop24_results) PrintBop24(RunBop24(csv, o));
    });
  }
  if (a.paper && *a.paper) {
    const PaperCommonArgs& c = a.paper_common;
    return Guarded(c, [&] {
      PaperOptions o;
      o.datasets_path = c.datasets_path;
      o.out_dir = c.out;
      o.targets_filename = a.paper_targets;
      o.overrides = Overrides(c);
      o.csv.rotation_tolerance = c.rot_tol;
      o.sym_convention = ParseSymConvention(a.paper_sym_convention);
      if (!c.sym_obj_ids.empty()) o.symmetric_obj_ids = ParseIds(c.sym_obj_ids, "--sym-obj-ids");
      o.auc = ParseAucVariant(a.paper_auc);
      o.write_instances = a.paper_instances;
      o.quiet = c.quiet;
      for (const std::string& csv : a.paper_results) PrintPaper(RunPaperMetrics(csv, o));
    });
  }
  return std::nullopt;
}

}  // namespace bopeval

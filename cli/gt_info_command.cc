#include "cli/gt_info_command.h"

#include <cstdio>
#include <optional>

#include "annotate/gt_info_pipeline.h"
#include "cli/cli_util.h"

namespace bopeval {

struct GtInfoCommand {
  CLI::App* app = nullptr;
  std::string datasets_path, dataset, split = "test", split_type, out;
  std::vector<int> scenes;
  double delta = 15.0;
  bool in_place = false, no_masks = false, quiet = false;
  int threads = 0;
  std::optional<int> im_width, im_height;
  std::string model_type;
};

std::shared_ptr<GtInfoCommand> AddGtInfoCommand(CLI::App& app) {
  auto c = std::make_shared<GtInfoCommand>();
  c->app = app.add_subcommand(
      "gt-info", "scene_gt_info.json, mask/ and mask_visib/ from GT poses and test depth");
  c->app->add_option("--datasets-path", c->datasets_path, "Folder holding the BOP datasets")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--dataset", c->dataset, "Dataset name (e.g. lmo)")->required();
  c->app->add_option("--split", c->split, "Split")->capture_default_str();
  c->app->add_option("--split-type", c->split_type, "Split type (e.g. primesense)");
  c->app->add_option("--scenes", c->scenes, "Scene ids (default: every scene folder)");
  c->app->add_option("--delta", c->delta, "Visibility tolerance in mm (5 for ITODD/PBR)")
      ->capture_default_str();
  auto* out = c->app->add_option(
      "--out", c->out, "Output root: OUT/<dataset>/<split>/<scene>/... (default gt_info)");
  c->app->add_flag("--in-place", c->in_place, "Write into the dataset's scene folders")
      ->excludes(out);
  c->app->add_flag("--no-masks", c->no_masks, "Only scene_gt_info.json, no mask PNGs");
  c->app->add_option("--model-type", c->model_type,
                     "Meshes to render: models_<TYPE>/ (e.g. eval); default models/ "
                     "(models_cad/ for T-LESS), as calc_gt_info.py");
  c->app->add_option("--im-width", c->im_width, "Image width (datasets outside the table)");
  c->app->add_option("--im-height", c->im_height, "Image height (datasets outside the table)");
  c->app->add_option("--threads", c->threads, "Worker threads (0 = all cores)");
  c->app->add_flag("--quiet,-q", c->quiet, "No progress line on stderr");
  return c;
}

int RunGtInfoCommand(const GtInfoCommand& c) {
  if (!*c.app) return -1;
  const auto limit = LimitThreads(c.threads);
  return GuardedRun([&] {
    GtInfoRunOptions o;
    o.datasets_path = c.datasets_path;
    o.dataset = c.dataset;
    o.split = c.split;
    o.split_type = c.split_type;
    o.overrides.im_width = c.im_width;
    o.overrides.im_height = c.im_height;
    o.scenes = c.scenes;
    o.out_dir = c.out;
    o.in_place = c.in_place;
    o.model_type = c.model_type;
    o.gt_info.delta = c.delta;
    o.gt_info.compute_masks = !c.no_masks;
    o.quiet = c.quiet;
    std::printf("%s\n", RunGtInfo(o).c_str());
    return 0;
  });
}

}  // namespace bopeval

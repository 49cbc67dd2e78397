// `bopeval gt-info`: scene_gt_info.json, mask/ and mask_visib/ of a dataset split from its GT
// poses and test depth (annotate/gt_info_pipeline.h; bop_toolkit's calc_gt_info.py and
// calc_gt_masks.py).
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "annotate/gt_info_pipeline.h"
#include "cli/command.h"

namespace bopeval {
namespace {

class GtInfoCommand : public Command {
 public:
  explicit GtInfoCommand(CLI::App* parent)
      : Command(parent, "gt-info",
                "scene_gt_info.json, mask/ and mask_visib/ from GT poses and test depth") {
    AddDatasetsPathOption(app_, &datasets_path_);
    app_->add_option("--dataset", dataset_, "Dataset name (e.g. lmo)")->required();
    app_->add_option("--split", split_, "Split")->capture_default_str();
    app_->add_option("--split-type", split_type_, "Split type (e.g. primesense)");
    app_->add_option("--scenes", scenes_, "Scene ids (default: every scene folder)");
    app_->add_option("--delta", delta_, "Visibility tolerance in mm (5 for ITODD/PBR)")
        ->capture_default_str();
    auto* out = app_->add_option(
        "--out", out_, "Output root: OUT/<dataset>/<split>/<scene>/... (default gt_info)");
    app_->add_flag("--in-place", in_place_, "Write into the dataset's scene folders")
        ->excludes(out);
    app_->add_flag("--no-masks", no_masks_, "Only scene_gt_info.json, no mask PNGs");
    app_->add_option("--model-type", model_type_,
                     "Meshes to render: models_<TYPE>/ (e.g. eval); default models/ "
                     "(models_cad/ for T-LESS), as calc_gt_info.py");
    app_->add_option("--im-width", im_width_, "Image width (datasets outside the table)");
    app_->add_option("--im-height", im_height_, "Image height (datasets outside the table)");
    AddThreadsAndQuiet();
  }

 private:
  int Execute() override {
    GtInfoRunOptions o;
    o.datasets_path = datasets_path_;
    o.dataset = dataset_;
    o.split = split_;
    o.split_type = split_type_;
    o.overrides.im_width = im_width_;
    o.overrides.im_height = im_height_;
    o.scenes = scenes_;
    o.out_dir = out_;
    o.in_place = in_place_;
    o.model_type = model_type_;
    o.gt_info.delta = delta_;
    o.gt_info.compute_masks = !no_masks_;
    o.quiet = quiet_;
    std::printf("%s\n", RunGtInfo(o).c_str());
    return 0;
  }

  std::string datasets_path_, dataset_, split_ = "test", split_type_, out_;
  std::vector<int> scenes_;
  double delta_ = 15.0;
  bool in_place_ = false, no_masks_ = false;
  std::optional<int> im_width_, im_height_;
  std::string model_type_;
};

}  // namespace

void AddGtInfoCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<GtInfoCommand>(app));
}

}  // namespace bopeval

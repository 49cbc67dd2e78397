// `bopeval coco`: COCO AP/AR of 2D detections or instance segmentations (BOP'22 2D tasks;
// bop_toolkit's scripts/eval_bop22_coco.py with pycocotools' COCOeval; eval/coco_eval.h).
#include <fmt/format.h>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "eval/coco_eval.h"

namespace bopeval {
namespace {

class CocoCommand : public Command {
 public:
  explicit CocoCommand(CLI::App* parent)
      : Command(parent, "coco",
                "COCO AP/AR of 2D detections (bbox) or segmentations (segm), as "
                "eval_bop22_coco.py") {
    AddDatasetsPathOption(app_, &datasets_path_);
    app_->add_option("--results", results_,
                     "COCO results JSON, named METHOD_DATASET-SPLIT[-TYPE][_ANY].json")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--ann-type", ann_type_, "bbox or segm")->capture_default_str();
    app_->add_option("--bbox-type", bbox_type_,
                     "amodal or modal (bbox: scene_gt_coco_modal.json, boxes of mask_visib/)")
        ->capture_default_str();
    app_->add_option("--targets-filename", targets_, "Targets file in the dataset folder")
        ->capture_default_str();
    app_->add_option("--out", out_, "Output folder (bop_toolkit's eval_path)")
        ->capture_default_str();
    app_->add_option("--split-type", split_type_, "Split type (e.g. primesense)");
    app_->add_option("--obj-ids", obj_ids_, "Objects of the dataset (datasets outside the table)");
    app_->add_option("--im-width", im_width_, "Image width (datasets outside the table)");
    app_->add_option("--im-height", im_height_, "Image height (datasets outside the table)");
    AddThreadsAndQuiet();
  }

 private:
  int Execute() override {
    Bop22CocoOptions o;
    o.datasets_path = datasets_path_;
    o.results = results_;
    o.ann_type = ParseCocoAnnType(ann_type_);
    if (bbox_type_ != "amodal" && bbox_type_ != "modal")
      throw std::invalid_argument("--bbox-type: '" + bbox_type_ + "' is not amodal or modal");
    o.modal_bbox = bbox_type_ == "modal";
    o.targets_filename = targets_;
    o.split_type = split_type_;
    o.obj_ids = ParseIdList(obj_ids_, "--obj-ids");
    o.im_width = im_width_;
    o.im_height = im_height_;
    const Bop22CocoScores s = RunBop22Coco(o);
    const std::filesystem::path path =
        std::filesystem::path(out_) / s.result_name / s.ScoresFileName(o.ann_type, o.modal_bbox);
    WriteFileAtomic(path, s.JsonText());
    std::printf("%s (%s): %d images, %d GT, %d results%s\n", s.result_name.c_str(),
                CocoAnnTypeName(o.ann_type), s.num_images, s.num_gt, s.num_results,
                s.scenes_computed
                    ? fmt::format(", GT of {} scenes from the masks", s.scenes_computed).c_str()
                    : "");
    for (size_t n = 0; n < s.stats.size(); ++n)
      std::printf("  %-10s %s\n", kCocoStatNames[n], ConsoleNumber(s.stats[n]).c_str());
    std::printf("  -> %s\n", path.string().c_str());
    return 0;
  }

  std::string datasets_path_, results_, ann_type_ = "segm", bbox_type_ = "amodal",
                                        targets_ = "test_targets_bop19.json", out_ = "eval",
                                        split_type_, obj_ids_;
  std::optional<int> im_width_, im_height_;
};

}  // namespace

void AddCocoCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<CocoCommand>(app));
}

}  // namespace bopeval

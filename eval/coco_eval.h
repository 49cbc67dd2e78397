// COCO AP/AR for BOP's 2D tasks: pycocotools' COCOeval (evaluate, accumulate, summarize) and
// bop_toolkit's scripts/eval_bop22_coco.py around it (data_specs/coco_files.md).
//
// COCOeval as the pycocotools bop_toolkit installs (github MartinSmeyer/cocoapi, its
// pyproject's eval_coco extra) computes it. That fork keeps the GT's own "ignore" flag (which
// calc_gt_coco.py sets for visib_fract < 0.1) where upstream pycocotools overwrites it with
// iscrowd: crowd GT is not ignored there, it only changes the IoU and may match several
// detections. IoU thresholds linspace(.5, .95, 10), recall
// thresholds linspace(0, 1, 101), area ranges all [0, 1e10], small [0, 32^2], medium [32^2,
// 96^2], large [96^2, 1e10], maxDets 1/10/100. Per image and category the detections are
// taken by decreasing score (stable: file order on ties) up to 100; GT sorted with ignored
// ones ("ignore", or area outside the range) last; each detection takes the unmatched GT (crowd
// GT can take several) with the highest IoU >= the threshold, a later GT winning a tie, and
// stops at the first ignored GT once it holds a regular one. Unmatched detections outside the
// area range are ignored. Precision is made monotone and read at the recall thresholds
// (searchsorted, 0 past the last recall); -1 where no GT counts; a summary is the numpy mean
// (pairwise sum) of the entries > -1, -1 when there is none. bbox IoU is maskApi's bbIou,
// segm IoU the RLE intersection over union (over the detection's area for crowd GT).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dataset/coco.h"

namespace bopeval {

struct CocoEvalGt {
  long long id = 0;  // 0 makes a match count as a false positive, as in pycocotools
  long long image_id = 0;
  int category_id = 0;
  bool iscrowd = false;  // IoU over the detection's area; can match several detections
  bool ignore = false;   // never counted (BOP's visib_fract < 0.1)
  double area = 0.0;
  std::array<double, 4> bbox{0, 0, 0, 0};
  const CocoRle* segm = nullptr;  // segm only
};

struct CocoEvalDt {
  long long id = 0;  // >= 1
  long long image_id = 0;
  int category_id = 0;
  double score = 0.0;
  double area = 0.0;
  std::array<double, 4> bbox{0, 0, 0, 0};
  const CocoRle* segm = nullptr;  // segm only
};

struct CocoEvalInput {
  bool segm = false;
  std::vector<long long> img_ids;  // any order; evaluated sorted and unique
  std::vector<int> cat_ids;        // any order; sorted and unique
  std::vector<CocoEvalGt> gts;     // in annotation order
  std::vector<CocoEvalDt> dts;     // in results order
};

// The 12 numbers of COCOeval.stats: AP, AP50, AP75, AP_small, AP_medium, AP_large, AR1, AR10,
// AR100, AR_small, AR_medium, AR_large.
std::array<double, 12> CocoEvaluate(const CocoEvalInput& input);
extern const std::array<const char*, 12> kCocoStatNames;

// maskApi.c bbIou / rleIou for one pair (-1 for RLEs of different sizes that overlap).
double CocoBboxIou(const std::array<double, 4>& dt, const std::array<double, 4>& gt, bool crowd);
double CocoRleIou(const CocoRle& dt, const CocoRle& gt, bool crowd);

struct Bop22CocoOptions {
  std::filesystem::path datasets_path;
  std::filesystem::path results;  // METHOD_DATASET-SPLIT[-TYPE][_ANY].json
  CocoAnnType ann_type = CocoAnnType::kSegm;
  bool modal_bbox = false;  // bbox_type modal: scene_gt_coco_modal.json
  std::string targets_filename = "test_targets_bop19.json";
  std::string split_type;
  std::vector<int> obj_ids;  // override of the dataset table's objects (empty: the table's)
  std::optional<int> im_width, im_height;
};

struct Bop22CocoScores {
  std::string result_name;
  std::array<double, 12> stats{};
  double average_time_per_image = -1.0;
  int num_images = 0;       // GT images evaluated
  int num_gt = 0;           // GT annotations of those images
  int num_results = 0;      // results used (targets' images, the annotation type present)
  int scenes_computed = 0;  // scenes whose GT was computed from masks (no scene_gt_coco*.json)
  // scores_bop22_coco_<ann_type>[_modal].json
  std::string ScoresFileName(CocoAnnType type, bool modal_bbox) const;
  std::string JsonText() const;  // inout.save_json of the scores dict
};

// eval_bop22_coco.py: reads the results, the targets and, per target scene, scene_gt_coco.json
// (computed from scene_gt, scene_gt_info and the mask PNGs as calc_gt_coco.py does when the
// file is absent), keeps the targets' images, merges the scenes with bop_toolkit's image-id
// offsets and runs COCOeval. No results left for the annotation type: every score -1.
Bop22CocoScores RunBop22Coco(const Bop22CocoOptions& options);

}  // namespace bopeval

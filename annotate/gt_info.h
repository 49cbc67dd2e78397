// scene_gt_info.json entries and GT masks of one image, computed as bop_toolkit's
// scripts/calc_gt_info.py and scripts/calc_gt_masks.py do (spec §1.5):
//  * each GT instance is rendered alone (other objects do not occlude it); visibility is the
//    bop19 test of its render against the test depth with tolerance delta;
//  * px_count_all and bbox_obj come from a render on a 3x canvas with the image centred, so
//    truncated parts count; the other counts and masks are in-image only;
//  * both boxes are [x, y, x_max - x_min, y_max - y_min] and [-1, -1, -1, -1] when no pixel
//    is visible (bbox_obj too, as the script does).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dataset/image.h"
#include "dataset/scene.h"
#include "metrics/visibility.h"
#include "render/renderer.h"

namespace bopeval {

struct GtInfoOptions {
  double delta = 15.0;  // mm; 5 for ITODD and for PBR training images
  VisibMode visib_mode = VisibMode::kBop19;
  bool compute_masks = true;  // fill GtInstanceInfo::mask and mask_visib
  RenderOptions render;       // output_mask / output_normals are not used
};

struct GtInstanceInfo {
  GtInfo info;
  Mask mask;        // silhouette in the image (calc_gt_masks.py "mask"), 0/1
  Mask mask_visib;  // visible part ("mask_visib"), 0/1
};

// One GT instance; depth_mm is the test depth in mm (its size is the image size). K's fx,
// fy, cx, cy drive the renderer, full K the distance conversion. Throws std::out_of_range
// when the renderer lacks the object.
GtInstanceInfo CalcGtInstanceInfo(const Renderer& renderer, const GtInstance& gt,
                                  const Eigen::Matrix3d& K, const DepthImage& depth_mm,
                                  const GtInfoOptions& options = {});

// All instances of an image, in gt_id order.
std::vector<GtInstanceInfo> CalcImageGtInfo(const Renderer& renderer,
                                            const std::vector<GtInstance>& gts,
                                            const Eigen::Matrix3d& K, const DepthImage& depth_mm,
                                            const GtInfoOptions& options = {});

}  // namespace bopeval

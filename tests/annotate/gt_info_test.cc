#include "annotate/gt_info.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "dataset/image.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

using test_support::kGoldenIcmi;

std::string Id6(int id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", id);
  return buf;
}

// Pixels set in exactly one of the masks.
long MaskDiff(const Mask& a, const Mask& b) {
  long n = 0;
  for (size_t i = 0; i < a.data.size(); ++i) n += (a.data[i] != 0) != (b.data[i] != 0);
  return n;
}

TEST(GtInfo, MatchesBopToolkitOnGoldenDataset) {
  Renderer ren;
  for (int obj_id = 1; obj_id <= 6; ++obj_id) {
    ren.AddModel(
        LoadPlyModel(kGoldenIcmi / "models_eval" / ("obj_" + Id6(obj_id) + ".ply"), obj_id));
  }
  int instances = 0, masks_checked = 0, truncated = 0;
  double max_visib_diff = 0.0, max_count_rel = 0.0, max_mask_rel = 0.0;
  long max_mask_diff = 0;
  int max_bbox_diff = 0;
  for (int scene_id = 1; scene_id <= 4; ++scene_id) {
    const auto dir = kGoldenIcmi / "test" / Id6(scene_id);
    const SceneGt scene_gt = LoadSceneGt(dir / "scene_gt.json");
    const SceneCamera cams = LoadSceneCamera(dir / "scene_camera.json");
    const SceneGtInfo ref_info = LoadSceneGtInfo(dir / "scene_gt_info.json");
    for (const auto& [im_id, gts] : scene_gt) {
      const CameraInfo& cam = cams.at(im_id);
      const DepthImage depth =
          LoadDepthImage(dir / "depth" / (Id6(im_id) + ".png"), cam.depth_scale, 640, 480);
      const std::vector<GtInstanceInfo> ours = CalcImageGtInfo(ren, gts, cam.K, depth);
      const std::vector<GtInfo>& ref = ref_info.at(im_id);
      ASSERT_EQ(ours.size(), ref.size());
      for (size_t gt_id = 0; gt_id < ref.size(); ++gt_id) {
        SCOPED_TRACE("scene " + std::to_string(scene_id) + " im " + std::to_string(im_id) + " gt " +
                     std::to_string(gt_id));
        const GtInfo& o = ours[gt_id].info;
        const GtInfo& r = ref[gt_id];
        ++instances;
        // Truncation: bbox_obj [x, y, x_max - x, y_max - y] leaves the 640 x 480 image by more
        // than `margin` pixels (a negative margin: is not at least -margin pixels inside).
        const auto leaves = [](const std::array<int, 4>& b, int margin) {
          return b[0] < -margin || b[1] < -margin || b[0] + b[2] > 639 + margin ||
                 b[1] + b[3] > 479 + margin;
        };
        truncated += leaves(r.bbox_obj, 0);
        // Ours: px_count_all counts the silhouette outside the image too, the mask does not.
        long in_image = 0;
        for (auto v : ours[gt_id].mask.data) in_image += v;
        if (leaves(o.bbox_obj, 0)) {
          EXPECT_GT(o.px_count_all, in_image);
        } else {
          EXPECT_EQ(o.px_count_all, in_image);
        }
        // The same instances as bop_toolkit's are truncated (the boxes agree to 1 px).
        if (leaves(r.bbox_obj, 1)) {
          EXPECT_TRUE(leaves(o.bbox_obj, 0));
        }
        if (!leaves(r.bbox_obj, -1)) {
          EXPECT_FALSE(leaves(o.bbox_obj, 0));
        }
        const double dv = std::abs(o.visib_fract - r.visib_fract);
        max_visib_diff = std::max(max_visib_diff, dv);
        EXPECT_LE(dv, 3.5e-4);  // measured max 1.93e-4
        for (auto [a, b] : {std::pair{o.px_count_all, r.px_count_all},
                            std::pair{o.px_count_valid, r.px_count_valid},
                            std::pair{o.px_count_visib, r.px_count_visib}}) {
          const double rel = std::abs(static_cast<double>(a - b)) / std::max<long>(b, 1);
          max_count_rel = std::max(max_count_rel, rel);
          EXPECT_LE(rel, 1e-3) << a << " vs " << b;  // measured max 5.7e-4
        }
        if (r.px_count_visib == 0) {
          EXPECT_EQ(o.bbox_obj, r.bbox_obj);
          EXPECT_EQ(o.bbox_visib, r.bbox_visib);
        } else {
          for (int k = 0; k < 4; ++k) {
            max_bbox_diff = std::max({max_bbox_diff, std::abs(o.bbox_obj[k] - r.bbox_obj[k]),
                                      std::abs(o.bbox_visib[k] - r.bbox_visib[k])});
            EXPECT_LE(std::abs(o.bbox_obj[k] - r.bbox_obj[k]), 1) << k;
            EXPECT_LE(std::abs(o.bbox_visib[k] - r.bbox_visib[k]), 1) << k;
          }
        }
        // Masks, where calc_gt_masks.py wrote them.
        const auto mask_path =
            dir / "mask" / (Id6(im_id) + "_" + Id6(static_cast<int>(gt_id)) + ".png");
        const auto visib_path =
            dir / "mask_visib" / (Id6(im_id) + "_" + Id6(static_cast<int>(gt_id)) + ".png");
        if (std::filesystem::exists(mask_path) && std::filesystem::exists(visib_path)) {
          const Mask ref_mask = LoadMask(mask_path);
          const Mask ref_visib = LoadMask(visib_path);
          ASSERT_EQ(ref_mask.width, 640);
          const long d1 = MaskDiff(ours[gt_id].mask, ref_mask);
          const long d2 = MaskDiff(ours[gt_id].mask_visib, ref_visib);
          max_mask_diff = std::max({max_mask_diff, d1, d2});
          long n_mask = 0, n_visib = 0;
          for (auto v : ours[gt_id].mask.data) n_mask += v;
          for (auto v : ours[gt_id].mask_visib.data) n_visib += v;
          // Measured: at most 3 pixels and 5.7e-4 of a mask differ.
          EXPECT_LE(d1, std::max<long>(4, n_mask / 1000));
          EXPECT_EQ(n_visib, o.px_count_visib);
          EXPECT_LE(d2, std::max<long>(4, n_visib / 1000));
          EXPECT_GE(n_mask, n_visib);
          max_mask_rel = std::max({max_mask_rel, static_cast<double>(d1) / std::max(1L, n_mask),
                                   static_cast<double>(d2) / std::max(1L, n_visib)});
          ++masks_checked;
        }
      }
    }
  }
  std::printf(
      "gt_info: %d instances, %d mask pairs; max |visib_fract diff| %.6f, max count "
      "rel diff %.5f, max mask pixel diff %ld (rel %.5f), max bbox diff %d px\n",
      instances, masks_checked, max_visib_diff, max_count_rel, max_mask_diff, max_mask_rel,
      max_bbox_diff);
  EXPECT_EQ(instances, 70);
  EXPECT_GT(masks_checked, 0);
  // bop_toolkit's scene_gt_info.json files: 11 of the 70 bbox_obj leave the image (counted
  // with Python; one of them, scene 1 image 2 gt 2, by a single row).
  EXPECT_EQ(truncated, 11);
}

TEST(GtInfo, TruncatedPlateCountsHiddenPartAsInvisible) {
  // A 100 x 100 mm square facing the camera whose right part leaves the image: visib_fract
  // < 1 and bbox_obj exceeds the image.
  ObjectModel plate;
  plate.obj_id = 1;
  plate.vertices.resize(3, 4);
  plate.vertices << -50, 50, 50, -50, -50, -50, 50, 50, -50, -50, -50, -50;
  plate.faces.resize(3, 2);
  plate.faces << 0, 0, 1, 2, 2, 3;
  Renderer ren;
  ren.AddModel(plate);
  Eigen::Matrix3d K;
  K << 560, 0, 319.5, 0, 560, 239.5, 0, 0, 1;
  DepthImage depth;
  depth.width = 640;
  depth.height = 480;
  depth.data.assign(640 * 480, 0.0f);  // no measurements: everything rendered is visible
  GtInstance gt;
  gt.obj_id = 1;
  // Plate at Z = 550: u in [319.5 + 560 * 280/550, 319.5 + 560 * 380/550] = [604.59, 706.41],
  // v in 239.5 -+ 50.91 = [188.59, 290.41]. Sampling at c + 0.5: columns 605..705, rows
  // 189..289 (101 x 101), of which columns 605..639 (35) are in the image.
  gt.cam_from_model.t = Eigen::Vector3d(330, 0, 600);
  const GtInstanceInfo info = CalcGtInstanceInfo(ren, gt, K, depth);
  EXPECT_EQ(info.info.px_count_all, 101 * 101);
  EXPECT_EQ(info.info.px_count_visib, 35 * 101);
  EXPECT_EQ(info.info.px_count_valid, 0);
  EXPECT_DOUBLE_EQ(info.info.visib_fract, 35.0 * 101 / (101.0 * 101));
  EXPECT_EQ(info.info.bbox_obj, (std::array<int, 4>{605, 189, 100, 100}));
  EXPECT_EQ(info.info.bbox_visib, (std::array<int, 4>{605, 189, 34, 100}));
  long n_mask = 0;
  for (auto v : info.mask.data) n_mask += v;
  EXPECT_EQ(n_mask, 35 * 101);
  EXPECT_EQ(info.mask.data[static_cast<size_t>(189) * 640 + 639], 1);
  EXPECT_EQ(info.mask.data[static_cast<size_t>(188) * 640 + 639], 0);
  // Occluder in front everywhere (test depth 100 mm): nothing visible, boxes -1.
  depth.data.assign(640 * 480, 100.0f);
  const GtInstanceInfo hidden = CalcGtInstanceInfo(ren, gt, K, depth);
  EXPECT_EQ(hidden.info.px_count_visib, 0);
  EXPECT_EQ(hidden.info.px_count_valid, 35 * 101);
  EXPECT_EQ(hidden.info.visib_fract, 0.0);
  EXPECT_EQ(hidden.info.bbox_obj, (std::array<int, 4>{-1, -1, -1, -1}));
  EXPECT_EQ(hidden.info.bbox_visib, (std::array<int, 4>{-1, -1, -1, -1}));
}

}  // namespace
}  // namespace bopeval

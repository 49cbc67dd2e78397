#include "metrics/vsd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>

#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "metrics/visibility.h"
#include "render/renderer.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

using test_support::kGoldenDev;

std::string Id6(int id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", id);
  return buf;
}

DepthImage Constant(int w, int h, float v) {
  DepthImage d;
  d.width = w;
  d.height = h;
  d.data.assign(static_cast<size_t>(w) * h, v);
  return d;
}

void FillBlock(DepthImage* d, int x0, int y0, int x1, int y1, float v) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) d->at(x, y) = v;
}

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d K;
  K << 500.0, 0.0, 32.0, 0.0, 500.0, 24.0, 0.0, 0.0, 1.0;
  return K;
}

// bop_toolkit's eval_bop19_pose.py: np.arange(0.05, 0.51, 0.05), i.e. 0.05 + i * 0.05 in
// double (Python: 0.05 + 2 * 0.05 == 0.15000000000000002).
TEST(Vsd, Taus) {
  const std::vector<double> taus = BopVsdTaus();
  ASSERT_EQ(taus.size(), 10u);
  EXPECT_EQ(taus[0], 0.05);
  EXPECT_EQ(taus[2], 0.15000000000000002);
  EXPECT_EQ(taus[6], 0.35000000000000003);
  EXPECT_EQ(taus[9], 0.5);
}

TEST(Vsd, VisibilityPredicateQuirks) {
  const float delta = VisibilityDelta(15.0);
  // Difference taken in float32: 1015.00001 rounds to 1015.0f, so the diff is exactly 15.
  EXPECT_TRUE(IsVisible(1000.0, 1015.00001, delta, VisibMode::kBop19));
  EXPECT_FALSE(IsVisible(1000.0, 1015.0002, delta, VisibMode::kBop19));
  // Missing test depth counts as visible in bop19, not in bop18.
  EXPECT_TRUE(IsVisible(0.0, 700.0, delta, VisibMode::kBop19));
  EXPECT_FALSE(IsVisible(0.0, 700.0, delta, VisibMode::kBop18));
  // No model surface: never visible.
  EXPECT_FALSE(IsVisible(0.0, 0.0, delta, VisibMode::kBop19));
  EXPECT_FALSE(IsVisible(1000.0, 0.0, delta, VisibMode::kBop19));
  // In front of the measured surface: visible.
  EXPECT_TRUE(IsVisible(1000.0, 400.0, delta, VisibMode::kBop18));
}

TEST(Vsd, DistanceUsesIntegerPixelCoordinates) {
  const Eigen::Matrix3d K = TestK();
  DepthImage d = Constant(64, 48, 0.0f);
  d.at(32, 24) = 800.0f;  // the principal point: distance = depth
  d.at(42, 24) = 800.0f;
  const DistanceImage dist = DepthToDistanceImage(d, K);
  EXPECT_EQ(dist.at(32, 24), 800.0);
  const double px = (42 - 32) / 500.0;
  EXPECT_EQ(dist.at(42, 24), std::sqrt((px * 800.0) * (px * 800.0) + 0.0 + 800.0 * 800.0));
  EXPECT_EQ(dist.at(0, 0), 0.0);
}

TEST(Vsd, EmptyUnionIsOne) {
  const DepthImage zero = Constant(64, 48, 0.0f);
  const DepthImage test = Constant(64, 48, 500.0f);
  const std::vector<double> e = Vsd(test, zero, zero, TestK(), 15.0, BopVsdTaus(), true, 100.0);
  ASSERT_EQ(e.size(), 10u);
  for (double v : e) EXPECT_EQ(v, 1.0);
  // Renders fully behind the test surface: nothing visible either.
  DepthImage far_render = zero;
  FillBlock(&far_render, 10, 10, 20, 20, 900.0f);
  for (double v : Vsd(test, far_render, far_render, TestK(), 15.0, BopVsdTaus(), true, 100.0)) {
    EXPECT_EQ(v, 1.0);
  }
}

TEST(Vsd, IdenticalRendersGiveZero) {
  DepthImage r = Constant(64, 48, 0.0f);
  FillBlock(&r, 10, 10, 30, 25, 600.0f);
  const DepthImage test = Constant(64, 48, 0.0f);  // missing depth: all visible
  for (double v : Vsd(test, r, r, TestK(), 15.0, BopVsdTaus(), true, 100.0)) EXPECT_EQ(v, 0.0);
}

TEST(Vsd, ShiftedSilhouettes) {
  // GT block 10x10, estimate the same block shifted by 5 columns, same depth, no test depth:
  // union 150, intersection 50 with zero error -> 100 / 150 for every tau.
  DepthImage gt = Constant(64, 48, 0.0f), est = gt;
  FillBlock(&gt, 10, 10, 20, 20, 600.0f);
  FillBlock(&est, 15, 10, 25, 20, 600.0f);
  const DepthImage test = Constant(64, 48, 0.0f);
  for (double v : Vsd(test, est, gt, TestK(), 15.0, BopVsdTaus(), true, 100.0)) {
    EXPECT_EQ(v, 100.0 / 150.0);
  }
}

TEST(Vsd, OccludedEstimateInheritsGtVisibilityAndStepCostIsInclusive) {
  // Test surface at 500 mm; GT render on it (visible); estimate 100 mm behind it (occluded
  // by the test depth) but visible through V_est = visible(est) OR (V_gt AND est > 0).
  // Single pixel at the principal point: e = 100 / 1000 = 0.1 exactly, cost 1 for tau <= 0.1.
  DepthImage gt = Constant(64, 48, 0.0f), est = gt, test = gt;
  gt.at(32, 24) = 500.0f;
  est.at(32, 24) = 600.0f;
  test.at(32, 24) = 500.0f;
  const std::vector<double> e = Vsd(test, est, gt, TestK(), 15.0, BopVsdTaus(), true, 1000.0);
  EXPECT_EQ(e[0], 1.0);  // tau 0.05
  EXPECT_EQ(e[1], 1.0);  // tau 0.1: e >= tau
  for (size_t k = 2; k < e.size(); ++k) EXPECT_EQ(e[k], 0.0) << k;
  // Unnormalised: e = 100 mm >= every tau.
  for (double v : Vsd(test, est, gt, TestK(), 15.0, BopVsdTaus(), false, 1000.0)) {
    EXPECT_EQ(v, 1.0);
  }
  // An estimate pixel with no GT: occluded by the test depth -> not in the union.
  est.at(40, 30) = 900.0f;
  test.at(40, 30) = 500.0f;
  EXPECT_EQ(Vsd(test, est, gt, TestK(), 15.0, BopVsdTaus(), true, 1000.0)[5], 0.0);
  // ... but with missing test depth it is visible and joins the union as a non-match.
  test.at(40, 30) = 0.0f;
  EXPECT_EQ(Vsd(test, est, gt, TestK(), 15.0, BopVsdTaus(), true, 1000.0)[5], 0.5);
}

TEST(Vsd, SizeMismatchThrows) {
  EXPECT_THROW(Vsd(Constant(64, 48, 0), Constant(64, 47, 0), Constant(64, 48, 0), TestK(), 15.0,
                   BopVsdTaus(), true, 1.0),
               std::invalid_argument);
}

TEST(Vsd, SphereProjectionsOverlap) {
  EXPECT_FALSE(SphereProjectionsOverlap(50, {0, 0, 0}, {0, 0, 500}));
  EXPECT_FALSE(SphereProjectionsOverlap(50, {0, 0, 500}, {0, 0, 0}));
  EXPECT_TRUE(SphereProjectionsOverlap(50, {0, 0, 500}, {0, 0, 500}));
  // |q_e - q_g| = 0.2, threshold 50 * (2 / 500) = 0.2: strict -> false.
  EXPECT_FALSE(SphereProjectionsOverlap(50, {0, 0, 500}, {100, 0, 500}));
  EXPECT_TRUE(SphereProjectionsOverlap(50, {0, 0, 500}, {99.9, 0, 500}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(SphereProjectionsOverlap(50, {nan, 0, 500}, {0, 0, 500}));
  // Negative Z is not special-cased: threshold 50 * (1/500 - 1/500) = 0 -> false.
  EXPECT_FALSE(SphereProjectionsOverlap(50, {0, 0, -500}, {0, 0, 500}));
  EXPECT_FALSE(SphereProjectionsOverlap(50, {0, 0, -500}, {0, 0, -400}));
}

struct Key {
  int scene_id, im_id, obj_id, est_id, gt_id;
  bool operator<(const Key& o) const {
    return std::tie(scene_id, im_id, obj_id, est_id, gt_id) <
           std::tie(o.scene_id, o.im_id, o.obj_id, o.est_id, o.gt_id);
  }
};

TEST(Vsd, ParityWithBopToolkitOnGoldenCase) {
  const auto icmi = kGoldenDev / "icmi";
  const std::vector<double> taus = BopVsdTaus();
  const char* tau_dirs[10] = {"0.050", "0.100", "0.150", "0.200", "0.250",
                              "0.300", "0.350", "0.400", "0.450", "0.500"};
  // Reference: key -> 10 values.
  std::map<Key, std::vector<double>> ref;
  for (int k = 0; k < 10; ++k) {
    const auto dir = kGoldenDev / "reference/synth_icmi-test" /
                     (std::string("error=vsd_ntop=-1_delta=15.000_tau=") + tau_dirs[k]);
    for (int scene_id = 1; scene_id <= 4; ++scene_id) {
      const Json errs = LoadJsonFile(dir / ("errors_" + Id6(scene_id) + ".json"));
      for (const Json& e : errs) {
        for (const auto& [gt_id, vals] : e["errors"].items()) {
          const Key key{e["scene_id"].get<int>(), e["im_id"].get<int>(), e["obj_id"].get<int>(),
                        e["est_id"].get<int>(), std::stoi(gt_id)};
          auto& v = ref[key];
          v.resize(10, -1.0);
          ASSERT_EQ(vals.size(), 1u);
          v[static_cast<size_t>(k)] = vals[0].get<double>();
        }
      }
    }
  }
  ASSERT_EQ(ref.size(), 93u);

  // Estimates with est_id = position among rows of the same (scene, im, obj).
  const std::vector<Estimate> csv = LoadResultsCsv(kGoldenDev / "results/synth_icmi-test.csv");
  std::map<std::tuple<int, int, int, int>, const Estimate*> ests;
  std::map<std::tuple<int, int, int>, int> counters;
  for (const Estimate& e : csv) {
    const int est_id = counters[{e.scene_id, e.im_id, e.obj_id}]++;
    ests[{e.scene_id, e.im_id, e.obj_id, est_id}] = &e;
  }

  Renderer ren;
  for (int obj_id = 1; obj_id <= 6; ++obj_id) {
    ren.AddModel(LoadPlyModel(icmi / "models_eval" / ("obj_" + Id6(obj_id) + ".ply"), obj_id));
  }
  const std::map<int, ModelInfo> infos = LoadModelsInfo(icmi / "models_eval/models_info.json");

  std::map<int, SceneGt> scene_gt;
  std::map<int, SceneCamera> scene_cam;
  std::map<std::pair<int, int>, DepthImage> depth;
  for (int scene_id = 1; scene_id <= 4; ++scene_id) {
    const auto dir = icmi / "test" / Id6(scene_id);
    scene_gt[scene_id] = LoadSceneGt(dir / "scene_gt.json");
    scene_cam[scene_id] = LoadSceneCamera(dir / "scene_camera.json");
    for (const auto& [im_id, cam] : scene_cam[scene_id]) {
      depth[{scene_id, im_id}] =
          LoadDepthImage(dir / "depth" / (Id6(im_id) + ".png"), cam.depth_scale, 640, 480);
    }
  }

  long n = 0, within = 0, rendered_pairs = 0;
  double max_diff = 0.0, sum_diff = 0.0, total_ms = 0.0;
  Key worst{};
  VsdParams params;
  params.delta = 15.0;
  params.taus = taus;
  for (const auto& [key, ref_vals] : ref) {
    const Estimate* e = ests.at({key.scene_id, key.im_id, key.obj_id, key.est_id});
    const GtInstance& gt =
        scene_gt.at(key.scene_id).at(key.im_id).at(static_cast<size_t>(key.gt_id));
    ASSERT_EQ(gt.obj_id, key.obj_id);
    const CameraInfo& cam = scene_cam.at(key.scene_id).at(key.im_id);
    const double diameter = infos.at(key.obj_id).diameter;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<double> ours =
        Vsd(ren, key.obj_id, e->cam_from_model, gt.cam_from_model,
            depth.at({key.scene_id, key.im_id}), cam.K, diameter, params);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (SphereProjectionsOverlap(0.5 * diameter, e->cam_from_model.t, gt.cam_from_model.t)) {
      total_ms += ms;
      ++rendered_pairs;
    }
    ASSERT_EQ(ours.size(), 10u);
    for (int k = 0; k < 10; ++k) {
      const double d = std::abs(ours[static_cast<size_t>(k)] - ref_vals[static_cast<size_t>(k)]);
      ++n;
      within += d <= 1e-4;
      sum_diff += d;
      if (d > max_diff) {
        max_diff = d;
        worst = key;
      }
      // Measured max 5.3e-4 (Embree vs vispy depth at the silhouette edges).
      EXPECT_LE(d, 1e-3) << "scene " << key.scene_id << " im " << key.im_id << " obj " << key.obj_id
                         << " est " << key.est_id << " gt " << key.gt_id << " tau "
                         << taus[static_cast<size_t>(k)] << ": ours "
                         << ours[static_cast<size_t>(k)] << " ref "
                         << ref_vals[static_cast<size_t>(k)];
    }
  }
  const double frac = static_cast<double>(within) / static_cast<double>(n);
  std::printf(
      "VSD parity: %ld values (%zu pairs x 10 taus), max |diff| %.3g (scene %d im %d obj "
      "%d est %d gt %d), mean |diff| %.3g, within 1e-4: %.4f\n",
      n, ref.size(), max_diff, worst.scene_id, worst.im_id, worst.obj_id, worst.est_id, worst.gt_id,
      sum_diff / n, frac);
  std::printf("VSD time: %.3f ms per rendered est-GT pair (%ld pairs, 2 renders each)\n",
              rendered_pairs > 0 ? total_ms / rendered_pairs : 0.0, rendered_pairs);
  // Measured: 92.0 % of the values within 1e-4, mean |diff| 2.35e-5.
  EXPECT_GE(frac, 0.9);
  EXPECT_LE(sum_diff / n, 4e-5);
}

TEST(Vsd, GtPoseAsEstimateIsZeroAndFarEstimateIsOne) {
  const auto icmi = kGoldenDev / "icmi";
  Renderer ren;
  ren.AddModel(LoadPlyModel(icmi / "models_eval/obj_000005.ply", 5));
  const auto dir = icmi / "test/000001";
  const SceneGt gt = LoadSceneGt(dir / "scene_gt.json");
  const SceneCamera cams = LoadSceneCamera(dir / "scene_camera.json");
  const GtInstance& g = gt.at(0).at(0);
  ASSERT_EQ(g.obj_id, 5);
  const DepthImage depth = LoadDepthImage(dir / "depth/000000.png", cams.at(0).depth_scale);
  const double diameter = LoadModelsInfo(icmi / "models_eval/models_info.json").at(5).diameter;
  for (double v : Vsd(ren, 5, g.cam_from_model, g.cam_from_model, depth, cams.at(0).K, diameter)) {
    EXPECT_EQ(v, 0.0);
  }
  const Eigen::Vector3d far_t = g.cam_from_model.t + Eigen::Vector3d(400, 0, 0);
  ASSERT_FALSE(SphereProjectionsOverlap(0.5 * diameter, far_t, g.cam_from_model.t));
  for (double v :
       Vsd(ren, 5, {g.cam_from_model.R, far_t}, g.cam_from_model, depth, cams.at(0).K, diameter)) {
    EXPECT_EQ(v, 1.0);
  }
  // The image-based overload and the cached-GT overload agree with the convenience one.
  const Eigen::Vector3d near_t = g.cam_from_model.t + Eigen::Vector3d(5, -3, 8);
  const std::vector<double> a =
      Vsd(ren, 5, {g.cam_from_model.R, near_t}, g.cam_from_model, depth, cams.at(0).K, diameter);
  const DepthPatch gt_render = RenderForVsd(ren, 5, g.cam_from_model, cams.at(0).K, 640, 480);
  const std::vector<double> b =
      VsdWithGtRender(ren, 5, {g.cam_from_model.R, near_t}, g.cam_from_model, gt_render, depth,
                      cams.at(0).K, diameter);
  const DepthImage est_depth =
      ren.RenderDepth(5, {g.cam_from_model.R, near_t}, cams.at(0).K, 640, 480);
  const DepthImage gt_depth = ren.RenderDepth(5, g.cam_from_model, cams.at(0).K, 640, 480);
  const std::vector<double> c =
      Vsd(depth, est_depth, gt_depth, cams.at(0).K, 15.0, BopVsdTaus(), true, diameter);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_GT(a[0], 0.0);
  EXPECT_LT(a[9], 1.0);
}

}  // namespace
}  // namespace bopeval

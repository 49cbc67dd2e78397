// Shared by the MRC-Net fixture tests (OpenCV dnn and libtorch backends): the committed
// PyTorch outputs of tests/data/mrcnet_fixture and the comparison of one detection with them.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "model_runner/mrcnet/mrcnet_runner.h"

namespace bopeval {
namespace fixture_check {

namespace fs = std::filesystem;

inline const fs::path kFixture = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_fixture";

inline std::vector<float> ReadFloats(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  f.seekg(0, std::ios::end);
  const size_t n = static_cast<size_t>(f.tellg()) / 4;
  f.seekg(0);
  std::vector<float> v(n);
  f.read(reinterpret_cast<char*>(v.data()), n * 4);
  return v;
}

inline Eigen::Matrix3d Mat3(const Json& j) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = j[i].get<double>();
  return m;
}
inline Eigen::Vector3d Vec3(const Json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

struct Fixture {
  Json expected = LoadJsonFile(kFixture / "expected.json");
  std::vector<Detection> dets = LoadDetections(kFixture / "detections.json");
  FloatImage image = LoadBgrImage(kFixture / "datasets/lmo/test/000002/rgb/000003.png");
  Eigen::Matrix3d K = Mat3(expected["K"]);
};

// Gates against PyTorch's outputs. The defaults are the OpenCV dnn backend's, at about 2x
// the deviations measured on the fixture (all 8 cases): logits 4.6e-6, rot6d 4.6e-6, final
// and per-crop R 2.3e-5, t 7.0e-6 mm.
struct FixtureTolerances {
  double logit = 1e-5;
  double rot6d = 1e-5;
  double R = 5e-5;
  double t_mm = 1.5e-5;
};

// Runs one detection of expected.json through the runner and compares every crop and the
// final pose with PyTorch's outputs (logits, argmax bins, residuals, R, t: `tol`).
inline void CheckCase(MrcNetRunner& runner, const Fixture& fx, const Json& c,
                      const std::string& label, const FixtureTolerances& tol = {}) {
  SCOPED_TRACE(label);
  const Detection& det = fx.dets[c["det_index"].get<int>()];
  const MrcNetDetectionResult r = runner.RunDetection(fx.image, fx.K, det, true);
  const Json& crops = c["crops"];
  ASSERT_EQ(r.crops.size(), crops.size());
  const std::vector<float> logits = ReadFloats(kFixture / c["logits_file"].get<std::string>());
  const int Kb = fx.expected["num_rotation_bins"].get<int>();
  const size_t row = Kb + 1000 + 4096;
  ASSERT_EQ(logits.size(), row * crops.size());
  double worst_logit = 0, worst_res = 0;
  int worst_px = 0;
  for (size_t k = 0; k < crops.size(); ++k) {
    SCOPED_TRACE("crop " + std::to_string(k));
    const Json& e = crops[k];
    const MrcNetCropTrace& t = r.crops[k];
    // Preprocessing.
    for (int ch = 0; ch < 4; ++ch)
      EXPECT_NEAR(t.input_sums[ch], e["img_sums"][ch].get<double>(),
                  1e-4 * std::max(1.0, std::abs(e["img_sums"][ch].get<double>())));
    EXPECT_EQ(t.box_rect.x0, e["box_rect"][0].get<int>());
    EXPECT_EQ(t.box_rect.y0, e["box_rect"][1].get<int>());
    EXPECT_EQ(t.box_rect.x1, e["box_rect"][2].get<int>());
    EXPECT_EQ(t.box_rect.y1, e["box_rect"][3].get<int>());
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(t.fov[i], e["fov"][i].get<double>(), 1e-12);
    EXPECT_LT((t.K_roi - Mat3(e["K_roi"])).cwiseAbs().maxCoeff(), 1e-9);
    // Stage 1: logits within tol.logit, identical argmax bins.
    double max_diff = 0;
    const float* ref = &logits[k * row];
    for (int i = 0; i < Kb; ++i)
      max_diff = std::max(max_diff, double(std::abs(t.rot_logits[i] - ref[i])));
    for (int i = 0; i < 1000; ++i)
      max_diff = std::max(max_diff, double(std::abs(t.z_logits[i] - ref[Kb + i])));
    for (int i = 0; i < 4096; ++i)
      max_diff = std::max(max_diff, double(std::abs(t.xy_logits[i] - ref[Kb + 1000 + i])));
    EXPECT_LT(max_diff, tol.logit);
    worst_logit = std::max(worst_logit, max_diff);
    worst_px = std::max(worst_px, std::abs(t.render_pixels - e["render_pixels"].get<int>()));
    EXPECT_EQ(t.rot_bin, e["rot_argmax"].get<int>());
    EXPECT_EQ(t.z_bin, e["z_argmax"].get<int>());
    EXPECT_EQ(t.xy_cell, e["xy_argmax"].get<int>());
    EXPECT_LT((t.rotated_cam_from_model_classified.R - Mat3(e["R0"])).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((t.rotated_cam_from_model_classified.t - Vec3(e["t0"])).norm(), 1e-9);
    // Render: same silhouette box; pixel counts may differ only on exact edge rays.
    EXPECT_NEAR(t.render_pixels, e["render_pixels"].get<int>(), 2);
    EXPECT_NEAR(t.render_sum, e["render_sum"].get<double>(), 1.5);
    EXPECT_EQ(t.render_rect.x0, e["render_rect"][0].get<int>());
    EXPECT_EQ(t.render_rect.y0, e["render_rect"][1].get<int>());
    EXPECT_EQ(t.render_rect.x1, e["render_rect"][2].get<int>());
    EXPECT_EQ(t.render_rect.y1, e["render_rect"][3].get<int>());
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(t.fov2[i], e["fov2"][i].get<double>(), 1e-12);
    // Stage 2 residuals and the refined pose of this crop.
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(t.rot6d[i], e["rot6d"][i].get<double>(), tol.rot6d);
      worst_res = std::max(worst_res, std::abs(t.rot6d[i] - e["rot6d"][i].get<double>()));
    }
    EXPECT_NEAR(t.z_res, e["z_res"].get<double>(), 1e-6);
    EXPECT_NEAR(t.xy_res.x(), e["xy_res"][0].get<double>(), 1e-6);
    EXPECT_NEAR(t.xy_res.y(), e["xy_res"][1].get<double>(), 1e-6);
    EXPECT_LT((t.cam_from_model.R - Mat3(e["R"])).cwiseAbs().maxCoeff(), tol.R);
    EXPECT_LT((t.cam_from_model.t - Vec3(e["t"])).cwiseAbs().maxCoeff(), tol.t_mm);
  }
  EXPECT_EQ(r.rot_crop, c["k_rot"].get<int>());
  EXPECT_EQ(r.trans_crop, c["k_trans"].get<int>());
  const double dR = (r.cam_from_model.R - Mat3(c["R"])).cwiseAbs().maxCoeff();
  const double dt = (r.cam_from_model.t - Vec3(c["t"])).cwiseAbs().maxCoeff();
  EXPECT_LT(dR, tol.R);
  EXPECT_LT(dt, tol.t_mm);
  std::printf(
      "[ %s ] crops %zu: max |d logit| %.2e, max |d rot6d| %.2e, render px diff %d, final "
      "|dR| %.2e, |dt| %.2e mm\n",
      label.c_str(), crops.size(), worst_logit, worst_res, worst_px, dR, dt);
}

}  // namespace fixture_check
}  // namespace bopeval

#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "dataset/json_io.h"

namespace bopeval {
namespace {

// hand_tracking_toolkit's reading of a cam_model (bop_toolkit's create_camera_model).
CameraModel FromCamModel(const Json& c) {
  CameraModel m;
  m.name = c["projection_model_type"].get<std::string>();
  EXPECT_TRUE(CameraModelTypeFromName(m.name, &m.type)) << m.name;
  m.width = c["image_width"].get<int>();
  m.height = c["image_height"].get<int>();
  const std::vector<double> p = c["projection_params"].get<std::vector<double>>();
  size_t first = 4;
  if (m.name == "CameraModelType.FISHEYE624" && p.size() == 15) {
    m.fx = m.fy = p[0];
    m.cx = p[1];
    m.cy = p[2];
    first = 3;
  } else {
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3];
  }
  for (size_t i = first; i < p.size(); ++i) m.coeffs[i - first] = p[i];
  return m;
}

// tests/data/camera_models/htt_projections.txt: eye_to_window of hand_tracking_toolkit's own
// Python on a grid of points (PinholePlane, Aria FISHEYE624 15-parameter, Quest3-like
// FISHEYE624 16-parameter, OculusVisionFishEye624).
TEST(CameraModel, EqualsHandTrackingToolkitOnAGrid) {
  std::ifstream in(std::string(BOPEVAL_TEST_DATA) + "/camera_models/htt_projections.txt");
  ASSERT_TRUE(in.good());
  std::map<int, CameraModel> cams;
  std::map<int, int> counts;
  std::string line;
  double worst = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    if (line.rfind("camera ", 0) == 0) {
      std::string word;
      int id;
      ls >> word >> id;
      std::string json;
      std::getline(ls, json);
      cams[id] = FromCamModel(ParseJsonText(json, "htt_projections.txt"));
      continue;
    }
    int id;
    double x, y, z, u, v;
    ls >> id >> x >> y >> z >> u >> v;
    ASSERT_TRUE(cams.count(id));
    const Eigen::Vector2d w = cams[id].EyeToWindow({x, y, z});
    // 1e-9 px. Projections that the fitted polynomials throw past 1e5 px (rays far outside
    // the field of view, two points) are compared relative to their size, 1e-13: numpy's
    // arctan2 differs from libm's atan2 by up to 1 ulp, and r^12 multiplies that by 12.
    const double tol_u = std::abs(u) < 1e5 ? 1e-9 : 1e-13 * std::abs(u);
    const double tol_v = std::abs(v) < 1e5 ? 1e-9 : 1e-13 * std::abs(v);
    EXPECT_NEAR(w[0], u, tol_u) << line;
    EXPECT_NEAR(w[1], v, tol_v) << line;
    if (std::abs(u) < 1e5 && std::abs(v) < 1e5)
      worst = std::max({worst, std::abs(w[0] - u), std::abs(w[1] - v)});
    ++counts[id];
  }
  ASSERT_EQ(cams.size(), 4u);
  for (const auto& [id, n] : counts) EXPECT_EQ(n, 435) << "camera " << id;
  RecordProperty("worst_px", std::to_string(worst));
}

TEST(CameraModel, PinholeKProjectsAsKTimesRt) {
  Eigen::Matrix3d K;
  K << 572.4114, 0.5, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  const CameraModel cam = CameraModel::FromK(K);
  Pose pose;
  pose.t = {10, -20, 800};
  Points3 pts(3, 2);
  pts << 1, -30, 2, 40, 3, 5;
  const auto uv = ProjectPoints(cam, pose, pts);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d h = K * (pose.R * pts.col(i) + pose.t);
    EXPECT_NEAR(uv(0, i), h[0] / h[2], 1e-12);
    EXPECT_NEAR(uv(1, i), h[1] / h[2], 1e-12);
  }
  Eigen::Matrix3d back;
  EXPECT_TRUE(cam.PinholeMatrix(&back));
  EXPECT_EQ(back, K);
}

TEST(CameraModel, FisheyeHasNoPinholeMatrixAndUnknownNamesAreRefused) {
  CameraModel fe;
  EXPECT_TRUE(CameraModelTypeFromName("CameraModelType.FISHEYE624", &fe.type));
  Eigen::Matrix3d K;
  EXPECT_FALSE(fe.PinholeMatrix(&K));
  CameraModelType t;
  EXPECT_FALSE(CameraModelTypeFromName("OpenCV", &t));
  EXPECT_FALSE(CameraModelTypeFromName("KANNALA", &t));
}

}  // namespace
}  // namespace bopeval

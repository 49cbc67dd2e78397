#include "metrics/pose_error.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace bopeval {
namespace {

Points3 Cube() {
  Points3 p(3, 8);
  int k = 0;
  for (int x : {-1, 1})
    for (int y : {-1, 1})
      for (int z : {-1, 1}) p.col(k++) = Eigen::Vector3d(10 * x, 10 * y, 10 * z);
  return p;
}

const std::vector<Pose> kIdentityOnly = {Pose{}};

TEST(PoseError, TranslationOnly) {
  const Points3 pts = Cube();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d tg(0, 0, 500), te(3, 4, 500);
  EXPECT_DOUBLE_EQ(Add({I, te}, {I, tg}, pts), 5.0);
  EXPECT_DOUBLE_EQ(Mssd({I, te}, {I, tg}, pts, kIdentityOnly), 5.0);
  EXPECT_DOUBLE_EQ(Te({I, te}, {I, tg}), 5.0);
  EXPECT_DOUBLE_EQ(Re(Pose{I}, Pose{I}), 0.0);
  // Translation parallel to the image plane at depth 500 + z: vertex shift
  // in pixels = f * 5 / Z; max at the nearest vertices (Z = 490).
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  EXPECT_NEAR(Mspd({I, te}, {I, tg}, K, pts, kIdentityOnly), 500.0 * 5.0 / 490.0, 1e-9);
  EXPECT_NEAR(Proj({I, te}, {I, tg}, K, pts), 0.5 * (500.0 * 5 / 490 + 500.0 * 5 / 510), 1e-9);
}

TEST(PoseError, RotationAndSymmetry) {
  const Points3 pts = Cube();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0, 0, 500);
  EXPECT_NEAR(Re(Pose{Rz}, Pose{I}), 90.0, 1e-12);
  // A cube is symmetric under 90 deg about z: ADI and symmetric MSSD are 0.
  EXPECT_NEAR(Adi({Rz, t}, {I, t}, pts), 0.0, 1e-12);
  std::vector<Pose> syms = {Pose{}, Pose{Rz, Eigen::Vector3d::Zero()}};
  EXPECT_NEAR(Mssd({Rz, t}, {I, t}, pts, syms), 0.0, 1e-12);
  // Without the symmetry each vertex moves by |(x,y) - (-y,x)| = sqrt(2 (x^2 + y^2)) = 20.
  EXPECT_NEAR(Mssd({Rz, t}, {I, t}, pts, kIdentityOnly), 20.0, 1e-12);
  EXPECT_NEAR(Add({Rz, t}, {I, t}, pts), 20.0, 1e-12);
}

TEST(PoseError, Precheck) {
  EXPECT_TRUE(CentersFarApart(Eigen::Vector3d(0, 0, 100), Eigen::Vector3d(0, 0, 200), 100.0));
  EXPECT_FALSE(CentersFarApart(Eigen::Vector3d(0, 0, 100), Eigen::Vector3d(0, 0, 199), 100.0));
}

TEST(PoseError, ReUsesInverseAndClamps) {
  // Slightly non-orthonormal R: trace may exceed 3; clamp keeps acos finite.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * (1 + 1e-9);
  EXPECT_EQ(Re(Pose{R}, Pose{}), 0.0);
}

}  // namespace
}  // namespace bopeval

namespace bopeval {
namespace {

TEST(PoseError, AdiWithModelIndexEqualsPerCallTree) {
  // A lumpy point set and a few poses; the model-frame index must give the same ADI.
  Points3 pts(3, 300);
  for (int i = 0; i < 300; ++i)
    pts.col(i) = Eigen::Vector3d(std::sin(i * 0.7) * 40, std::cos(i * 1.3) * 25, (i % 17) * 3.0);
  const ModelNnIndex index(pts);
  const Eigen::Vector3d t_g(5, -3, 600);
  const Eigen::Matrix3d R_g =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix3d R_e =
        Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d(3, -1, 2).normalized()).toRotationMatrix() * R_g;
    const Eigen::Vector3d t_e = t_g + Eigen::Vector3d(k, -2.0 * k, 0.5 * k);
    EXPECT_NEAR(Adi({R_e, t_e}, {R_g, t_g}, pts, index), Adi({R_e, t_e}, {R_g, t_g}, pts), 1e-12)
        << k;
  }
  // A non-orthonormal R falls back to the exact per-call search.
  Eigen::Matrix3d R_bad = R_g;
  R_bad(0, 0) *= 1.01;
  EXPECT_EQ(Adi({R_bad, t_g}, {R_g, t_g}, pts, index), Adi({R_bad, t_g}, {R_g, t_g}, pts));
}

// MSPD / proj through a camera model: cam_K is the K overload to the bit; a PinholePlane
// cam_model with the same fx, fy, cx, cy agrees with it to 1e-9 px (x/z*f + c instead of
// (f x + c z)/z); a fisheye differs from the pinhole and is symmetric in est / GT.
TEST(CameraModelErrors, MspdAndProjThroughTheCamera) {
  Points3 pts(3, 5);
  pts << 10, -20, 30, 0, 5, 4, 8, -16, 2, 25, -7, 3, 9, 1, -30;
  Eigen::Matrix3d K;
  K << 600.5, 0, 320.25, 0, 601.5, 240.75, 0, 0, 1;
  const Pose gt{Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                {15, -10, 700}};
  const Pose est{
      Eigen::AngleAxisd(0.32, Eigen::Vector3d(1, 2, 2.9).normalized()).toRotationMatrix(),
      {17, -8, 690}};
  const std::vector<Pose> syms = {
      Pose{},
      Pose{Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0, 0, 0}}};
  const CameraModel k = CameraModel::FromK(K);
  EXPECT_EQ(Mspd(est, gt, k, pts, syms), Mspd(est, gt, K, pts, syms));
  EXPECT_EQ(Proj(est, gt, k, pts), Proj(est, gt, K, pts));
  CameraModel plane;
  plane.type = CameraModelType::kPinholePlane;
  plane.fx = 600.5, plane.fy = 601.5, plane.cx = 320.25, plane.cy = 240.75;
  EXPECT_NEAR(Mspd(est, gt, plane, pts, syms), Mspd(est, gt, K, pts, syms), 1e-9);
  EXPECT_NEAR(Proj(est, gt, plane, pts), Proj(est, gt, K, pts), 1e-9);
  CameraModel fish = plane;
  fish.type = CameraModelType::kFisheye624;
  fish.coeffs = {0.4, -0.49, 0.09, 1.18, -1.68, 0.67, 4e-4, -1e-4, -4e-4, 1e-4, 2e-4, -1e-4};
  const double m = Mspd(est, gt, fish, pts, syms);
  EXPECT_GT(std::abs(m - Mspd(est, gt, K, pts, syms)), 1e-3);
  EXPECT_EQ(Mspd(gt, gt, fish, pts, syms), 0.0);
  // The value from the definition: min over symmetries of the max pixel distance.
  double best = 1e300;
  for (const Pose& s : syms) {
    double mx = 0;
    for (int i = 0; i < pts.cols(); ++i) {
      const Pose g = gt * s;
      mx = std::max(mx, (fish.EyeToWindow(est * Eigen::Vector3d(pts.col(i))) -
                         fish.EyeToWindow(g * Eigen::Vector3d(pts.col(i))))
                            .norm());
    }
    best = std::min(best, mx);
  }
  EXPECT_NEAR(m, best, 1e-12);
}

}  // namespace
}  // namespace bopeval

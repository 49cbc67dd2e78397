#include "core/pose.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace bopeval {
namespace {

Pose Example(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  return {Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(), t};
}

TEST(Pose, DefaultIsIdentity) {
  const Pose p;
  EXPECT_EQ(p.R, Eigen::Matrix3d::Identity());
  EXPECT_EQ(p.t, Eigen::Vector3d::Zero());
  EXPECT_EQ(p * Eigen::Vector3d(1, -2, 3), Eigen::Vector3d(1, -2, 3));
}

TEST(Pose, HelpersComputeTheWrittenOutExpressions) {
  const Pose b_from_a = Example(0.7, {1, 2, 3}, {10, -20, 700});
  const Pose a_from_c = Example(-1.3, {-2, 0.5, 1}, {3.5, 0.25, -8});
  const Eigen::Vector3d x(12.5, -3.25, 40.125);
  // Bit-identical to the loose R, t code the helpers replace.
  EXPECT_EQ(b_from_a * x, Eigen::Vector3d(b_from_a.R * x + b_from_a.t));
  const Pose b_from_c = b_from_a * a_from_c;
  EXPECT_EQ(b_from_c.R, Eigen::Matrix3d(b_from_a.R * a_from_c.R));
  EXPECT_EQ(b_from_c.t, Eigen::Vector3d(b_from_a.R * a_from_c.t + b_from_a.t));
  Points3 pts(3, 2);
  pts.col(0) = x;
  pts.col(1) = -2.0 * x;
  const Points3 moved = b_from_a * pts;
  const Points3 expected = (b_from_a.R * pts).colwise() + b_from_a.t;
  EXPECT_EQ(moved, expected);
  EXPECT_EQ(Eigen::Vector3d(moved.col(1)), b_from_a * Eigen::Vector3d(pts.col(1)));
  // Chaining frames: x_b of x_c through a.
  EXPECT_LT((b_from_c * x - b_from_a * (a_from_c * x)).norm(), 1e-12);
}

TEST(Pose, InverseMapsBack) {
  const Pose b_from_a = Example(2.1, {0, 1, 1}, {-5, 7, 300});
  const Pose a_from_b = b_from_a.Inverse();
  EXPECT_EQ(a_from_b.R, Eigen::Matrix3d(b_from_a.R.inverse()));
  EXPECT_EQ(a_from_b.t, Eigen::Vector3d(-(a_from_b.R * b_from_a.t)));
  const Eigen::Vector3d x(1, 2, 3);
  EXPECT_LT((a_from_b * (b_from_a * x) - x).norm(), 1e-12);
  const Pose id = a_from_b * b_from_a;
  EXPECT_LT((id.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(id.t.norm(), 1e-12);
  // Not only rotations: the general 3x3 inverse.
  Pose scaled = b_from_a;
  scaled.R *= 2.0;
  EXPECT_LT((scaled.Inverse() * (scaled * x) - x).norm(), 1e-12);
}

}  // namespace
}  // namespace bopeval

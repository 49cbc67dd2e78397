// Pose: a rigid transform between two named frames (COLMAP's Rigid3d convention).
//
// A variable named b_from_a maps points of frame a to frame b:
//     x_b = R * x_a + t
// e.g. cam_from_model (a BOP pose, cam_R_m2c / cam_t_m2c): x_cam = R * x_model + t, t in mm;
// model_from_model_sym (a symmetry of an object): x_model = R * x_model_sym + t.
// Frames chain right to left: b_from_a * a_from_c = b_from_c.
//
// R is not required to be a rotation (results files carry R as written); every helper computes
// the plain matrix expression shown beside it, so results are bit-identical to writing it out.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace bopeval {

// 3 x N points, one per column.
using Points3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  // x_b = R * x_a + t.
  Eigen::Vector3d operator*(const Eigen::Vector3d& x_a) const { return R * x_a + t; }
  // Every column: (R * pts_a).colwise() + t.
  Points3 operator*(const Points3& pts_a) const { return (R * pts_a).colwise() + t; }
  // b_from_a * a_from_c = b_from_c: R * R_ac, R * t_ac + t.
  Pose operator*(const Pose& a_from_c) const { return {R * a_from_c.R, R * a_from_c.t + t}; }
  // a_from_b: R^-1 (the general 3x3 inverse, not R^T), -(R^-1 t).
  Pose Inverse() const {
    Pose a_from_b;
    a_from_b.R = R.inverse();
    a_from_b.t = -(a_from_b.R * t);
    return a_from_b;
  }
};

}  // namespace bopeval

#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bopeval {

CameraModel CameraModel::FromK(const Eigen::Matrix3d& K) {
  CameraModel c;
  c.type = CameraModelType::kPinholeK;
  c.K = K;
  return c;
}

bool CameraModel::PinholeMatrix(Eigen::Matrix3d* K_out) const {
  switch (type) {
    case CameraModelType::kPinholeK:
      *K_out = K;
      return true;
    case CameraModelType::kPinholePlane:
      *K_out << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
      return true;
    case CameraModelType::kFisheye624:
      break;
  }
  return false;
}

Eigen::Vector2d CameraModel::EyeToWindow(const Eigen::Vector3d& v) const {
  switch (type) {
    case CameraModelType::kPinholeK: {
      const Eigen::Vector3d h = K * v;
      return {h[0] / h[2], h[1] / h[2]};
    }
    case CameraModelType::kPinholePlane:
      // PerspectiveProjection.project, NoDistortion, q * f + c.
      return {v[0] / v[2] * fx + cx, v[1] / v[2] * fy + cy};
    case CameraModelType::kFisheye624: {
      // ArctanProjection.project (eps = 2^-128).
      const double r = std::sqrt(v[0] * v[0] + v[1] * v[1]);
      const double s = std::atan2(r, v[2]) / std::max(r, std::ldexp(1.0, -128));
      const double px = v[0] * s, py = v[1] * s;
      // OVR624Distortion.evaluate, in its order of operations.
      const auto& [k1, k2, k3, k4, k5, k6, p1, p2, s1, s2, s3, s4] = coeffs;
      const double pi2 = std::numbers::pi * std::numbers::pi;
      double r2 = std::clamp(px * px + py * py, -pi2, pi2);
      double r4 = r2 * r2;
      const double r6 = r2 * r4;
      const double r8 = r4 * r4;
      const double r10 = r4 * r6;
      const double r12 = r6 * r6;
      const double radial = 1 + k1 * r2 + k2 * r4 + k3 * r6 + k4 * r8 + k5 * r10 + k6 * r12;
      double x = px * radial, y = py * radial;
      const double x2 = x * x;
      const double y2 = y * y;
      const double xy = x * y;
      r2 = x2 + y2;
      x += 2 * p2 * xy + p1 * (r2 + 2 * x2);
      y += 2 * p1 * xy + p2 * (r2 + 2 * y2);
      r4 = r2 * r2;
      x += s1 * r2 + s2 * r4;
      y += s3 * r2 + s4 * r4;
      return {x * fx + cx, y * fy + cy};
    }
  }
  return {0, 0};
}

Eigen::Matrix<double, 2, Eigen::Dynamic> ProjectPoints(const CameraModel& camera,
                                                       const Pose& cam_from_model,
                                                       const Points3& pts) {
  Eigen::Matrix<double, 2, Eigen::Dynamic> out(2, pts.cols());
  if (camera.IsPinholeK()) {
    // metrics/pose_error's ProjectPoints: P = K [R | t], h = P x.
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = camera.K * cam_from_model.R;
    P.col(3) = camera.K * cam_from_model.t;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      const Eigen::Vector3d h = P.leftCols<3>() * pts.col(i) + P.col(3);
      out(0, i) = h[0] / h[2];
      out(1, i) = h[1] / h[2];
    }
    return out;
  }
  const Points3 eye = cam_from_model * pts;  // transform_pts_Rt: R pts + t
  for (Eigen::Index i = 0; i < pts.cols(); ++i) out.col(i) = camera.EyeToWindow(eye.col(i));
  return out;
}

bool CameraModelTypeFromName(const std::string& name, CameraModelType* type) {
  if (name == "PinholePlane") {
    *type = CameraModelType::kPinholePlane;
    return true;
  }
  if (name == "CameraModelType.FISHEYE624" || name == "OculusVisionFishEye624") {
    *type = CameraModelType::kFisheye624;
    return true;
  }
  return false;
}

}  // namespace bopeval

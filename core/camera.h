// Camera models: BOP-Classic's pinhole cam_K and the `cam_model` descriptions of BOP-H3
// (HOT3D), projected as hand_tracking_toolkit's camera.py does (the library bop_toolkit's
// pose_error_htt.py calls). See data_specs/camera_models.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "core/pose.h"

namespace bopeval {

enum class CameraModelType {
  kPinholeK,      // cam_K: x = K [R|t] X, full K (skew included), bop_toolkit's pose_error.py
  kPinholePlane,  // cam_model "PinholePlane": fx, fy, cx, cy, no distortion
  kFisheye624,    // cam_model "CameraModelType.FISHEYE624" / "OculusVisionFishEye624":
                  // arctan projection, 6 radial, 2 tangential, 4 thin-prism coefficients
};

struct CameraModel {
  CameraModelType type = CameraModelType::kPinholeK;
  std::string name;  // projection_model_type as in the file ("" for cam_K)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // kPinholeK only
  int width = 0, height = 0;                        // cam_model's image_width / image_height
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // k1..k6, p1, p2, s1..s4 (kFisheye624), in hand_tracking_toolkit's order.
  std::array<double, 12> coeffs{};

  static CameraModel FromK(const Eigen::Matrix3d& K);

  // True for cam_K (projection through K as bop_toolkit's pose_error.py does it).
  bool IsPinholeK() const { return type == CameraModelType::kPinholeK; }
  // The model's K when it is a pinhole (cam_K, or PinholePlane as [fx 0 cx; 0 fy cy; 0 0 1]);
  // false for a fisheye.
  bool PinholeMatrix(Eigen::Matrix3d* K_out) const;

  // Window (pixel) coordinates of a point in camera coordinates: hand_tracking_toolkit's
  // CameraModel.eye_to_window (project, distort, q * f + c) for cam_model, K v / (K v)_z for
  // cam_K.
  Eigen::Vector2d EyeToWindow(const Eigen::Vector3d& v) const;
};

// Pixel coordinates (2 x N) of the points pts posed by cam_from_model. For cam_K this is
// K * [R | t] * pts with bop_toolkit's (and metrics/pose_error's ProjectPoints') arithmetic;
// for a cam_model, eye_to_window(R * pts + t) (bop_toolkit's project_pts_htt).
Eigen::Matrix<double, 2, Eigen::Dynamic> ProjectPoints(const CameraModel& camera,
                                                       const Pose& cam_from_model,
                                                       const Points3& pts);

// The model types bopeval reads, by projection_model_type (hand_tracking_toolkit's
// model_by_name keys it supports); false for any other name.
bool CameraModelTypeFromName(const std::string& name, CameraModelType* type);

}  // namespace bopeval

// Per-scene annotation files: scene_camera.json, scene_gt.json,
// scene_gt_info.json (BOP format; see data_specs/dataset.md).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"

namespace bopeval {

struct CameraInfo {
  // Full cam_K, skew included; for a `cam_model` entry its pinhole matrix
  // [fx 0 cx; 0 fy cy; 0 0 1] (PinholePlane) or identity (fisheye: use `model`).
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double depth_scale = 1.0;  // raw depth * depth_scale = mm
  // The projection: CameraModel::FromK(K) for cam_K, else the `cam_model` description
  // (BOP-H3, core/camera.h). HasCamModel(): the entry had `cam_model`, not `cam_K`.
  CameraModel model;
  bool HasCamModel() const { return !model.IsPinholeK(); }
};

struct GtInstance {
  int obj_id = 0;
  Pose cam_from_model;  // cam_R_m2c, cam_t_m2c (mm)
};

struct GtInfo {
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  long px_count_all = 0;
  long px_count_valid = 0;
  long px_count_visib = 0;
  double visib_fract = 0.0;
};

using SceneCamera = std::map<int, CameraInfo>;           // im_id -> camera
using SceneGt = std::map<int, std::vector<GtInstance>>;  // im_id -> instances (gt_id order)
using SceneGtInfo = std::map<int, std::vector<GtInfo>>;  // im_id -> info (gt_id order)

SceneCamera LoadSceneCamera(const std::filesystem::path& path);
SceneGt LoadSceneGt(const std::filesystem::path& path);
// Only visib_fract is required; the other fields are read when present.
SceneGtInfo LoadSceneGtInfo(const std::filesystem::path& path);

// Writes scene_gt_info.json in bop_toolkit's layout.
std::string SceneGtInfoJsonText(const SceneGtInfo& info);

}  // namespace bopeval

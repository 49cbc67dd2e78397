// Writers for BOP dataset files, in the byte format of bop_toolkit's inout.save_json (see
// data_specs/dataset.md): scene_gt.json, scene_camera.json, models_info.json, camera.json,
// test_targets_bop19.json / _bop24.json, ASCII PLY models. RGB PNGs: dataset/image.h. BOP'22
// detections: dataset/detections.h.
//
// The *JsonText functions return the file content; write it with WriteFileAtomic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/image.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "dataset/targets.h"

namespace bopeval {

// scene_gt.json: {"im_id": [{"cam_R_m2c": [9], "cam_t_m2c": [3], "obj_id": id}, ...]}.
std::string SceneGtJsonText(const SceneGt& gt);

// scene_camera.json: {"im_id": {"cam_K": [9], "depth_scale": s}}.
std::string SceneCameraJsonText(const SceneCamera& camera);

// models_info.json keyed by obj_id: diameter, min_*, size_*, and symmetries_discrete
// (16 numbers, row-major) / symmetries_continuous ({"axis", "offset"}) when present. Axis
// components that are integers are written as integers ([0, 0, 1]), as in the BOP files.
std::string ModelsInfoJsonText(const std::map<int, ModelInfo>& info);

// The dataset's camera.json (sensor parameters; not used by the evaluation).
struct DatasetCamera {
  double fx = 572.0, fy = 572.0, cx = 320.0, cy = 240.0;
  int width = 640, height = 480;
  double depth_scale = 1.0;
};
std::string CameraJsonText(const DatasetCamera& camera);

// test_targets_bop19.json: entries with obj_id >= 0 are written as
// {"im_id", "inst_count", "obj_id", "scene_id"}; others (BOP'24 image targets) as
// {"im_id", "scene_id"}. Order as given.
std::string TargetsJsonText(const std::vector<Target>& targets);

struct PlyWriteOptions {
  std::string comment;  // one "comment" header line when non-empty
  // Vertex coordinates are declared "double" and written as the shortest decimal that
  // reads back to the same double (fixed notation), so every PLY reader (float32 or float64)
  // and bop_toolkit's text parser see the same values.
  bool double_coordinates = true;
};
// ASCII PLY: x y z [nx ny nz (float, 6 decimals)] and triangle faces
// ("property list uchar int vertex_indices"). normals: 3 x N or nullptr.
std::string PlyText(const ObjectModel& model,
                    const Eigen::Matrix<double, 3, Eigen::Dynamic>* normals,
                    const PlyWriteOptions& options = {});

// Shortest decimal in fixed notation that reads back to v ("43.0676123", "2", "-0.5").
std::string ShortestFixed(double v);

}  // namespace bopeval

// Object models (models_eval/*.ply) and their models_info.json entries.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <vector>

namespace bopeval {

// A triangle mesh in model coordinates (mm). Vertices keep the PLY file's
// order (MSSD/MSPD/ADD use all of them, ADD's mean depends on nothing else).
struct ObjectModel {
  int obj_id = 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> vertices;  // 3 x N, float32 values from the file
  Eigen::Matrix<int, 3, Eigen::Dynamic> faces;        // 3 x F vertex indices
};

// Loads a PLY (ASCII or binary) with bopeval's reader (dataset/ply_reader.h): vertices in file
// order, triangles. Throws InputError when the file is missing or malformed, has no vertices
// or (require_faces) no triangle faces, or has polygons that are not triangles.
ObjectModel LoadPlyModel(const std::filesystem::path& path, int obj_id, bool require_faces = true);

struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // as in the file (not normalised)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

struct ModelInfo {
  double diameter = 0.0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();   // min_x, min_y, min_z
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // size_x, size_y, size_z
  std::vector<Eigen::Matrix4d> symmetries_discrete;
  std::vector<ContinuousSymmetry> symmetries_continuous;
};

// models_info.json keyed by obj_id.
std::map<int, ModelInfo> LoadModelsInfo(const std::filesystem::path& path);

}  // namespace bopeval

// Paths of a BOP dataset split, as bop_toolkit's dataset_params builds them. Per-scene files
// follow the scene's SensorLayout (DatasetParams::Layout): BOP-Classic scene_gt.json, rgb/,
// or the eval sensor's scene_gt_{sensor}.json, {modality}_{sensor}/ (data_specs/multi_sensor.md).
#pragma once

#include <filesystem>
#include <string>

#include "dataset/dataset_params.h"

namespace bopeval {

class BopPaths {
 public:
  BopPaths(std::filesystem::path datasets_path, DatasetParams params)
      : root_(std::move(datasets_path)), params_(std::move(params)) {}

  const DatasetParams& params() const { return params_; }
  std::filesystem::path DatasetDir() const { return root_ / params_.folder; }
  std::filesystem::path ModelsEvalDir() const { return DatasetDir() / "models_eval"; }
  std::filesystem::path ModelsInfo() const { return ModelsEvalDir() / "models_info.json"; }
  std::filesystem::path Model(int obj_id) const;
  std::filesystem::path Targets(const std::string& filename) const {
    return DatasetDir() / filename;
  }
  std::filesystem::path SplitDir() const { return DatasetDir() / params_.SplitFolder(); }
  std::filesystem::path SceneDir(int scene_id) const;
  // scene_camera[_{sensor}].json etc.; throws std::invalid_argument for a scene id outside
  // the dataset's sensor rules (HOT3D).
  std::filesystem::path SceneCamera(int scene_id) const {
    return SceneFile(scene_id, "scene_camera");
  }
  std::filesystem::path SceneGt(int scene_id) const { return SceneFile(scene_id, "scene_gt"); }
  std::filesystem::path SceneGtInfo(int scene_id) const {
    return SceneFile(scene_id, "scene_gt_info");
  }
  std::filesystem::path Depth(int scene_id, int im_id) const;
  std::filesystem::path Rgb(int scene_id, int im_id) const;
  std::filesystem::path Mask(int scene_id, int im_id, int gt_id) const;
  std::filesystem::path MaskVisib(int scene_id, int im_id, int gt_id) const;

 private:
  std::filesystem::path SceneFile(int scene_id, const char* stem) const;

  std::filesystem::path root_;
  DatasetParams params_;
};

}  // namespace bopeval

// Everything an evaluation reads, loaded and validated up front so that bad
// input fails before any output is written.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "dataset/bop_dataset.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "symmetry/symmetry.h"

namespace bopeval {

struct SceneData {
  SceneCamera camera;
  SceneGt gt;
  SceneGtInfo gt_info;
};

struct DatasetLoadOptions {
  std::filesystem::path datasets_path;
  std::string targets_filename = "test_targets_bop19.json";
  DatasetOverrides overrides;
  bool load_meshes = true;  // models_eval PLYs (not needed to score existing error files)
  SymmetryOptions symmetry;
};

// The dataset side: parameters, models, symmetries, targets, target scenes.
struct DatasetData {
  DatasetParams params;
  std::filesystem::path datasets_path;
  std::map<int, ModelInfo> models_info;
  std::map<int, ObjectModel> models;
  std::map<int, std::vector<Pose>> symmetries;  // model_from_model_sym per object
  std::vector<SceneTargets> targets;
  std::map<int, SceneData> scenes;  // every target scene

  BopPaths paths() const { return BopPaths(datasets_path, params); }
};

DatasetData LoadDatasetData(const std::string& dataset, const std::string& split,
                            const std::string& split_type, const DatasetLoadOptions& opt);

// Estimates grouped by (scene, im, obj) in file order: the position is est_id.
using EstimateKey = std::tuple<int, int, int>;
struct ResultsData {
  std::filesystem::path path;
  ResultFileName name;
  std::vector<Estimate> estimates;
  std::map<EstimateKey, std::vector<int>> groups;  // indices into estimates
  TimingInfo timing;
};

// Loads and validates the CSV against the dataset: unknown obj_id, scenes
// or images that the dataset does not have, inconsistent times are errors
// naming the file, line and field.
ResultsData LoadResults(const std::filesystem::path& csv, const DatasetData& data,
                        const CsvOptions& csv_opt = {});

}  // namespace bopeval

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

// The input side that every protocol shares (BOP'19, BOP'24, the paper metrics, overlays):
// where the datasets are, the targets file, overrides of bop_toolkit's dataset table, the
// sampling of continuous symmetries and the checks of the results CSV. Each protocol's
// options struct holds one (`input`).
struct DatasetOptions {
  std::filesystem::path datasets_path;
  // In the dataset folder, or a path (e.g. a keyframe list).
  std::string targets_filename = "test_targets_bop19.json";
  DatasetOverrides overrides;
  SymmetryOptions symmetry;
  CsvOptions csv;
  bool load_meshes = true;  // models_eval PLYs (not needed to score existing error files)

  // Throws std::invalid_argument naming the option: no datasets path, an empty targets file
  // name, a rotation tolerance that is negative or not finite, a symmetry step outside
  // (0, pi], an image size override <= 0, a negative or duplicated object id.
  void Check() const;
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
                            const std::string& split_type, const DatasetOptions& opt);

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
// or images that the dataset does not have, inconsistent times, and a file
// without any estimate are errors naming the file, line and field.
ResultsData LoadResults(const std::filesystem::path& csv, const DatasetData& data,
                        const CsvOptions& csv_opt = {});

// The checks of LoadDatasetData and LoadResults on every file, each distinct dataset loaded
// once (and freed before the next): multi-file commands call it before the first file runs,
// so that a bad later file stops the run before anything is written.
void ValidateResultsFiles(const std::vector<std::filesystem::path>& csvs,
                          const DatasetOptions& opt);

// The same checks on estimates already parsed (and validated: ValidateEstimates), e.g. made in
// memory by the Python module; errors name `file` and each estimate's `line`. `name` is left
// empty (no file name to parse), `path` is `file`.
ResultsData MakeResults(std::vector<Estimate> estimates, const std::string& file,
                        const DatasetData& data);

}  // namespace bopeval

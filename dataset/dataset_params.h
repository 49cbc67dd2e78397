// bop_toolkit's per-dataset parameter table (dataset_params.py), with
// overrides for datasets that are not in it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bopeval {

// Where one scene's files are for the sensor and modality that the evaluation uses
// (bop_toolkit's scene_tpaths_keys with eval_sensor / eval_modality). BOP-Classic: sensor
// empty, scene_camera.json, scene_gt.json, ..., rgb/ (gray/ for ITODD), depth/. BOP-Industrial
// (ipd, xyzibd, itoddmv): scene_camera_{sensor}.json, ..., mask_visib_{sensor}/,
// {modality}_{sensor}/, depth_{sensor}/. HOT3D: the modality names the annotation files
// (scene_camera_{modality}.json, mask_visib_{modality}/) and the image folder ({modality}/).
struct SensorLayout {
  std::string sensor;             // "" for BOP-Classic
  std::string modality;           // "rgb", "gray", "gray1", ... ("" for BOP-Classic)
  std::string annotation_suffix;  // "", "_photoneo", "_rgb": scene_gt{suffix}.json, mask{suffix}/
  std::string image_dir;          // "rgb", "gray", "rgb_photoneo", "gray1"
  std::string depth_dir;          // "depth", "depth_photoneo"; "" when the sensor has no depth
  std::string image_ext = ".png", depth_ext = ".png";
  int im_width = 640, im_height = 480;  // MSPD normalisation (640 / width), renderer
};

// The eval sensor of a range of scene ids (HOT3D: Quest3 or Aria by scene id).
struct SceneSensorRule {
  int first_scene = 0, last_scene = 0;  // inclusive
  SensorLayout layout;
};

struct DatasetParams {
  std::string name;        // as in the result file name ("hbs", "tless", ...)
  std::string folder;      // dataset folder under datasets_path ("hb" for "hbs")
  std::string split;       // "test", "val", ...
  std::string split_type;  // resolved ("primesense" for T-LESS/HB test), may be empty
  int im_width = 640;      // nominal image size (renderer, MSPD normalisation)
  int im_height = 480;
  std::vector<int> scene_ids;          // scenes of the split (for scene_recalls)
  std::vector<int> obj_ids;            // objects of the dataset
  std::vector<int> symmetric_obj_ids;  // ADI instead of ADD for error type "ad"
  std::optional<double> vsd_delta;     // mm; absent: BOP'19 VSD is not defined
  std::string depth_ext = ".png";
  std::string rgb_ext = ".png";
  bool known = true;  // false when built from overrides only
  // Multi-sensor datasets (BOP-H3, BOP-Industrial): the eval sensor per scene id range. Empty:
  // BOP-Classic, one layout for every scene from the fields above.
  std::vector<SceneSensorRule> sensors;
  // bop_toolkit's supported_error_types; empty: every error type.
  std::vector<std::string> supported_error_types;

  std::string SplitFolder() const { return split_type.empty() ? split : split + "_" + split_type; }
  // MSPD's normalisation 640 / W with the dataset's nominal width (BOP-Classic), or with the
  // width of the scene's eval sensor.
  double MspdFactor() const { return 640.0 / im_width; }
  double MspdFactor(int scene_id) const { return 640.0 / Layout(scene_id).im_width; }
  // The files of a scene. Throws std::invalid_argument for a scene id outside every rule of a
  // multi-sensor dataset (HOT3D: "scene_id N not part of hot3d valid scenes").
  SensorLayout Layout(int scene_id) const;
  bool MultiSensor() const { return !sensors.empty(); }
  // Throws std::invalid_argument "dataset 'hot3d': error type 'vsd' is not supported ..." when
  // bop_toolkit's table does not list the error type for the dataset.
  void CheckErrorType(const std::string& error_type) const;
};

// Values that replace (or, for unknown datasets, supply) table entries.
struct DatasetOverrides {
  std::optional<int> im_width, im_height;
  std::optional<double> vsd_delta;
  std::optional<std::vector<int>> symmetric_obj_ids;
  std::optional<std::vector<int>> obj_ids;
  std::optional<std::vector<int>> scene_ids;
  std::optional<std::string> split_type;
};

// Table lookup. Unknown dataset names are accepted when overrides give the
// image size; obj_ids / scene_ids then come from the models_info.json and
// the scene folders found under datasets_path. Throws std::invalid_argument
// for an unknown dataset without overrides.
DatasetParams GetDatasetParams(const std::string& dataset, const std::string& split,
                               const std::string& split_type,
                               const DatasetOverrides& overrides = {},
                               const std::filesystem::path& datasets_path = {});

std::vector<std::string> KnownDatasetNames();

// A result file name <method>_<dataset>-<split>[-<split_type>][_...].<ext>.
struct ResultFileName {
  std::string result_name;  // basename up to the first '.'
  std::string method, dataset, split, split_type;
};
// Throws InputError when the name does not follow the rule.
ResultFileName ParseResultFileName(const std::filesystem::path& path);

}  // namespace bopeval

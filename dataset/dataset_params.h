// bop_toolkit's per-dataset parameter table (dataset_params.py), with
// overrides for datasets that are not in it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bopeval {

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

  std::string SplitFolder() const { return split_type.empty() ? split : split + "_" + split_type; }
  double MspdFactor() const { return 640.0 / im_width; }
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

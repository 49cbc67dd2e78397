// The gt-info pipeline of a dataset split (`bopeval gt-info`): scene_gt_info.json, mask/ and
// mask_visib/ of every image from its GT poses and test depth, as bop_toolkit's
// calc_gt_info.py and calc_gt_masks.py write them (per image: annotate/gt_info.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "annotate/gt_info.h"
#include "dataset/dataset_params.h"

namespace bopeval {

struct GtInfoRunOptions {
  std::filesystem::path datasets_path;
  std::string dataset;  // BOP name, e.g. "lmo"
  std::string split = "test";
  std::string split_type;      // e.g. "primesense"; empty: the dataset's default
  DatasetOverrides overrides;  // image size for datasets outside bop_toolkit's table
  std::vector<int> scenes;     // empty: every scene folder of the split
  // OUT/<dataset>/<split>/<scene>/...; empty: "gt_info" (or the dataset itself with in_place).
  std::filesystem::path out_dir;
  bool in_place = false;  // write into the dataset's scene folders
  // Meshes: models_<TYPE>/; empty: models/ (models_cad/ for T-LESS), as calc_gt_info.py.
  std::string model_type;
  GtInfoOptions gt_info;  // delta (15 mm; 5 for ITODD/PBR), masks on/off
  bool quiet = false;     // no progress line
  // Throws std::invalid_argument for a missing path or name, out_dir with in_place, delta < 0 or
  // NaN.
  void Check() const;
};

// Loads every scene first (bad input fails before anything is written), computes every image
// in parallel, stages the files and moves them into place only when all succeeded. Returns
// the folder written (the split folder, or OUT/<dataset>/<split>).
std::filesystem::path RunGtInfo(const GtInfoRunOptions& options);

}  // namespace bopeval

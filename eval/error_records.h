// Per-estimate error records and bop_toolkit's errors_<scene>.json files.
#pragma once

#include <filesystem>
#include <map>
#include <vector>

#include "eval/error_type.h"

namespace bopeval {

struct GtError {
  int gt_id = 0;
  std::vector<double> values;  // 1 value (mssd, ...), 2 (rete), or one per tau (vsd)
  double visib_fract = 0.0;
};

struct ErrorRecord {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int est_id = 0;
  double score = 0.0;
  std::vector<GtError> errors;  // ascending gt_id
};

// Records of one scene, in processing order.
using SceneErrors = std::vector<ErrorRecord>;
// scene_id -> records; iteration order follows `scene_order` where given.
struct ErrorSet {
  ErrorType type = ErrorType::kMssd;
  int n_top = -1;
  std::vector<int> scene_order;
  std::map<int, SceneErrors> scenes;
};

// The text of errors_<scene>.json holding value `value_index` of each GT
// error (the tau index for VSD, -1 = the whole list).
std::string ErrorFileText(const SceneErrors& records, int value_index = -1);

// Reads an errors_<scene>.json (ours or bop_toolkit's).
SceneErrors LoadErrorFile(const std::filesystem::path& path);

}  // namespace bopeval

// The scores stage (bop_toolkit's eval_calc_scores.py, pose_matching.py and
// score.py for localization, spec §5).
#pragma once

#include <filesystem>
#include <map>
#include <vector>

#include "dataset/json_io.h"
#include "eval/error_records.h"
#include "eval/eval_data.h"

namespace bopeval {

struct ScoresOptions {
  // < 0 (BOP'19): the inst_count most visible GT per target object are valid;
  // >= 0: a GT is valid when its object is a target and visib_fract >= it.
  double visib_gt_min = -1;
  int n_top = -1;
};

// One record per GT instance of every target image (matches_*.json).
struct MatchRecord {
  int scene_id = 0, im_id = 0, obj_id = 0, gt_id = 0;
  int est_id = -1;
  double score = -1;
  std::vector<double> error, error_norm;  // empty when unmatched (-1 in files)
  bool valid = false;
  double gt_visib_fract = 0;
};

struct LocalizationScores {
  double recall = 0;
  std::map<int, double> obj_recalls, scene_recalls;
  double mean_obj_recall = 0, mean_scene_recall = 0;
  long gt_count = 0, targets_count = 0, tp_count = 0;
};

// Validity of the GT instances of each target image (spec §5.1).
// scene_id -> im_id -> per gt_id.
using GtValidity = std::map<int, std::map<int, std::vector<bool>>>;
GtValidity ComputeGtValidity(const DatasetData& data, const ScoresOptions& opt);

// One error value as the scores stage normalises it: / diameter (mssd, ad, add, adi),
// × 640/W (mspd, mspd_factor = DatasetParams::MspdFactor()), unchanged otherwise. Throws
// InputError naming `file` for an object without a models_info entry.
double NormalizedError(ErrorType type, double value, int obj_id,
                       const std::map<int, ModelInfo>& models_info, double mspd_factor,
                       const std::string& file);

// Normalises the errors (by diameter or 640/W) as the scores stage does.
ErrorSet NormalizedErrors(const ErrorSet& set, const DatasetData& data);

// Greedy matching of one threshold setting over all target images.
std::vector<MatchRecord> MatchErrors(const ErrorSet& normalized, const DatasetData& data,
                                     const GtValidity& valid, const std::vector<double>& thresholds,
                                     int n_top);

LocalizationScores CalcLocalizationScores(const std::vector<MatchRecord>& matches,
                                          const DatasetData& data, int n_top);

std::string MatchesFileText(const std::vector<MatchRecord>& matches);
std::string ScoresFileText(const LocalizationScores& s);
Json ScoresJson(const LocalizationScores& s);

// Reads every errors_<scene>.json of a bop_toolkit error folder for the
// target scenes. Throws InputError for a missing scene file.
ErrorSet LoadErrorDir(const std::filesystem::path& dir, ErrorType type, int n_top,
                      const DatasetData& data);

}  // namespace bopeval

// `bopeval compare`: differences between two eval folders (a baseline and a candidate run of
// the same dataset) and a verdict for CI: the candidate fails when any compared metric drops
// by more than max_drop, or when a metric of the baseline is missing from the candidate.
//
// Compared metrics (all "higher is better"): AR (bop19_average_recall), AR of every error
// type, recall at 0.1 d for ad/add/adi and, with per_object, the per-object AR of every error
// type (mean obj_recalls over the threshold settings). Metrics only the candidate has are
// listed but never fail.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reports/tables.h"

namespace bopeval {

struct CompareOptions {
  double max_drop = 0.005;
  bool per_object = false;
};

struct MetricDiff {
  std::string metric;  // "AR", "AR_MSSD", "ADD(-S) 0.1d", "AR_MSSD obj 3"
  std::optional<double> base, candidate;
  double delta = 0;     // candidate - base (0 when either is missing)
  bool failed = false;  // dropped more than max_drop, or missing from the candidate
};

struct CompareResult {
  std::string base_name, candidate_name;  // result names
  std::vector<MetricDiff> diffs;
  double max_drop = 0;
  bool failed = false;
  std::vector<std::string> notes;  // e.g. different datasets

  // The failing metrics, in table order.
  std::vector<std::string> FailedMetrics() const;
  // Metric | base | candidate | delta | status, full-precision JSON-ready numbers.
  Table AsTable() const;
  // A plain-text table and a verdict line ("PASS" / "FAIL: AR_MSSD dropped by 0.0123 ...").
  std::string Text() const;
};

// Throws InputError naming the file when a folder is not a bopeval eval folder.
CompareResult Compare(const std::filesystem::path& base_dir,
                      const std::filesystem::path& candidate_dir, const CompareOptions& opt = {});

}  // namespace bopeval

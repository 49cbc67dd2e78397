// `bopeval check`: every problem of a results CSV in one pass, without the dataset folder
// (bop_toolkit's check_results_bop19.py stops at the first and says only "Error when loading").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "dataset/results_csv.h"

namespace bopeval {

struct ResultsCheckOptions {
  CsvOptions csv;
  // The dataset's objects and the split's scenes (from bop_toolkit's table when the dataset is
  // known); unset: not checked.
  std::optional<std::vector<int>> obj_ids;
  std::optional<std::vector<int>> scene_ids;
  // The dataset the file is for (messages); a file name naming another dataset is a problem.
  std::string dataset;
};

struct ResultsCheckReport {
  std::vector<InputError> problems;  // file order (line, then field)
  std::vector<std::string> notes;    // not errors: e.g. times unavailable
  long rows = 0;                     // data rows (without the header)
  long images = 0;                   // distinct (scene_id, im_id) among the valid rows
  long estimates = 0;                // valid rows
};

// The file name's problems, appended to `problems`: not METHOD_DATASET-SPLIT[-TYPE][_ANY].ext,
// or naming another dataset than `dataset` (when not empty).
void CheckResultFileName(const std::string& file, const std::string& dataset,
                         std::vector<InputError>* problems);

// Every problem: the file name (METHOD_DATASET-SPLIT[-TYPE][_ANY].csv), each row's shape and
// fields (integers, finite numbers, R a rotation), negative ids, objects and scenes outside
// the given lists, rows repeating an earlier row's scene, image, object and pose, per-image
// times that differ by more than 0.001 s (bop_toolkit's rule), an empty file.
ResultsCheckReport CheckResultsCsvText(const std::string& text, const std::string& file,
                                       const ResultsCheckOptions& opt = {});
ResultsCheckReport CheckResultsCsvFile(const std::filesystem::path& path,
                                       const ResultsCheckOptions& opt = {});

}  // namespace bopeval

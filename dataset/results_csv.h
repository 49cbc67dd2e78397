// The BOP'19 results CSV: scene_id,im_id,obj_id,score,R,t,time.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "core/pose.h"

namespace bopeval {

struct Estimate {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 0.0;
  Pose cam_from_model;  // the R (row-major) and t (mm) fields
  double time = -1.0;   // s for the whole image; < 0 = unknown
  int line = 0;         // 1-based line in the file
};

struct CsvOptions {
  // Max |R^T R - I| element and |det R - 1| accepted as a rotation. bop_toolkit
  // does not check. Real files need slack: submissions write 6 decimals
  // (~6e-7), and the rotations of LM-O's own ground truth, which GT-derived
  // result files copy, deviate by up to 9.4e-3 (det 1 - 1.4e-2).
  double rotation_tolerance = 2e-2;
  // Drop the rows of objects that are not the dataset's (or --obj-ids') instead of refusing
  // the file (LoadResults; a note on stderr says how many), e.g. to score one object of a
  // partial dataset from a whole-dataset results file.
  bool skip_other_objects = false;
  // std::invalid_argument "--rotation-tolerance: ..." unless the tolerance is finite and >= 0.
  void Check() const;
};

// Parses the file with bop_toolkit's rules (header only on line 1, exactly
// 7 fields, no blank lines) plus validation: numbers must be finite, R a
// rotation. Throws InputError naming the file, line and field.
std::vector<Estimate> LoadResultsCsv(const std::filesystem::path& path, const CsvOptions& opt = {});
// The same; with `problems`, every problem of every row is appended there instead of thrown
// (rows with a problem are left out of the result), as `bopeval check` lists them.
std::vector<Estimate> ParseResultsCsv(const std::string& text, const std::string& file,
                                      const CsvOptions& opt = {},
                                      std::vector<InputError>* problems = nullptr);

// Throws InputError(file, line, field) unless max|R^T R - I| and |det R - 1| are both
// <= tolerance (NaN fails).
void CheckRotation(const Eigen::Matrix3d& R, double tolerance, const std::string& file, int line,
                   const std::string& field);

// The checks of ParseResultsCsv on estimates made in memory (e.g. by the Python module):
// score, R, t and time finite, R a rotation. Errors name `source`, the estimate's `line`
// (the caller's 1-based row number) and the field ("R[4]", "t[2]", ...).
void ValidateEstimates(const std::vector<Estimate>& ests, const std::string& source,
                       const CsvOptions& opt = {});

// Writes estimates as a results CSV (with header); shortest round-trip numbers.
std::string ResultsCsvText(const std::vector<Estimate>& ests);

struct TimingInfo {
  bool available = true;          // false if any row has a negative time
  double average_per_image = -1;  // numpy mean over images in first-appearance order
};
// bop_toolkit's check_consistent_timings: per-image times must agree within
// 0.001 s. Throws InputError naming the first disagreeing line.
TimingInfo CheckTimings(const std::vector<Estimate>& ests, const std::string& file);

}  // namespace bopeval

// Runners that produce no poses themselves:
//  * "csv": existing predictions (a BOP19 results CSV, --model FILE.csv) passed through, so
//    that every ablation variant, computed elsewhere, goes through the same run/eval path;
//  * "command": runs an external program once (option command=..., placeholders below; no
//    shell), which must write a BOP19 CSV, validates it and passes it through.
// Both return, for each image of the detections file, the CSV's rows of that image (rows of
// other images are dropped, counted in dropped_rows()), with the CSV's per-image time.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "model_runner/runner.h"

namespace bopeval {

class CsvRunner : public PoseRunner {
 public:
  // config.model: the CSV. Validated with LoadResultsCsv and CheckTimings; objects must be
  // the dataset's (InputError naming the file, line and field obj_id).
  void Configure(const RunnerConfig& config) override;
  ImageResult Run(const ImageRequest& request) override;
  int dropped_rows() const { return dropped_rows_; }

 protected:
  void LoadCsv(const std::filesystem::path& csv, const RunnerConfig& config);

 private:
  std::map<std::pair<int, int>, std::vector<Estimate>> rows_;
  int dropped_rows_ = 0;
};

class CommandRunner : public CsvRunner {
 public:
  // Options: command (required), "PROGRAM ARGS...", run without a shell: split once into
  // words as a shell splits a simple command ('...' and "..." group, a backslash escapes), the
  // program searched in $PATH. Placeholders, substituted inside the words after the split (a
  // value is one argument or part of one, whatever it holds: no quoting needed, none possible):
  // {detections} {datasets_path} {dataset} {model} {out} {tta} (on|off); {out} is the CSV the
  // program must write (option out, default: a temporary file; never one of the inputs). The
  // template is refused (std::invalid_argument) with a placeholder inside quotes or a shell
  // operator (; & | < > ( ) $ `) outside them: for shell features, pass the values as
  // arguments of a script, `sh -c 'prog "$1" > "$2"' sh {detections} {out}`, never inside it.
  // A non-zero exit status, a program that cannot be started or a missing / invalid CSV throws
  // InputError.
  void Configure(const RunnerConfig& config) override;
  // The options only (the program is not run).
  void CheckConfig(const RunnerConfig& config) override;
};

}  // namespace bopeval

// Ablation driver (`bopeval ablate CONFIG.json`): several variants of a pose estimator
// (soft vs hard labels, K = 576 / 1944 / 4608, TTA on / off, ...) run on one dataset and
// detections file, scored with the BOP'19 protocol and reported side by side.
//
// For each variant, in config order:
//   OUT/results/<name>_<dataset>-<split>.csv   the runner's output (model_runner/driver.h)
//   OUT/eval/<name>_<dataset>-<split>/…        RunEval (eval/bop19.h)
// then WriteReport over every variant's eval folder:
//   OUT/report/report.{html,md,tex,json}, …    one row per variant in each method table
//
// The config format is in data_specs/ablation.md. Same config, same outputs: the CSVs, eval
// folders and report are byte-identical between runs whenever the runners are (the csv runner
// is; the mrcnet runner's poses are, its per-image times are wall-clock), and the report
// carries no timestamp with AblationOptions::no_timestamp.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/json_io.h"
#include "eval/bop19.h"
#include "eval/error_type.h"
#include "model_runner/driver.h"
#include "reports/report.h"

namespace bopeval {

struct AblationVariant {
  std::string name;  // METHOD part of the CSV name: non-empty, no '_', '/' or spaces
  // "train": the resolved training options (ablation/training.h ResolveTrainingConfig); null
  // for a variant that runs an existing model. Trained variants run once per seed, as rows
  // NAME-sSEED when there is more than one seed.
  Json train;
  std::vector<int> seeds;
  std::string runner;           // csv, command, mrcnet or a plugin's runner
  std::filesystem::path model;  // runner-specific; may be empty
  bool tta = true;
  std::map<std::string, std::string> options;
  std::filesystem::path plugin;  // shared library registering `runner`; may be empty
};

struct AblationConfig {
  std::filesystem::path file;  // the config file (named in errors)
  // What every variant shares: datasets_path, dataset, split, split_type, detections,
  // skip_other_objects. Each variant sets model, tta and options.
  RunOptions run;
  std::vector<ErrorType> errors = {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd};
  std::vector<AblationVariant> variants;
  // "synth": a synthetic test set written to OUT/data before the first variant (seed, scenes,
  // images, objects); run.datasets_path and run.detections then point there. Null: none.
  Json synth;
  // "cache": where trained models are kept (empty: OUT/cache).
  std::filesystem::path cache_dir;
  // "baseline": the variant the seeds table's ΔAR column is measured against (default: the
  // first variant).
  std::string baseline;
};

// Reads and validates a config (relative paths are relative to the config file's folder).
// Throws InputError naming the file and the field ("variants[1].runner", ...) for a missing
// or mistyped field, an unknown key, a duplicate or malformed variant name, a missing
// dataset folder / detections file / plugin, or a runner that is neither built in nor
// registered by the variant's plugin.
AblationConfig LoadAblationConfig(const std::filesystem::path& file);

// The same from parsed JSON; `file` names the source in errors, `base_dir` anchors relative
// paths.
AblationConfig ParseAblationConfig(const Json& json, const std::filesystem::path& file,
                                   const std::filesystem::path& base_dir);

struct AblationOptions {
  std::filesystem::path out_dir = "ablation";
  int threads = 0;            // runner threads (0 = library default); TBB is limited by the caller
  bool quiet = false;         // no progress lines on stderr
  bool no_timestamp = false;  // report without its "Generated ..." line
  // Trainings run side by side (each a process with the config's `threads`): the training
  // images and samples are made first, one at a time, then up to train_jobs models train at
  // once; the same models (and bytes) as train_jobs = 1.
  int train_jobs = 1;
  // Formats, figures and tables of the report; out_dir is replaced by OUT/report.
  ReportOptions report;
};

struct AblationVariantResult {
  std::string name;   // row name (NAME or NAME-sSEED)
  std::string group;  // the config variant's name
  int seed = 0;       // training seed (0: not trained)
  bool cached_model = false;
  double train_s = 0.0;            // training wall time (recorded at training time when cached)
  double prepare_s = 0.0;          // training images + samples + export (0 when cached)
  std::filesystem::path csv;       // OUT/results/<result_name>.csv
  std::filesystem::path eval_dir;  // OUT/eval/<result_name>
  int num_images = 0;
  int num_detections = 0;
  int num_estimates = 0;
  double total_time_s = 0.0;
  EvalSummary eval;
};

struct AblationResult {
  std::vector<AblationVariantResult> variants;  // config order (seeds inside a variant)
  ReportResult report;
  // OUT/report/ablation.{md,tex,json}: one row per config variant, mean ± std over its seeds.
  std::vector<std::filesystem::path> table_files;
};

// Runs, scores and reports every variant of a config validated by LoadAblationConfig /
// ParseAblationConfig. Bad input met while running (a model, a CSV, runner options) throws
// InputError; std::invalid_argument from a runner becomes an InputError naming the config
// file and the variant ("variants[i]").
AblationResult RunAblation(const AblationConfig& config, const AblationOptions& options = {});

}  // namespace bopeval

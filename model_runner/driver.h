// Runs a PoseRunner over every image of a detections file (sorted scene/image order) and
// collects a BOP19 results table with bop_toolkit's per-image times.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/results_csv.h"
#include "model_runner/runner.h"

namespace bopeval {

struct RunOptions {
  std::filesystem::path datasets_path;
  std::string dataset;  // "lmo", "tless", ...
  std::string split = "test";
  std::string split_type;  // "" = the dataset's default
  std::filesystem::path detections;
  std::filesystem::path model;
  bool tta = true;
  std::map<std::string, std::string> options;
  int threads = 0;
  bool quiet = false;  // no progress line on stderr
  // Detections of objects that are not the dataset's: false = InputError (default), true =
  // dropped, as the official MRC-Net inference does (the BOP'22 default LM-O detections hold
  // all 15 LM objects).
  bool skip_other_objects = false;
};

struct RunSummary {
  std::vector<Estimate> estimates;  // image order, runner order inside an image
  int num_images = 0;
  int num_detections = 0;
  double total_time_s = 0.0;   // sum of the per-image times
  int skipped_detections = 0;  // skip_other_objects only
};

// Builds the RunnerConfig (dataset objects, detections validated against them), configures
// the runner and runs it on each image. Throws InputError for bad input.
RunSummary RunPoseRunner(PoseRunner* runner, const RunOptions& options);

// The RunnerConfig that RunPoseRunner passes to Configure; *skipped (optional) receives the
// number of detections dropped by skip_other_objects.
RunnerConfig MakeRunnerConfig(const RunOptions& options, int* skipped = nullptr);

}  // namespace bopeval

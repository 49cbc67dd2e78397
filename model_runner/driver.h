// Runs a PoseRunner over every image of a detections file (sorted scene/image order) and
// collects a BOP19 results table with bop_toolkit's per-image times.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/shard.h"
#include "dataset/results_csv.h"
#include "eval/shard_parts.h"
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
  // Only this shard's images: the detections' scenes split into N contiguous runs when there
  // are at least N scenes, else their images (eval/shard_parts.h). The runner is configured
  // with the whole file as usual.
  std::optional<Shard> shard;
};

struct RunSummary {
  std::vector<Estimate> estimates;  // image order, runner order inside an image
  int num_images = 0;
  int num_detections = 0;
  double total_time_s = 0.0;   // sum of the per-image times
  int skipped_detections = 0;  // skip_other_objects only
  ShardUnits units;            // with options.shard: the shard's units
};

// Builds the RunnerConfig (dataset objects, detections validated against them), configures
// the runner and runs it on each image. Throws InputError for bad input.
RunSummary RunPoseRunner(PoseRunner* runner, const RunOptions& options);

// The images of the detections (scene, image order) as targets: the work units of a sharded
// run (its scenes when there are at least N, else its images).
std::vector<SceneTargets> DetectionTargets(const std::vector<Detection>& detections);

// A shard's part of a run: <part_dir>/rows.csv (its rows, a results CSV) and the manifest
// (with "num_images", "num_detections", "total_time_s", "skipped_detections"), atomically.
void WriteRunPart(const RunSummary& summary, const std::filesystem::path& part_dir,
                  const ShardRun& run, const std::filesystem::path& detections);
// The run of the parts: their rows in shard order (the unsharded run's rows, per-image times
// included) and the summed counts. Checks the detections file against the parts' FNV, the
// parts' units against the detections' images (MakeRunnerConfig(options): the detections the
// unsharded run reads), each row against its part's images and the dataset's objects, and the
// counts.
RunSummary MergeRunParts(const PartSet& parts, const RunOptions& options);

// The RunnerConfig that RunPoseRunner passes to Configure; *skipped (optional) receives the
// number of detections dropped by skip_other_objects.
RunnerConfig MakeRunnerConfig(const RunOptions& options, int* skipped = nullptr);

}  // namespace bopeval

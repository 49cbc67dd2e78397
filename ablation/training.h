// Trained ablation variants (`"train"` in an ablation config, data_specs/ablation.md): the
// training data, samples, checkpoint and export of one MRC-Net training config, each cached
// under a hash of everything it is made from.
//
//   CACHE/data-<h>/synth/train_pbr/…   `bopeval synth --split train_pbr --random-appearance`
//   CACHE/samples-<h>/                 `bopeval mrcnet-samples` (training_samples.h)
//   CACHE/model-<h>/model.pth          model_runner/mrcnet/train/train_mrcnet.py
//   CACHE/model-<h>/export/model.json  model_runner/mrcnet/export/export_mrcnet.py
//
// A hash covers the options of its step, the hash of the step before and, for the model, the
// bytes of the training and network scripts, so a changed option, data set or script retrains
// and anything else is reused. Python: $BOPEVAL_PYTHON or /usr/bin/python3 (Debian's
// python3-torch, python3-onnx); scripts: $BOPEVAL_MRCNET_DIR or the source tree's
// model_runner/mrcnet.
#pragma once

#include <filesystem>
#include <string>

#include "dataset/json_io.h"

namespace bopeval {

// The training options with every default filled in (data_specs/ablation.md "train"). Throws
// InputError naming `file` and `field` (e.g. "variants[2].train.K") for unknown keys or bad
// values. `defaults` is the config's top-level "training" object (may be null).
Json ResolveTrainingConfig(const Json& defaults, const Json& variant_train,
                           const std::filesystem::path& file, const std::string& field);

struct TrainedModel {
  std::filesystem::path export_dir;  // the mrcnet runner's --model
  std::filesystem::path checkpoint;
  bool cached = false;  // everything was in the cache
  double data_s = 0.0;  // wall times of the steps that ran (0 when cached)
  double samples_s = 0.0;
  double export_s = 0.0;
  double train_s = 0.0;  // the training's time from its log, also when cached
};

// Makes (or finds) the model of `config` (ResolveTrainingConfig) at training seed `seed`.
// Throws std::runtime_error when a Python step fails (its output is on stderr). With
// `samples_only`, stops after the training images and samples (shared by every seed and by the
// variants that differ only in training options), which parallel trainings need made first.
// `python_quiet`: the training script prints no progress (several trainings side by side).
TrainedModel TrainMrcNet(const Json& config, int seed, const std::filesystem::path& cache_dir,
                         bool quiet, bool samples_only = false, bool python_quiet = false);

// 16 hex digits of FNV-1a 64 over text.
std::string HashText(const std::string& text);

}  // namespace bopeval

// `bopeval synth`: writes a synthetic BOP dataset, predictions and detections
// (synth/synth.h).
//
//   bopeval synth --out DIR [--dataset NAME] [--seed N] [--scenes N] [--images N]
//                 [--objects N] [--split NAME] [--random-appearance] [--threads N] [--quiet]
//   bopeval synth --out DIR --layout hot3d|ipd|xyzibd|itoddmv [--seed N] [--scenes N] [--images N]
//
// writes DIR/NAME/ (the dataset; DIR is the --datasets-path of `bopeval eval`),
// DIR/results/synth_NAME-SPLIT.csv (+ .labels.json) and DIR/detections/synth_NAME-SPLIT.json.
// --split train_pbr --random-appearance writes training images (per-image light, background
// and object tint; SynthOptions::random_appearance).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace bopeval {

struct SynthCommandArgs {
  std::string out;
  std::string dataset = "synth";
  std::uint64_t seed = 1;
  int scenes = 4;
  int images = 5;
  int objects = 6;
  std::string split = "test";
  bool random_appearance = false;
  std::string poses = "uniform";  // uniform or resting (synth/synth.h)
  // hot3d, ipd, xyzibd, itoddmv: the dataset in that multi-sensor layout (synth/synth_layouts.h)
  std::string layout;
  bool quiet = false;
};

// The work of `bopeval synth` (no exception handling); returns the text it prints.
std::string RunSynth(const SynthCommandArgs& args);

}  // namespace bopeval

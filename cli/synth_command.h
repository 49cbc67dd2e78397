// `bopeval synth`: writes a synthetic BOP dataset, predictions and detections
// (synth/synth.h).
//
//   bopeval synth --out DIR [--dataset NAME] [--seed N] [--scenes N] [--images N]
//                 [--objects N] [--threads N] [--quiet]
//
// writes DIR/NAME/ (the dataset; DIR is the --datasets-path of `bopeval eval`),
// DIR/results/synth_NAME-test.csv (+ .labels.json) and DIR/detections/synth_NAME-test.json.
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
  bool quiet = false;
};

// The work of `bopeval synth` (no exception handling); returns the text it prints.
std::string RunSynth(const SynthCommandArgs& args);

}  // namespace bopeval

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
  int threads = 0;
  bool quiet = false;
};

// Registers the subcommand on app. Use: SynthCommand synth(&app); app.parse(...);
// if (synth.selected()) return synth.Run();
class SynthCommand {
 public:
  explicit SynthCommand(CLI::App* app);
  bool selected() const { return sub_->parsed(); }
  // Runs it; prints what was written (and the `bopeval eval` command for it) on stdout.
  // Returns the exit code: 0, 2 for bad arguments or an existing non-synthetic folder,
  // 3 for other failures.
  int Run() const;
  const SynthCommandArgs& args() const { return args_; }

 private:
  CLI::App* sub_ = nullptr;
  SynthCommandArgs args_;
};

// The work of `bopeval synth` (no exception handling); returns the text it prints.
std::string RunSynth(const SynthCommandArgs& args);

}  // namespace bopeval

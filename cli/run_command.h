// `bopeval run`: run a pose-estimation runner over a detections file and write a BOP19 CSV
// (optionally scoring it with `--eval`).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

namespace bopeval {

struct RunCommandArgs {
  std::string runner;
  std::string datasets_path;
  std::string dataset;
  std::string split = "test";
  std::string split_type;
  std::string detections;
  std::string model;
  std::string tta = "on";
  std::string out;  // default: <runner>[-ttaoff]_<dataset>-<split>.csv
  bool eval = false;
  std::string eval_out = "eval";
  std::string errors = "vsd,mssd,mspd";
  std::vector<std::string> plugins;
  std::vector<std::string> options;  // key=value
  int threads = 0;
  bool quiet = false;
  bool skip_other_objects = false;
};

// Adds the `run` subcommand to app; its values land in *args (which must outlive parsing).
CLI::App* AddRunCommand(CLI::App* app, RunCommandArgs* args);

// Runs it; returns the exit code (0 ok, 2 bad input, 3 internal error) after printing errors
// to stderr.
int RunRunCommand(const RunCommandArgs& args);

}  // namespace bopeval

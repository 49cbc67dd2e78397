// The pose-estimation runner interface, the registry of runners by name and the plugin entry
// point (`bopeval run --runner NAME [--plugin lib.so]`).
//
// Everything a plugin needs is in this header, dataset/results_csv.h, dataset/detections.h and
// core/pose.h (their structs; a plugin calls none of their functions): a plugin
// built against it links nothing of bopeval. A plugin is a shared library that exports
//   extern "C" int bopeval_runner_abi_version();          // returns kRunnerAbiVersion
//   extern "C" void bopeval_register_runners(bopeval::RunnerRegistry* registry);
// (BOPEVAL_DEFINE_RUNNER_PLUGIN below writes both).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dataset/detections.h"
#include "dataset/results_csv.h"

namespace bopeval {

// 2: Detection is dataset/detections.h's (with the optional segmentation); Estimate holds its
// pose as a core/pose.h Pose cam_from_model (was R, t).
inline constexpr int kRunnerAbiVersion = 3;  // 3: PoseRunner::CheckConfig

// What a runner is configured from (once, before any image).
struct RunnerConfig {
  std::filesystem::path datasets_path;
  std::string dataset;                         // BOP name: "lmo", "tless", ...
  std::filesystem::path dataset_dir;           // datasets_path / folder
  std::vector<int> dataset_obj_ids;            // objects of the dataset
  std::filesystem::path model;                 // --model (a folder, a file: runner-specific)
  bool tta = true;                             // --tta on|off
  std::map<std::string, std::string> options;  // --option key=value
  std::filesystem::path detections_file;
  std::vector<Detection> detections;  // the whole detections file, in file order
  int threads = 0;                    // 0 = library default
};

// One image and its detections (file order).
struct ImageRequest {
  int scene_id = 0;
  int im_id = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // scene_camera cam_K
  std::filesystem::path image_path;                 // rgb/… or gray/…; may not exist
  std::vector<Detection> detections;
};

struct ImageResult {
  // One per detection (Estimate::cam_from_model); scene_id / im_id / time are set by the driver.
  std::vector<Estimate> estimates;
  // Seconds for this image (bop_toolkit's per-image time), written to every row of the image;
  // negative = unknown (-1 in the CSV); empty: the driver uses the wall time of Run().
  std::optional<double> time_s;
};

class PoseRunner {
 public:
  virtual ~PoseRunner() = default;
  // Throws InputError (bad files) or std::invalid_argument (bad options).
  virtual void Configure(const RunnerConfig& config) = 0;
  virtual ImageResult Run(const ImageRequest& request) = 0;
  // Checks a config without doing the run's work, on an instance that is then discarded (an
  // ablation checks every variant before the first runs). Throws as Configure. The default
  // configures; a runner whose Configure is the expensive part (the command runner runs its
  // program there) checks its options only.
  virtual void CheckConfig(const RunnerConfig& config) { Configure(config); }
};

using RunnerFactory = std::function<std::unique_ptr<PoseRunner>()>;

class RunnerRegistry {
 public:
  // Replaces an existing factory of the same name.
  void Register(const std::string& name, RunnerFactory factory, std::string description = {}) {
    entries_[name] = Entry{std::move(factory), std::move(description)};
  }
  bool Has(const std::string& name) const { return entries_.count(name) > 0; }
  // Throws std::invalid_argument naming the known runners.
  std::unique_ptr<PoseRunner> Create(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown runner '" + name + "' (known: " + known + ")");
    }
    return it->second.factory();
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> v;
    for (const auto& [n, e] : entries_) v.push_back(n);
    return v;
  }
  std::string Description(const std::string& name) const {
    auto it = entries_.find(name);
    return it == entries_.end() ? std::string() : it->second.description;
  }

 private:
  struct Entry {
    RunnerFactory factory;
    std::string description;
  };
  std::map<std::string, Entry> entries_;
};

inline constexpr const char* kPluginAbiSymbol = "bopeval_runner_abi_version";
inline constexpr const char* kPluginRegisterSymbol = "bopeval_register_runners";

}  // namespace bopeval

// In a plugin's .cc: BOPEVAL_DEFINE_RUNNER_PLUGIN(registry) { registry->Register(...); }
#define BOPEVAL_DEFINE_RUNNER_PLUGIN(registry_arg)                                   \
  extern "C" int bopeval_runner_abi_version() { return bopeval::kRunnerAbiVersion; } \
  extern "C" void bopeval_register_runners(bopeval::RunnerRegistry* registry_arg)

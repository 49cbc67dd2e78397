#include "ablation/training.h"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/input_error.h"
#include "model_runner/mrcnet/training_samples.h"
#include "synth/synth.h"

extern char** environ;

namespace bopeval {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

[[noreturn]] void FailTraining(const fs::path& file, const std::string& field,
                               const std::string& what) {
  throw InputError(file.string(), 0, field, what);
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path PythonExe() {
  const char* p = std::getenv("BOPEVAL_PYTHON");
  return p && *p ? fs::path(p) : fs::path("/usr/bin/python3");
}

fs::path MrcNetDir() {
  const char* p = std::getenv("BOPEVAL_MRCNET_DIR");
  return p && *p ? fs::path(p) : fs::path(BOPEVAL_SOURCE_DIR) / "model_runner" / "mrcnet";
}

// Runs argv (PATH not searched), stdout and stderr inherited; throws unless it exits 0.
void RunProcess(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0)
    throw std::runtime_error("cannot start " + argv[0]);
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const std::string& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    throw std::runtime_error(fmt::format(
        "training step failed ({}): {}",
        WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status)) : std::string("killed"),
        cmd));
  }
}

// A step's folder is complete when its marker exists (written last).
bool Done(const fs::path& marker) { return fs::exists(marker); }

const std::set<std::string> kTrainKeys = {
    "labels",  "K",      "persp_correction", "steps",      "batch",       "lr",   "warmup",
    "threads", "widths", "input_size",       "depth_bins", "depth_range", "data", "sample_seed"};
const std::set<std::string> kDataKeys = {"seed", "scenes", "images", "objects", "poses"};

Json DefaultTraining() {
  return Json{{"labels", "soft"},
              {"K", 576},
              {"persp_correction", true},
              {"steps", 600},
              {"batch", 4},
              {"lr", 0.002},
              {"warmup", 100},
              {"threads", 2},
              {"widths", Json::object()},
              {"input_size", 64},
              {"depth_bins", 200},
              {"depth_range", {0.2, 5.0}},
              {"data", Json{{"seed", 11}, {"scenes", 30}, {"images", 20}, {"objects", 6}}},
              {"sample_seed", 1}};
}

void Merge(Json* into, const Json& from, const fs::path& file, const std::string& field) {
  if (from.is_null()) return;
  if (!from.is_object()) FailTraining(file, field, "expected an object");
  for (auto it = from.begin(); it != from.end(); ++it) {
    if (!kTrainKeys.count(it.key())) {
      std::string known;
      for (const std::string& k : kTrainKeys) known += (known.empty() ? "" : ", ") + k;
      FailTraining(file, field + "." + it.key(), fmt::format("unknown key (known: {})", known));
    }
    if (it.key() == "data") {
      if (!it->is_object()) FailTraining(file, field + ".data", "expected an object");
      for (auto d = it->begin(); d != it->end(); ++d) {
        if (!kDataKeys.count(d.key()))
          FailTraining(file, field + ".data." + d.key(),
                       "unknown key (known: images, objects, poses, scenes, seed)");
        (*into)["data"][d.key()] = *d;
      }
    } else {
      (*into)[it.key()] = *it;
    }
  }
}

int PositiveInt(const Json& c, const std::string& key, const fs::path& file,
                const std::string& field) {
  const Json& v = c.at(key);
  if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 100000000)
    FailTraining(file, field + "." + key, "expected a positive integer");
  return v.get<int>();
}

}  // namespace

std::string HashText(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

namespace {

void CheckTraining(const Json& c, const fs::path& file, const std::string& field) {
  if (c["labels"] != "soft" && c["labels"] != "hard")
    FailTraining(file, field + ".labels", "expected \"soft\" or \"hard\"");
  const Json& k = c["K"];
  if (!k.is_number_integer() || (k != 576 && k != 1944 && k != 4608))
    FailTraining(file, field + ".K", "expected 576, 1944 or 4608");
  if (!c["persp_correction"].is_boolean())
    FailTraining(file, field + ".persp_correction", "expected true or false");
  for (const char* key :
       {"steps", "batch", "warmup", "threads", "input_size", "depth_bins", "sample_seed"})
    PositiveInt(c, key, file, field);
  if (c["input_size"].get<int>() % 32 != 0)
    FailTraining(file, field + ".input_size", "expected a multiple of 32");
  if (!c["lr"].is_number() || !(c["lr"].get<double>() > 0.0))
    FailTraining(file, field + ".lr", "expected a positive number");
  const Json& r = c["depth_range"];
  if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() ||
      !(r[0].get<double>() < r[1].get<double>()))
    FailTraining(file, field + ".depth_range", "expected [near, far] with near < far");
  if (!c["widths"].is_object()) FailTraining(file, field + ".widths", "expected an object");
  for (const char* key : {"seed", "scenes", "images", "objects"})
    PositiveInt(c["data"], key, file, field + ".data");
  if (c["data"].contains("poses") && c["data"]["poses"] != "uniform" &&
      c["data"]["poses"] != "resting")
    FailTraining(file, field + ".data.poses", "expected \"uniform\" or \"resting\"");
}

}  // namespace

Json ResolveTrainingConfig(const Json& defaults, const Json& variant_train, const fs::path& file,
                           const std::string& field) {
  Json c = DefaultTraining();
  if (!defaults.is_null()) {
    Merge(&c, defaults, file, "training");
    CheckTraining(c, file, "training");
  }
  Merge(&c, variant_train, file, field);
  CheckTraining(c, file, field);
  return c;
}

TrainedModel TrainMrcNet(const Json& c, int seed, const fs::path& cache_dir, bool quiet,
                         bool samples_only, bool python_quiet) {
  TrainedModel m;
  m.cached = true;
  const fs::path py = PythonExe();
  const fs::path dir = MrcNetDir();
  const fs::path train_py = dir / "train" / "train_mrcnet.py";
  const fs::path export_py = dir / "export" / "export_mrcnet.py";
  const fs::path net_py = dir / "export" / "mrcnet_net.py";

  // 1. Training images.
  const Json& d = c["data"];
  const std::string data_key = "synth-train_pbr-random_appearance " + d.dump();
  const fs::path data_root = cache_dir / ("data-" + HashText(data_key));
  const fs::path dataset_dir = data_root / "synth";
  if (!Done(data_root / "done")) {
    m.cached = false;
    const auto t0 = Clock::now();
    if (!quiet) std::fprintf(stderr, "ablate: training images %s\n", data_root.c_str());
    SynthOptions so;
    so.seed = d["seed"].get<std::uint64_t>();
    so.num_scenes = d["scenes"].get<int>();
    so.images_per_scene = d["images"].get<int>();
    so.num_objects = d["objects"].get<int>();
    so.split = "train_pbr";
    so.random_appearance = true;
    if (d.contains("poses")) so.poses = d["poses"].get<std::string>();
    WriteSynthDataset(data_root, "synth", so);
    WriteFileAtomic(data_root / "done", data_key + "\n");
    m.data_s = Since(t0);
  }

  // 2. Samples (crops, labels, renders) for this K and input geometry.
  const int S = c["input_size"].get<int>();
  Json sample_key = {{"data", data_key},
                     {"K", c["K"]},
                     {"input_size", S},
                     {"depth_bins", c["depth_bins"]},
                     {"depth_range", c["depth_range"]},
                     {"sample_seed", c["sample_seed"]},
                     {"fov_mode", "training"},
                     {"format", 1}};
  const fs::path samples = cache_dir / ("samples-" + HashText(sample_key.dump()));
  if (!Done(samples / "done")) {
    m.cached = false;
    const auto t0 = Clock::now();
    if (!quiet) std::fprintf(stderr, "ablate: training samples %s\n", samples.c_str());
    MrcNetSampleOptions so;
    so.dataset_dir = dataset_dir;
    so.split = "train_pbr";
    so.input_size = S;
    so.xy_cells = S / 4;
    so.depth_bins = c["depth_bins"].get<int>();
    so.depth_range = {c["depth_range"][0].get<double>(), c["depth_range"][1].get<double>()};
    so.num_rotation_bins = c["K"].get<int>();
    so.seed = c["sample_seed"].get<std::uint64_t>();
    so.quiet = quiet;
    WriteMrcNetTrainingSamples(so, samples);
    WriteFileAtomic(samples / "done", sample_key.dump() + "\n");
    m.samples_s = Since(t0);
  }

  if (samples_only) return m;

  // 3. Checkpoint and 4. export.
  Json model_key = {{"samples", sample_key.dump()},
                    {"labels", c["labels"]},
                    {"persp_correction", c["persp_correction"]},
                    {"seed", seed},
                    {"steps", c["steps"]},
                    {"batch", c["batch"]},
                    {"lr", c["lr"]},
                    {"warmup", c["warmup"]},
                    {"threads", c["threads"]},
                    {"widths", c["widths"]},
                    {"train_py", HashText(ReadBytes(train_py))},
                    {"net_py", HashText(ReadBytes(net_py))}};
  const fs::path model_dir = cache_dir / ("model-" + HashText(model_key.dump()));
  m.checkpoint = model_dir / "model.pth";
  m.export_dir = model_dir / "export";
  const bool need_python = !Done(model_dir / "trained") || !Done(m.export_dir / "done");
  if (need_python) {
    try {
      RunProcess({py.string(), "-c", "import torch, onnx, numpy"});
    } catch (const std::runtime_error&) {
      throw std::runtime_error(fmt::format(
          "training needs Python with torch, onnx and numpy: {} cannot import them (Debian: "
          "apt-get install python3-torch python3-onnx python3-numpy; or set BOPEVAL_PYTHON)",
          py.string()));
    }
  }
  if (!Done(model_dir / "trained")) {
    m.cached = false;
    fs::create_directories(model_dir);

    if (!quiet) std::fprintf(stderr, "ablate: training %s (seed %d)\n", model_dir.c_str(), seed);
    std::vector<std::string> argv = {py.string(),
                                     train_py.string(),
                                     "--samples",
                                     samples.string(),
                                     "--out",
                                     m.checkpoint.string(),
                                     "--labels",
                                     c["labels"].get<std::string>(),
                                     "--persp-correction",
                                     c["persp_correction"].get<bool>() ? "on" : "off",
                                     "--seed",
                                     std::to_string(seed),
                                     "--steps",
                                     std::to_string(c["steps"].get<int>()),
                                     "--batch",
                                     std::to_string(c["batch"].get<int>()),
                                     "--lr",
                                     c["lr"].dump(),
                                     "--warmup",
                                     std::to_string(c["warmup"].get<int>()),
                                     "--threads",
                                     std::to_string(c["threads"].get<int>()),
                                     "--widths",
                                     c["widths"].dump()};
    if (quiet || python_quiet) argv.push_back("--quiet");
    RunProcess(argv);
    WriteFileAtomic(model_dir / "train_config.json", BopJsonText(model_key));
    WriteFileAtomic(model_dir / "trained", model_key.dump() + "\n");
  }
  // The training's own time (train_mrcnet.py's log), also for a model from the cache.
  if (const fs::path log = model_dir / "model.log.json"; fs::exists(log)) {
    const Json j = LoadJsonFile(log);
    if (j.contains("train_s") && j["train_s"].is_number()) m.train_s = j["train_s"].get<double>();
  }
  if (!Done(m.export_dir / "done")) {
    m.cached = false;
    const auto t0 = Clock::now();
    fs::remove_all(m.export_dir);
    RunProcess({py.string(), export_py.string(), "--checkpoint", m.checkpoint.string(), "--dataset",
                "synth", "--out", m.export_dir.string(), "--compact", "--quiet"});
    WriteFileAtomic(m.export_dir / "done", "exported\n");
    m.export_s = Since(t0);
  }
  return m;
}

}  // namespace bopeval

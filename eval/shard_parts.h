// Shard parts (`--shard K/N`) of the error-based protocols (eval, errors, bop24, paper) and
// of `run`, and their merge (`bopeval merge`).
//
// A shard evaluates the target images of its units — the target scenes when there are at
// least N of them, else the target images — and writes its part atomically (all files or
// none) to <out>/<result_name>.parts/K-of-N/: the raw error sets it computed, one folder per
// error type (<type>/errors_<scene>.json, every value of a record: VSD keeps one per tau), and
// bopeval_part.json last, the manifest that makes the part complete. A shard without work
// writes the manifest only; the manifest lists the part's files with their sizes and FNV-1a.
// The merge reads the N parts, checks their files against their manifests, that they come from
// one run (every manifest field but the shard's own — "shard", "unit_range", "units", "images",
// "files", "counts" — equal: command, arguments, working folder, FNV-1a of the input file, N),
// that they are shards 0..N-1 of the run's units and that every record is one of the run's, and
// concatenates each scene's records in shard order — the order of the unsharded run, since
// shard K's units precede shard K+1's — before scoring exactly as the unsharded run does.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/shard.h"
#include "dataset/json_io.h"
#include "eval/error_records.h"
#include "eval/eval_data.h"

namespace bopeval {

inline constexpr const char* kPartManifestName = "bopeval_part.json";

// A sharded run: the shard and the manifest fields its caller supplies (the CLI: "command",
// "args", "cwd", "fingerprint").
struct ShardRun {
  Shard shard;
  Json manifest = Json::object();
};

// <out_dir>/<result_name>.parts: the parts folder of a result.
std::filesystem::path PartsDir(const std::filesystem::path& out_dir, const std::string& name);

// The shard's targets (scenes and images in target order, possibly none).
std::vector<SceneTargets> ShardTargets(const std::vector<SceneTargets>& targets, const Shard& s);

// The work units of a shard: the target scenes when there are at least N of them, else the
// target images; the shard takes [begin, end) of the num_units units (ShardRange), which hold
// `images` target images.
struct ShardUnits {
  std::string unit;  // "scene" or "image"
  size_t num_units = 0, begin = 0, end = 0;
  long images = 0;
};
ShardUnits ShardUnitsOf(const std::vector<SceneTargets>& targets, const Shard& s);

// The files of a part: staged into `out` under part_dir and listed with their size and FNV-1a
// 64 for the manifest ("files"), which the merge checks.
class PartWriter {
 public:
  PartWriter(StagedOutput* out, std::filesystem::path part_dir);
  // `relative`: the file's path under the part folder ("mssd/errors_000001.json").
  void Add(const std::string& relative, const std::string& text);
  // Stages bopeval_part.json last: the run's fields, "shard", "num_shards", "input_fnv" (of the
  // input file's bytes: the results CSV, or run's detections; none when `input` is empty), the
  // units ("unit", "num_units", "unit_range", "units" = the number of units the shard took,
  // "images"), "files" and "bopeval_version".
  void AddManifest(const ShardRun& run, const std::filesystem::path& input,
                   const ShardUnits& units);
  const std::filesystem::path& dir() const { return dir_; }

 private:
  StagedOutput* out_;
  std::filesystem::path dir_;
  Json files_ = Json::object();
};

// Stages the records of `set` (scenes of set.scene_order) as <folder>/errors_*.json.
void StagePartErrors(PartWriter* out, const std::string& folder, const ErrorSet& set);

// FNV-1a 64 (hex) of a file's bytes.
std::string FileFnv(const std::filesystem::path& path);

// The parts of a parts folder, in shard order.
struct PartSet {
  std::filesystem::path dir;
  std::vector<std::filesystem::path> parts;  // dir/K-of-N, K = 0..N-1
  std::vector<Json> manifests;
  // The manifest of part k (for messages).
  std::string ManifestFile(size_t k) const;
};
// Reads every K-of-N folder of `parts_dir` and checks the parts. Throws InputError naming the
// file and field: no part, a folder name K-of-N out of range (N in 1..1000000, K < N), a part
// without its manifest (missing or unfinished), a manifest field of the wrong type ("command",
// "args" — a non-empty list of strings starting with the command —, "cwd", "files", ...),
// parts of different shard counts or runs, a missing or duplicated shard, a file listed in a
// manifest that is missing or has other bytes (size, FNV-1a), a file in a part that its
// manifest does not list, a symbolic link in a part.
PartSet LoadPartSet(const std::filesystem::path& parts_dir);
// Throws InputError when the input file (results CSV, detections) is not the one the shards
// read, or when the parts' units are not the run's (`targets`: the run's targets, whole; the
// parts must be shards 0..N-1 of their units, covering each once).
void CheckPartResults(const PartSet& parts, const std::filesystem::path& input,
                      const std::vector<SceneTargets>& targets);
// The merged error set of one folder: per target scene (data.targets order; every target scene
// present, possibly empty) the records of the parts in shard order. Every record must be one of
// the run's: an image of its part's units, an object with rows of that image in `results`,
// est_id one of them, GT ids of GT instances of that object in the image, ascending, values
// numbers >= 0 (or +inf), as many per GT as the others, and no record twice; a part's file of
// a scene that is no target scene is refused too.
ErrorSet LoadMergedErrors(const PartSet& parts, const std::string& folder, ErrorType type,
                          int n_top, const DatasetData& data, const ResultsData& results);

}  // namespace bopeval

// libFuzzer harness of `bopeval merge`'s parts-folder reading (eval/shard_parts.h): the input
// is a parts folder, written to a private folder, then LoadPartSet, CheckPartResults and
// LoadMergedErrors run on it against a small fixed run (3 target images in 2 scenes, their GT
// and result rows). Built with -DBOPEVAL_FUZZ=ON (clang); run by tests/dataset/run_fuzz.sh
// as the shard_parts target, seeded from tests/data/fuzz_seeds/shard_parts_*.txt.
//
// Input: one flag byte, then sections "=== NAME\n" + the file's bytes up to the next "\n=== "
// (NAME a path under the parts folder, e.g. "0-of-2/bopeval_part.json"; "=== @NAME" makes NAME
// a symbolic link to the parts folder). Flag bits make the fuzzer get past the checksums to the
// records: 1 = set each manifest's "files" to the part's files as written, 2 = set
// "input_fnv" to the input file's, 4 = set the unit fields to the run's.
//
// Every call must return or throw InputError: anything else, a crash, a sanitizer report, a
// hang or runaway memory is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "core/input_error.h"
#include "core/shard.h"
#include "dataset/json_io.h"
#include "eval/shard_parts.h"
#include "tests/fuzz_support.h"

namespace fs = std::filesystem;
using namespace bopeval;

namespace {

fs::path g_dir;

// The fixed run: scene 1 images 0 and 1, scene 2 image 0; objects 1 and 2.
struct Run {
  DatasetData data;
  ResultsData results;
  fs::path input;
};

const Run& TheRun() {
  static const Run* run = [] {
    auto* r = new Run;
    r->data.targets = {{1, {{0, {}}, {1, {}}}}, {2, {{0, {}}}}};
    GtInstance g1, g2;
    g1.obj_id = 1;
    g2.obj_id = 2;
    r->data.scenes[1].gt[0] = {g1, g2, g1};
    r->data.scenes[1].gt[1] = {g2};
    r->data.scenes[2].gt[0] = {g1};
    r->results.groups[{1, 0, 1}] = {0, 1};
    r->results.groups[{1, 0, 2}] = {2};
    r->results.groups[{1, 1, 2}] = {3};
    r->results.groups[{2, 0, 1}] = {4};
    r->input = g_dir / "input.csv";
    WriteFileAtomic(r->input, "scene_id,im_id,obj_id,score,R,t,time\n");
    return r;
  }();
  return *run;
}

// A section name that stays inside the parts folder.
bool SafeName(const std::string& name) {
  if (name.empty() || name.size() > 200 || name.front() == '/') return false;
  int depth = 0;
  for (const auto& c : fs::path(name)) {
    if (c == ".." || c.empty() || ++depth > 6) return false;
  }
  return name.find('\0') == std::string::npos;
}

void WriteParts(const std::string& bytes, const fs::path& parts) {
  size_t p = bytes.find("=== ");
  while (p != std::string::npos) {
    const size_t nl = bytes.find('\n', p);
    if (nl == std::string::npos) return;
    std::string name = bytes.substr(p + 4, nl - p - 4);
    const size_t next = bytes.find("\n=== ", nl);
    const std::string text =
        bytes.substr(nl + 1, next == std::string::npos ? std::string::npos : next - nl - 1);
    p = next == std::string::npos ? next : next + 1;
    const bool link = !name.empty() && name.front() == '@';
    if (link) name = name.substr(1);
    if (!SafeName(name)) continue;
    const fs::path path = parts / name;
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec || fs::exists(fs::symlink_status(path, ec))) continue;
    if (link) {
      fs::create_directory_symlink(parts, path, ec);
    } else if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(text.data(), 1, text.size(), f);
      std::fclose(f);
    }
  }
}

// The flag bits' repairs of each K-of-N/bopeval_part.json that is a JSON object.
void Repair(const fs::path& parts, unsigned flags, const Run& run) {
  std::error_code ec;
  for (const auto& part : fs::directory_iterator(parts, ec)) {
    const fs::path mfile = part.path() / kPartManifestName;
    if (!fs::is_regular_file(fs::symlink_status(mfile, ec))) continue;
    Json m;
    try {
      m = LoadJsonFile(mfile);
    } catch (const InputError&) {
      continue;
    }
    if (!m.is_object()) continue;
    if (flags & 1) {
      Json files = Json::object();
      for (auto it = fs::recursive_directory_iterator(part.path(), ec);
           it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec || !fs::is_regular_file(it->symlink_status()) || it->path() == mfile) continue;
        const std::string text = ReadFileText(it->path());
        files[fs::relative(it->path(), part.path()).generic_string()] = {
            {"bytes", text.size()}, {"fnv1a64", Fnv1a64Hex(Fnv1a64(text))}};
      }
      m["files"] = files;
    }
    if (flags & 2) m["input_fnv"] = FileFnv(run.input);
    if ((flags & 4) && m.contains("shard") && m["shard"].is_number_integer() &&
        m.contains("num_shards") && m["num_shards"].is_number_integer()) {
      const long k = m["shard"].get<long>(), n = m["num_shards"].get<long>();
      if (n >= 1 && n <= 64 && k >= 0 && k < n) {
        const ShardUnits u =
            ShardUnitsOf(run.data.targets, {static_cast<int>(k), static_cast<int>(n)});
        m["unit"] = u.unit;
        m["num_units"] = u.num_units;
        m["unit_range"] = {u.begin, u.end};
        m["units"] = u.end - u.begin;
        m["images"] = u.images;
      }
    }
    // A file name that is not UTF-8 cannot go into JSON: leave that manifest unrepaired.
    std::string text;
    try {
      text = m.dump();
    } catch (const Json::type_error&) {
      continue;
    }
    WriteFileAtomic(mfile, text);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = bopeval::fuzz_support::PrivateDir();
  TheRun();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const Run& run = TheRun();
  const fs::path parts = g_dir / "r_synth-test.parts";
  std::error_code ec;
  fs::remove_all(parts, ec);
  fs::create_directories(parts);
  WriteParts(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), parts);
  Repair(parts, data[0], run);
  try {
    const PartSet set = LoadPartSet(parts);
    CheckPartResults(set, run.input, run.data.targets);
    for (const char* folder : {"mssd", "vsd"})
      LoadMergedErrors(set, folder, ErrorType::kMssd, -1, run.data, run.results);
  } catch (const InputError&) {
    // The promised outcome for bad input.
  }
  // Anything else propagates: std::terminate, reported by libFuzzer as a crash.
  fs::remove_all(parts, ec);
  return 0;
}

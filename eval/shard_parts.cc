#include "eval/shard_parts.h"

#include <fmt/format.h>

#include <charconv>
#include <climits>
#include <map>
#include <regex>
#include <set>
#include <tuple>

#include "core/input_error.h"

namespace bopeval {

std::filesystem::path PartsDir(const std::filesystem::path& out_dir, const std::string& name) {
  return out_dir / (name + ".parts");
}

std::vector<SceneTargets> ShardTargets(const std::vector<SceneTargets>& targets, const Shard& s) {
  std::vector<SceneTargets> out;
  if (targets.size() >= static_cast<size_t>(s.count)) {  // whole scenes
    const auto [b, e] = ShardRange(targets.size(), s);
    out.assign(targets.begin() + static_cast<long>(b), targets.begin() + static_cast<long>(e));
    return out;
  }
  size_t images = 0;  // images within scenes
  for (const SceneTargets& st : targets) images += st.images.size();
  const auto [b, e] = ShardRange(images, s);
  size_t i = 0;
  for (const SceneTargets& st : targets) {
    SceneTargets part{st.scene_id, {}};
    for (const ImageTargets& it : st.images) {
      if (i >= b && i < e) part.images.push_back(it);
      ++i;
    }
    if (!part.images.empty()) out.push_back(std::move(part));
  }
  return out;
}

ShardUnits ShardUnitsOf(const std::vector<SceneTargets>& targets, const Shard& s) {
  ShardUnits u;
  const bool by_scene = targets.size() >= static_cast<size_t>(s.count);
  u.unit = by_scene ? "scene" : "image";
  if (by_scene) {
    u.num_units = targets.size();
  } else {
    for (const SceneTargets& st : targets) u.num_units += st.images.size();
  }
  std::tie(u.begin, u.end) = ShardRange(u.num_units, s);
  for (const SceneTargets& st : ShardTargets(targets, s))
    u.images += static_cast<long>(st.images.size());
  return u;
}

PartWriter::PartWriter(StagedOutput* out, std::filesystem::path part_dir)
    : out_(out), dir_(std::move(part_dir)) {}

void PartWriter::Add(const std::string& relative, const std::string& text) {
  out_->Add(dir_ / relative, text);
  files_[relative] = {{"bytes", text.size()}, {"fnv1a64", Fnv1a64Hex(Fnv1a64(text))}};
}

void PartWriter::AddManifest(const ShardRun& run, const std::filesystem::path& input,
                             const ShardUnits& units) {
  Json j = run.manifest;
  j["shard"] = run.shard.index;
  j["num_shards"] = run.shard.count;
  if (!input.empty()) j["input_fnv"] = FileFnv(input);
  j["unit"] = units.unit;
  j["num_units"] = units.num_units;
  j["unit_range"] = {units.begin, units.end};
  j["units"] = units.end - units.begin;
  j["images"] = units.images;
  j["files"] = files_;
  j["bopeval_version"] = BOPEVAL_VERSION;
  out_->Add(dir_ / kPartManifestName, j.dump(1) + "\n");
}

void StagePartErrors(PartWriter* out, const std::string& folder, const ErrorSet& set) {
  for (int scene_id : set.scene_order)
    out->Add(folder + "/" + fmt::format("errors_{:06d}.json", scene_id),
             ErrorFileText(set.scenes.at(scene_id)));
}

std::string FileFnv(const std::filesystem::path& path) {
  return Fnv1a64Hex(Fnv1a64(ReadFileText(path)));
}

std::string PartSet::ManifestFile(size_t k) const {
  return (parts.at(k) / kPartManifestName).string();
}

namespace {

// The largest shard count (as --shard's).
constexpr long kMaxShards = 1000000;

// A K-of-N folder name's number, or -1 when it is beyond kMaxShards.
long PartNumber(const std::string& text) {
  long v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v > kMaxShards) return -1;
  return v;
}

const std::string& ManifestString(const Json& j, const char* key, const std::string& file) {
  const Json& v = JsonMember(j, key, file, "");
  if (!v.is_string()) throw InputError(file, 0, key, "expected a string");
  return v.get_ref<const std::string&>();
}

// A non-negative integer member (sizes, unit counts).
long ManifestCount(const Json& v, const std::string& file, const std::string& field) {
  if (!v.is_number_integer() ||
      (v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() < 0))
    throw InputError(file, 0, field, "expected a non-negative integer");
  if (v.get<unsigned long long>() > static_cast<unsigned long long>(LONG_MAX))
    throw InputError(file, 0, field, "out of range");
  return static_cast<long>(v.get<unsigned long long>());
}

// The types of the run's fields that the merge reads.
void CheckManifestTypes(const Json& j, const std::string& file) {
  const std::string& command = ManifestString(j, "command", file);
  const Json& args = JsonMember(j, "args", file, "");
  if (!args.is_array()) throw InputError(file, 0, "args", "expected a list of strings");
  if (args.empty())
    throw InputError(file, 0, "args", "empty (the command line of the shards is missing)");
  for (size_t i = 0; i < args.size(); ++i)
    if (!args[i].is_string())
      throw InputError(file, 0, fmt::format("args[{}]", i), "expected a string");
  if (args[0].get_ref<const std::string&>() != command)
    throw InputError(file, 0, "args",
                     fmt::format("starts with '{}', not the command '{}'",
                                 args[0].get_ref<const std::string&>(), command));
  ManifestString(j, "cwd", file);
  if (j.contains("input_fnv") && !j["input_fnv"].is_string())
    throw InputError(file, 0, "input_fnv", "expected a string");
  ManifestString(j, "unit", file);
  ManifestCount(JsonMember(j, "num_units", file, ""), file, "num_units");
  ManifestCount(JsonMember(j, "units", file, ""), file, "units");
  ManifestCount(JsonMember(j, "images", file, ""), file, "images");
  const Json& range = JsonMember(j, "unit_range", file, "");
  if (!range.is_array() || range.size() != 2)
    throw InputError(file, 0, "unit_range", "expected [begin, end]");
  ManifestCount(range[0], file, "unit_range[0]");
  ManifestCount(range[1], file, "unit_range[1]");
  if (!JsonMember(j, "files", file, "").is_object())
    throw InputError(file, 0, "files", "expected an object (file -> bytes, fnv1a64)");
}

// A listed name: a relative path inside the part, no "..", no empty or "." component.
bool SafeRelativeName(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  const std::filesystem::path p(name);
  for (const auto& c : p)
    if (c == ".." || c == "." || c.empty()) return false;
  return name.back() != '/';
}

// The part's files against its manifest's "files": each listed one there, a regular file
// with the listed size and FNV-1a; no other file (nor a symbolic link) in the part.
void CheckPartFiles(const std::filesystem::path& part, const Json& manifest,
                    const std::string& mfile) {
  namespace fs = std::filesystem;
  const Json& files = manifest["files"];
  for (auto it = files.begin(); it != files.end(); ++it) {
    const std::string field = "files." + it.key();
    if (!SafeRelativeName(it.key()) || it.key() == kPartManifestName)
      throw InputError(mfile, 0, field, "not a file name inside the part");
    if (!it->is_object()) throw InputError(mfile, 0, field, "expected {bytes, fnv1a64}");
    const long bytes =
        ManifestCount(JsonMember(*it, "bytes", mfile, field), mfile, field + ".bytes");
    const Json& fnv = JsonMember(*it, "fnv1a64", mfile, field);
    if (!fnv.is_string()) throw InputError(mfile, 0, field + ".fnv1a64", "expected a string");
    const fs::path path = part / it.key();
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(path, ec);
    if (!fs::is_regular_file(st))
      throw InputError(path.string(), 0, field,
                       fs::exists(st) ? "not a regular file (the manifest lists a file here)"
                                      : "missing: the manifest lists it (the part was changed "
                                        "after its shard wrote it; rerun that shard)");
    const std::string text = ReadFileText(path);
    if (static_cast<long>(text.size()) != bytes ||
        Fnv1a64Hex(Fnv1a64(text)) != fnv.get_ref<const std::string&>())
      throw InputError(path.string(), 0, field,
                       fmt::format("{} bytes, FNV-1a {}: not the file the shard wrote ({} bytes, "
                                   "FNV-1a {}; rerun that shard)",
                                   text.size(), Fnv1a64Hex(Fnv1a64(text)), bytes,
                                   fnv.get_ref<const std::string&>()));
  }
  for (auto it = fs::recursive_directory_iterator(part); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::file_status st = it->symlink_status();
    const std::string rel = fs::relative(it->path(), part).generic_string();
    if (fs::is_symlink(st))
      throw InputError(it->path().string(), 0, "files",
                       "a symbolic link in a part (a shard writes none)");
    if (fs::is_directory(st)) continue;
    if (rel != kPartManifestName && !files.contains(rel))
      throw InputError(it->path().string(), 0, "files",
                       fmt::format("not one of the files that {} lists (a file of another part or "
                                   "run? remove it or rerun the shard)",
                                   mfile));
  }
}

}  // namespace

PartSet LoadPartSet(const std::filesystem::path& parts_dir) {
  PartSet ps;
  ps.dir = parts_dir;
  const std::string dir = parts_dir.string();
  if (!std::filesystem::is_directory(parts_dir))
    throw InputError(dir, 0, "", "not a parts folder (made by --shard K/N)");
  static const std::regex kName("([0-9]+)-of-([0-9]+)");
  std::map<long, std::filesystem::path> found;
  long count = -1;
  std::filesystem::path first;
  for (const auto& entry : std::filesystem::directory_iterator(parts_dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || !std::regex_match(name, m, kName)) continue;
    const long k = PartNumber(m[1]), n = PartNumber(m[2]);
    if (n < 1 || k < 0 || k >= n)
      throw InputError(
          entry.path().string(), 0, "shard",
          fmt::format("not a part K-of-N with 0 <= K < N <= {} (remove it)", kMaxShards));
    if (count < 0) {
      count = n;
      first = entry.path();
    } else if (n != count) {
      throw InputError(entry.path().string(), 0, "num_shards",
                       fmt::format("a part of {} shards beside {} (parts of different runs; "
                                   "remove the stale ones)",
                                   n, first.string()));
    }
    found[k] = entry.path();
  }
  if (count < 0) throw InputError(dir, 0, "", "no part (K-of-N folder) in it");
  for (long k = 0; k < count; ++k) {
    auto it = found.find(k);
    const std::filesystem::path part =
        it != found.end()
            ? it->second
            : parts_dir / ShardPartName({static_cast<int>(k), static_cast<int>(count)});
    const std::filesystem::path manifest = part / kPartManifestName;
    if (it == found.end() || !std::filesystem::exists(manifest))
      throw InputError(manifest.string(), 0, "shard",
                       fmt::format("part {} of {} is missing or unfinished", k, count));
    Json j = LoadJsonFile(manifest);
    const std::string file = manifest.string();
    if (!j.is_object()) throw InputError(file, 1, "", "expected a JSON object");
    if (JsonInt(JsonMember(j, "shard", file, ""), file, "shard") != k ||
        JsonInt(JsonMember(j, "num_shards", file, ""), file, "num_shards") != count)
      throw InputError(file, 0, "shard",
                       fmt::format("the manifest is not the one of part {} of {}", k, count));
    CheckManifestTypes(j, file);
    ps.parts.push_back(part);
    ps.manifests.push_back(std::move(j));
  }
  // One run: every field but the shard's own equal to part 0's.
  auto run_fields = [](Json j) {
    for (const char* own : {"shard", "unit_range", "units", "images", "files", "counts"})
      j.erase(own);
    return j;
  };
  const Json ref = run_fields(ps.manifests[0]);
  for (size_t k = 1; k < ps.manifests.size(); ++k) {
    const Json other = run_fields(ps.manifests[k]);
    if (other == ref) continue;
    std::string field;
    for (auto it = ref.begin(); it != ref.end() && field.empty(); ++it)
      if (!other.contains(it.key()) || other[it.key()] != *it) field = it.key();
    for (auto it = other.begin(); it != other.end() && field.empty(); ++it)
      if (!ref.contains(it.key())) field = it.key();
    throw InputError(
        ps.ManifestFile(k), 0, field,
        fmt::format("part {} comes from a different run than part 0 ({})", k, ps.ManifestFile(0)));
  }
  for (size_t k = 0; k < ps.parts.size(); ++k)
    CheckPartFiles(ps.parts[k], ps.manifests[k], ps.ManifestFile(k));
  return ps;
}

void CheckPartResults(const PartSet& parts, const std::filesystem::path& input,
                      const std::vector<SceneTargets>& targets) {
  const Json& m = parts.manifests.at(0);
  const std::string fnv = FileFnv(input);
  if (!m.contains("input_fnv") || m["input_fnv"] != fnv)
    throw InputError(
        parts.ManifestFile(0), 0, "input_fnv",
        fmt::format("the shards read another version of {} (FNV-1a {} now)", input.string(), fnv));
  const int n = static_cast<int>(parts.parts.size());
  for (int k = 0; k < n; ++k) {
    const ShardUnits u = ShardUnitsOf(targets, {k, n});
    const Json& j = parts.manifests[static_cast<size_t>(k)];
    const std::string file = parts.ManifestFile(static_cast<size_t>(k));
    auto differs = [&](const char* field, const std::string& what) {
      return InputError(
          file, 0, field,
          fmt::format("{}; the run's part {} of {} has {} (parts of another run, "
                      "or changed)",
                      what, k, n,
                      fmt::format("{} {} units [{}, {}) of {}, {} images",
                                  u.unit == "scene" ? "scene" : "image", u.end - u.begin, u.begin,
                                  u.end, u.num_units, u.images)));
    };
    if (j["unit"] != u.unit || j["num_units"].get<unsigned long long>() != u.num_units)
      throw differs("unit", fmt::format("{} units of kind '{}'", j["num_units"].dump(),
                                        j["unit"].get_ref<const std::string&>()));
    const Json& r = j["unit_range"];
    if (r[0].get<unsigned long long>() != u.begin || r[1].get<unsigned long long>() != u.end ||
        j["units"].get<unsigned long long>() != u.end - u.begin)
      throw differs("unit_range",
                    fmt::format("units {} ({} of them)", r.dump(), j["units"].dump()));
    if (j["images"].get<long long>() != u.images)
      throw differs("images", fmt::format("{} images", j["images"].dump()));
  }
}

ErrorSet LoadMergedErrors(const PartSet& parts, const std::string& folder, ErrorType type,
                          int n_top, const DatasetData& data, const ResultsData& results) {
  namespace fs = std::filesystem;
  ErrorSet set;
  set.type = type;
  set.n_top = n_top;
  std::set<int> target_scenes;
  for (const SceneTargets& st : data.targets) target_scenes.insert(st.scene_id);
  const int n = static_cast<int>(parts.parts.size());
  std::vector<std::set<std::pair<int, int>>> part_images(parts.parts.size());
  for (int k = 0; k < n; ++k) {
    for (const SceneTargets& st : ShardTargets(data.targets, {k, n}))
      for (const ImageTargets& it : st.images)
        part_images[static_cast<size_t>(k)].insert({st.scene_id, it.im_id});
    // No file of a scene that is not a target scene (the merge would skip it).
    const fs::path dir = parts.parts[static_cast<size_t>(k)] / folder;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    static const std::regex kFile("errors_([0-9]{6})\\.json");
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::smatch m;
      const std::string name = entry.path().filename().string();
      if (!std::regex_match(name, m, kFile) || !target_scenes.count(std::stoi(m[1])))
        throw InputError(entry.path().string(), 0, "scene_id",
                         "not an errors file of a target scene of the run");
    }
  }
  std::set<std::tuple<int, int, int, int>> seen;
  size_t num_values = 0;  // per GT, the same in every record (VSD: one per tau)
  for (const SceneTargets& st : data.targets) {
    set.scene_order.push_back(st.scene_id);
    SceneErrors& recs = set.scenes[st.scene_id];
    for (size_t k = 0; k < parts.parts.size(); ++k) {
      const auto path = parts.parts[k] / folder / fmt::format("errors_{:06d}.json", st.scene_id);
      if (!fs::exists(path)) continue;
      const std::string file = path.string();
      SceneErrors more = LoadErrorFile(path);
      for (size_t i = 0; i < more.size(); ++i) {
        ErrorRecord& r = more[i];
        auto bad = [&](const std::string& field, const std::string& what) {
          return InputError(file, 0, fmt::format("[{}].{}", i, field),
                            fmt::format("{} (not a record of this run's part {})", what, k));
        };
        if (r.scene_id != st.scene_id || !part_images[k].count({r.scene_id, r.im_id}))
          throw bad("im_id", fmt::format("scene {} image {} is not a target image of part {}",
                                         r.scene_id, r.im_id, k));
        const auto g = results.groups.find({r.scene_id, r.im_id, r.obj_id});
        if (g == results.groups.end())
          throw bad("obj_id", fmt::format("the results have no row of object {} in scene {} "
                                          "image {}",
                                          r.obj_id, r.scene_id, r.im_id));
        if (r.est_id < 0 || static_cast<size_t>(r.est_id) >= g->second.size())
          throw bad("est_id",
                    fmt::format("estimate {} of object {} in scene {} image {}: the "
                                "results have {}",
                                r.est_id, r.obj_id, r.scene_id, r.im_id, g->second.size()));
        if (!seen.insert({r.scene_id, r.im_id, r.obj_id, r.est_id}).second)
          throw bad("est_id", "a second record of the same estimate");
        const SceneData& sd = data.scenes.at(r.scene_id);
        const auto gt = sd.gt.find(r.im_id);
        int last = -1;
        for (const GtError& e : r.errors) {
          const std::string f = fmt::format("errors.{}", e.gt_id);
          if (gt == sd.gt.end() || e.gt_id < 0 ||
              static_cast<size_t>(e.gt_id) >= gt->second.size() ||
              gt->second[static_cast<size_t>(e.gt_id)].obj_id != r.obj_id)
            throw bad(f, fmt::format("GT {} is no GT instance of object {} in scene {} image {}",
                                     e.gt_id, r.obj_id, r.scene_id, r.im_id));
          if (e.gt_id <= last) throw bad(f, "GT ids not ascending");
          last = e.gt_id;
          if (e.values.empty() || (num_values && e.values.size() != num_values))
            throw bad(f, fmt::format("{} values, the other records have {}", e.values.size(),
                                     num_values));
          num_values = e.values.size();
          for (double v : e.values)
            if (!(v >= 0)) throw bad(f, fmt::format("error {} is not a number >= 0", v));
        }
        recs.push_back(std::move(r));
      }
    }
  }
  return set;
}

}  // namespace bopeval

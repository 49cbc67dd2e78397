#include "eval/error_records.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {

std::string ErrorFileText(const SceneErrors& records) {
  return BopJsonListText(records.size(), 200, [&](size_t i) {
    const ErrorRecord& r = records[i];
    Json e = Json::object();
    Json errs = Json::object();
    Json visib = Json::object();
    // The gt_ids of a record are distinct: append without ordered_map's linear key search
    // (quadratic in the GT instances of an image otherwise).
    using Entries = Json::object_t::Container;
    Entries& errs_entries = errs.get_ref<Json::object_t&>();
    Entries& visib_entries = visib.get_ref<Json::object_t&>();
    errs_entries.reserve(r.errors.size());
    visib_entries.reserve(r.errors.size());
    for (const GtError& g : r.errors) {
      errs_entries.emplace_back(std::to_string(g.gt_id), Json(g.values));
      visib_entries.emplace_back(std::to_string(g.gt_id), Json(g.visib_fract));
    }
    e["errors"] = errs;
    e["est_id"] = r.est_id;
    e["gt_visib_fracts"] = visib;
    e["im_id"] = r.im_id;
    e["obj_id"] = r.obj_id;
    e["scene_id"] = r.scene_id;
    e["score"] = r.score;
    return PyDumps(e);
  });
}

void WriteOutputFiles(const std::vector<OutputFile>& files) {
  for (const OutputFile& f : files) WriteFileAtomic(f.path, f.text);
}

void RefuseLinkedFolders(const std::filesystem::path& root, const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const fs::path base = root.empty() ? fs::path(".") : root;
  const fs::path rel = path.lexically_normal().lexically_relative(base.lexically_normal());
  if (rel.empty() || *rel.begin() == "..") return;
  fs::path at = base;
  auto last = rel.end();
  --last;  // the file itself: a link there is replaced by the rename, not followed
  for (auto it = rel.begin(); it != last; ++it) {
    if (*it == ".") continue;
    at /= *it;
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(at, ec)))
      throw InputError(at.string(), 0, "",
                       fmt::format("a symbolic link inside the output folder {}: bopeval does not "
                                   "write through it (remove it, or give another --out)",
                                   base.string()));
  }
}

StagedOutput::StagedOutput(std::filesystem::path root) : root_(std::move(root)) {
  if (root_.empty()) root_ = ".";
}

StagedOutput::~StagedOutput() { Cleanup(); }

void StagedOutput::Cleanup() noexcept {
  std::error_code ec;
  if (!staging_.empty()) std::filesystem::remove_all(staging_, ec);
  staging_.clear();
  if (made_root_ && std::filesystem::is_empty(root_, ec)) std::filesystem::remove(root_, ec);
  made_root_ = false;
}

void StagedOutput::MakeStaging() {
  if (staging_.empty()) {
    made_root_ = !std::filesystem::exists(root_);
    // Unique across the processes sharing root, on one machine or several (the shards of
    // one run on a cluster file system): host, pid and the time. What killed runs of this
    // host left in root goes first.
    RemoveStaleTemporaries(root_);
    staging_ = root_ / StagingFolderName(static_cast<long>(
                           std::chrono::steady_clock::now().time_since_epoch().count()));
    std::filesystem::remove_all(staging_);  // left by a killed run with the same pid
    std::filesystem::create_directories(staging_);
  }
}

void StagedOutput::Add(const std::filesystem::path& path, const std::string& text) {
  MakeStaging();
  WriteFileAtomic(staging_ / std::to_string(paths_.size()), text);
  paths_.push_back(path);
}

size_t StagedOutput::Reserve(size_t n) {
  MakeStaging();
  const size_t first = paths_.size();
  paths_.resize(first + n);
  return first;
}

void StagedOutput::AddAt(size_t index, const std::filesystem::path& path, const std::string& text) {
  if (index >= paths_.size() || !paths_[index].empty())
    throw std::logic_error(fmt::format("staged output: place {} is not reserved or taken", index));
  WriteFileAtomic(staging_ / std::to_string(index), text);
  paths_[index] = path;
}

void StagedOutput::Add(const std::vector<OutputFile>& files) {
  for (const OutputFile& f : files) Add(f.path, f.text);
}

void StagedOutput::Commit() {
  for (const std::filesystem::path& p : paths_)
    if (p.empty()) throw std::logic_error("staged output: a reserved place was never written");
  std::set<std::filesystem::path> checked;
  for (const std::filesystem::path& p : paths_)
    if (checked.insert(p.parent_path()).second) RefuseLinkedFolders(root_, p);
  for (size_t i = 0; i < paths_.size(); ++i) {
    if (paths_[i].has_parent_path()) std::filesystem::create_directories(paths_[i].parent_path());
    std::filesystem::rename(staging_ / std::to_string(i), paths_[i]);
  }
  paths_.clear();
  made_root_ = false;  // the outputs are in it now
  Cleanup();
}

std::vector<std::filesystem::path> ErrorFolderPaths(const std::filesystem::path& result_dir,
                                                    ErrorType type, int n_top,
                                                    const std::vector<double>& vsd_taus,
                                                    double vsd_delta) {
  if (type != ErrorType::kVsd) return {result_dir / ErrorSignature(type, n_top)};
  std::vector<std::filesystem::path> dirs;
  for (double tau : vsd_taus)
    dirs.push_back(result_dir / ErrorSignature(type, n_top, vsd_delta, tau));
  return dirs;
}

ErrorFolder ErrorFolderOf(const ErrorSet& set, const std::filesystem::path& result_dir,
                          size_t index, const std::vector<double>& vsd_taus, double vsd_delta) {
  const auto dirs = ErrorFolderPaths(result_dir, set.type, set.n_top, vsd_taus, vsd_delta);
  ErrorFolder f{dirs.at(index), set};
  if (set.type == ErrorType::kVsd)
    for (auto& [scene_id, recs] : f.set.scenes)
      for (ErrorRecord& r : recs)
        for (GtError& g : r.errors) g.values = {g.values.at(index)};
  return f;
}

std::vector<ErrorFolder> SplitErrorFolders(const ErrorSet& set,
                                           const std::filesystem::path& result_dir,
                                           const std::vector<double>& vsd_taus, double vsd_delta) {
  const auto dirs = ErrorFolderPaths(result_dir, set.type, set.n_top, vsd_taus, vsd_delta);
  if (set.type != ErrorType::kVsd) return {{dirs[0], set}};
  std::vector<ErrorFolder> out;
  for (size_t ti = 0; ti < dirs.size(); ++ti) {
    ErrorFolder f{dirs[ti], set};
    for (auto& [scene_id, recs] : f.set.scenes)
      for (ErrorRecord& r : recs)
        for (GtError& g : r.errors) g.values = {g.values.at(ti)};
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<OutputFile> ErrorFolderFiles(const ErrorFolder& folder) {
  std::vector<OutputFile> files;
  for (int scene_id : folder.set.scene_order)
    files.push_back({folder.dir / fmt::format("errors_{:06d}.json", scene_id),
                     ErrorFileText(folder.set.scenes.at(scene_id))});
  return files;
}

SceneErrors LoadErrorFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_array()) throw InputError(file, 1, "", "expected a JSON list of error records");
  SceneErrors out;
  out.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& e = j[i];
    ErrorRecord r;
    r.scene_id = JsonInt(JsonMember(e, "scene_id", file, ctx), file, ctx + ".scene_id");
    r.im_id = JsonInt(JsonMember(e, "im_id", file, ctx), file, ctx + ".im_id");
    r.obj_id = JsonInt(JsonMember(e, "obj_id", file, ctx), file, ctx + ".obj_id");
    r.est_id = JsonInt(JsonMember(e, "est_id", file, ctx), file, ctx + ".est_id");
    r.score = JsonNumber(JsonMember(e, "score", file, ctx), file, ctx + ".score");
    const Json& errs = JsonMember(e, "errors", file, ctx);
    const Json* visib = e.contains("gt_visib_fracts") ? &e["gt_visib_fracts"] : nullptr;
    if (!errs.is_object()) throw InputError(file, 0, ctx + ".errors", "expected an object");
    // gt_visib_fracts has the keys of errors in the same order when bop_toolkit or bopeval
    // wrote the file: look at the same position first (a search per key would be quadratic).
    size_t pos = 0;
    for (auto it = errs.begin(); it != errs.end(); ++it, ++pos) {
      GtError g;
      try {
        g.gt_id = std::stoi(it.key());
      } catch (...) {
        throw InputError(file, 0, ctx + ".errors", "gt_id key is not an integer");
      }
      const std::string f = ctx + ".errors." + it.key();
      if (it->is_array()) {
        for (const Json& v : *it) g.values.push_back(JsonNumber(v, file, f));
      } else {
        g.values.push_back(JsonNumber(*it, file, f));
      }
      const Json* vfp = nullptr;
      if (visib && visib->is_object()) {
        const Json::object_t::Container& entries = visib->get_ref<const Json::object_t&>();
        if (pos < entries.size() && entries[pos].first == it.key()) {
          vfp = &entries[pos].second;
        } else if (auto f = visib->find(it.key()); f != visib->end()) {
          vfp = &*f;
        }
      }
      if (vfp) {
        const Json& vf = *vfp;
        // bop_toolkit's GPU path writes one-element lists.
        g.visib_fract = JsonNumber(vf.is_array() && !vf.empty() ? vf[0] : vf, file,
                                   ctx + ".gt_visib_fracts." + it.key());
      }
      r.errors.push_back(std::move(g));
    }
    // Matching iterates the errors dict in the file's key order; bop_toolkit
    // always writes ascending gt_ids, so keep the file order.
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace bopeval

#include "reports/eval_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "core/input_error.h"
#include "core/numeric.h"
#include "dataset/bop_dataset.h"
#include "dataset/model.h"
#include "eval/error_records.h"
#include "eval/error_type.h"
#include "eval/scores_stage.h"
#include "reports/object_names.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSummaryFile = "bopeval_summary.json";
constexpr const char* kBop19File = "scores_bop19.json";

std::vector<double> NumberList(const Json& j, const std::string& file, const std::string& field) {
  if (!j.is_array()) throw InputError(file, 0, field, "expected a list of numbers");
  std::vector<double> v;
  for (size_t i = 0; i < j.size(); ++i)
    v.push_back(JsonNumber(j[i], file, fmt::format("{}[{}]", field, i)));
  return v;
}

std::map<int, double> IntKeyedNumbers(const Json& j, const std::string& file,
                                      const std::string& field) {
  if (!j.is_object()) throw InputError(file, 0, field, "expected an object");
  std::map<int, double> m;
  for (auto it = j.begin(); it != j.end(); ++it) {
    int key = 0;
    try {
      size_t used = 0;
      key = std::stoi(it.key(), &used);
      if (used != it.key().size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw InputError(file, 0, field, fmt::format("key '{}' is not an integer", it.key()));
    }
    m[key] = JsonNumber(*it, file, field + "." + it.key());
  }
  return m;
}

ThresholdScores ParseScores(const Json& j, const std::string& file, const std::string& field) {
  if (!j.is_object()) throw InputError(file, 0, field, "expected an object");
  ThresholdScores s;
  s.recall = JsonNumber(JsonMember(j, "recall", file, field), file, field + ".recall");
  s.obj_recalls =
      IntKeyedNumbers(JsonMember(j, "obj_recalls", file, field), file, field + ".obj_recalls");
  s.scene_recalls =
      IntKeyedNumbers(JsonMember(j, "scene_recalls", file, field), file, field + ".scene_recalls");
  if (j.contains("mean_obj_recall"))
    s.mean_obj_recall = JsonNumber(j["mean_obj_recall"], file, field + ".mean_obj_recall");
  if (j.contains("mean_scene_recall"))
    s.mean_scene_recall = JsonNumber(j["mean_scene_recall"], file, field + ".mean_scene_recall");
  s.targets_count =
      JsonInt(JsonMember(j, "targets_count", file, field), file, field + ".targets_count");
  s.tp_count = JsonInt(JsonMember(j, "tp_count", file, field), file, field + ".tp_count");
  if (j.contains("gt_count")) s.gt_count = JsonInt(j["gt_count"], file, field + ".gt_count");
  return s;
}

// Mean over the threshold settings of a per-key recall map (numpy's pairwise mean).
std::map<int, double> MeanOverSettings(const std::vector<ThresholdScores>& scores,
                                       std::map<int, double> ThresholdScores::*member) {
  std::map<int, std::vector<double>> per_key;
  for (const ThresholdScores& s : scores)
    for (const auto& [k, v] : s.*member) per_key[k].push_back(v);
  std::map<int, double> out;
  for (const auto& [k, v] : per_key) out[k] = NumpyMean(v);
  return out;
}

void DeriveCurves(ErrorTypeRun* t) {
  const size_t n_th = t->thresholds.size();
  const size_t n_tau = t->taus.empty() ? 1 : t->taus.size();
  t->curve.assign(n_th, 0.0);
  std::set<int> objs;
  for (const ThresholdScores& s : t->scores)
    for (const auto& [o, r] : s.obj_recalls) objs.insert(o);
  for (int o : objs) t->obj_curves[o].assign(n_th, 0.0);
  for (size_t j = 0; j < n_th; ++j) {
    std::vector<double> r;
    std::map<int, std::vector<double>> ro;
    for (size_t i = 0; i < n_tau; ++i) {
      const ThresholdScores& s = t->scores[i * n_th + j];
      r.push_back(s.recall);
      for (int o : objs) {
        auto f = s.obj_recalls.find(o);
        ro[o].push_back(f == s.obj_recalls.end() ? 0.0 : f->second);
      }
    }
    t->curve[j] = NumpyMean(r);
    for (int o : objs) t->obj_curves[o][j] = NumpyMean(ro[o]);
  }
}

// error=<type>_ntop=<n>[_delta=..._tau=<tau>] folders of `type`; one group (the ntop=-1 one
// when there are several), taus ascending.
std::vector<fs::path> FindErrorDirs(const fs::path& dir, ErrorType type) {
  const std::string prefix = "error=" + ErrorTypeName(type) + "_ntop=";
  std::map<std::string, std::vector<std::pair<double, fs::path>>> groups;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_directory()) continue;
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string group = name;
    double tau = 0;
    const size_t p = name.find("_tau=");
    if (p != std::string::npos) {
      group = name.substr(0, p);
      try {
        tau = std::stod(name.substr(p + 5));
      } catch (const std::exception&) {
        continue;
      }
    }
    groups[group].emplace_back(tau, e.path());
  }
  if (groups.empty()) return {};
  auto chosen = groups.begin();
  for (auto it = groups.begin(); it != groups.end(); ++it)
    if (it->first.rfind(prefix + "-1", 0) == 0 &&
        (it->first.size() == prefix.size() + 2 || it->first[prefix.size() + 2] == '_')) {
      chosen = it;
      break;
    }
  std::sort(chosen->second.begin(), chosen->second.end());
  std::vector<fs::path> out;
  for (const auto& [tau, p] : chosen->second) out.push_back(p);
  return out;
}

std::vector<fs::path> FilesWithPrefix(const fs::path& dir, const std::string& prefix) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind(prefix, 0) == 0 && e.path().extension() == ".json")
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct NormalizationData {
  bool available = false;
  std::map<int, ModelInfo> models_info;
  DatasetParams params;  // MSPD's 640 / W per scene (the scene's eval sensor)
};

NormalizationData LoadNormalization(const EvalRun& run, const LoadRunOptions& opt) {
  NormalizationData n;
  if (!opt.datasets_path) return n;
  DatasetParams params;
  try {
    params = GetDatasetParams(run.name.dataset, run.name.split, run.name.split_type, opt.overrides,
                              *opt.datasets_path);
  } catch (const std::invalid_argument& e) {
    throw InputError((run.dir / kSummaryFile).string(), 0, "result_name", e.what());
  }
  const BopPaths paths(*opt.datasets_path, params);
  n.models_info = LoadModelsInfo(paths.ModelsInfo());
  n.params = params;
  n.available = true;
  return n;
}

void LoadErrors(const NormalizationData& norm, ErrorTypeRun* t) {
  if (t->error_dirs.empty()) return;
  const fs::path& d = t->error_dirs.front();
  if (t->type == ErrorType::kVsd) {
    const std::string name = d.filename().string();
    t->histogram_tau = std::stod(name.substr(name.find("_tau=") + 5));
  }
  const Normalization kind = NormalizationOf(t->type);
  t->error_normalized = kind == Normalization::kNone ? t->type == ErrorType::kVsd : norm.available;
  long count = 0;
  for (const fs::path& f : FilesWithPrefix(d, "errors_")) {
    for (const ErrorRecord& r : LoadErrorFile(f)) {
      ++count;
      double e = std::numeric_limits<double>::infinity();
      for (const GtError& g : r.errors)
        if (!g.values.empty()) e = std::min(e, g.values.front());
      if (norm.available)  // as the scores stage normalises
        e = NormalizedError(t->type, e, r.obj_id, norm.models_info,
                            norm.params.MspdFactor(r.scene_id), f.string());
      t->min_errors.push_back(e);
    }
  }
  t->estimates = count;
  t->false_positives = count - t->true_positives;
  const std::vector<fs::path> matches = FilesWithPrefix(d, "matches_");
  if (matches.empty()) return;
  const std::string fname = matches.front().string();
  const Json j = LoadJsonFile(matches.front());
  if (!j.is_array()) throw InputError(fname, 1, "", "expected a JSON list of matches");
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& v = JsonMember(j[i], "valid", fname, ctx);
    if (!v.is_boolean()) throw InputError(fname, 0, ctx + ".valid", "expected true/false");
    if (!v.get<bool>()) continue;
    ++t->obj_targets[JsonInt(JsonMember(j[i], "obj_id", fname, ctx), fname, ctx + ".obj_id")];
    ++t->scene_targets[JsonInt(JsonMember(j[i], "scene_id", fname, ctx), fname, ctx + ".scene_id")];
  }
}

long CountNumbers(const Json& j) {
  if (j.is_number()) return 1;
  long n = 0;
  if (j.is_object() || j.is_array())
    for (const Json& e : j) n += CountNumbers(e);
  return n;
}

void FlattenNumbers(const Json& j, const std::string& key, ExtraScoreFile* out) {
  if (j.is_number()) {
    out->values.push_back({key, j.get<double>(), j.is_number_integer()});
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      FlattenNumbers(*it, key.empty() ? it.key() : key + "." + it.key(), out);
  } else if (j.is_array()) {
    bool numbers = true;
    for (const Json& e : j) numbers &= e.is_number();
    if (!numbers || j.size() > ExtraScoreFile::kMaxArray) {
      out->omitted_values += CountNumbers(j);
      return;
    }
    for (size_t i = 0; i < j.size(); ++i) FlattenNumbers(j[i], fmt::format("{}[{}]", key, i), out);
  }
}

}  // namespace

const ErrorTypeRun* EvalRun::Find(ErrorType type) const {
  for (const ErrorTypeRun& t : types)
    if (t.type == type) return &t;
  return nullptr;
}

std::vector<ErrorType> ErrorTypesOf(const std::vector<const EvalRun*>& runs) {
  std::vector<ErrorType> types;
  for (const EvalRun* r : runs)
    for (const ErrorTypeRun& t : r->types)
      if (std::find(types.begin(), types.end(), t.type) == types.end()) types.push_back(t.type);
  std::sort(types.begin(), types.end());
  return types;
}

std::vector<ErrorType> ErrorTypesOf(const std::vector<EvalRun>& runs) {
  std::vector<const EvalRun*> ptrs;
  for (const EvalRun& r : runs) ptrs.push_back(&r);
  return ErrorTypesOf(ptrs);
}

std::string ErrorTypeShortName(ErrorType type) {
  if (type == ErrorType::kAd) return "ADD(-S)";
  if (type == ErrorType::kAdi) return "ADD-S";
  std::string up = ErrorTypeName(type);
  for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return up;
}

std::string ErrorTypeLabel(ErrorType type) { return "AR_" + ErrorTypeShortName(type); }

std::string RecallAt01dLabel(ErrorType type) { return ErrorTypeShortName(type) + " 0.1d"; }

std::string ErrorUnit(ErrorType type, bool normalized) {
  switch (type) {
    case ErrorType::kVsd:
      return "";
    case ErrorType::kMssd:
    case ErrorType::kAd:
    case ErrorType::kAdd:
    case ErrorType::kAdi:
      return normalized ? "× diameter" : "mm";
    case ErrorType::kMspd:
      return normalized ? "px at 640 wide" : "px";
    case ErrorType::kRe:
      return "deg";
    case ErrorType::kTe:
      return "mm";
    case ErrorType::kProj:
      return "px";
  }
  return "";
}

namespace {

void LoadExtraFiles(EvalRun* run) {
  std::vector<fs::path> extra;
  for (const fs::directory_entry& e : fs::directory_iterator(run->dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ".json" && name != kSummaryFile &&
        name != kBop19File)
      extra.push_back(e.path());
  }
  std::sort(extra.begin(), extra.end());
  for (const fs::path& p : extra) {
    ExtraScoreFile x;
    x.file_name = p.filename().string();
    FlattenNumbers(LoadJsonFile(p), "", &x);
    run->extra_files.push_back(std::move(x));
  }
}

bool HasScoreFilesOfOtherStages(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ".json" &&
        (name == "scores_bop24.json" || name.rfind("scores_paper", 0) == 0))
      return true;
  }
  return false;
}

void LoadModelsInfoNames(const LoadRunOptions& opt, EvalRun* run) {
  if (!opt.datasets_path) return;
  try {
    const DatasetParams params =
        GetDatasetParams(run->name.dataset, run->name.split, run->name.split_type, opt.overrides,
                         *opt.datasets_path);
    run->models_info_names = ModelsInfoNames(BopPaths(*opt.datasets_path, params).ModelsInfo());
  } catch (const std::invalid_argument&) {
    // Unknown dataset: no names (the histograms' normalisation reports it when needed).
  }
}

}  // namespace

const ExtraScoreFile* EvalRun::FindExtra(const std::string& file_name) const {
  for (const ExtraScoreFile& x : extra_files)
    if (x.file_name == file_name) return &x;
  return nullptr;
}

std::optional<double> EvalRun::ExtraValue(const std::string& file_name,
                                          const std::string& key) const {
  if (const ExtraScoreFile* x = FindExtra(file_name))
    for (const ExtraScoreFile::Value& v : x->values)
      if (v.key == key) return v.value;
  return std::nullopt;
}

EvalRun LoadEvalRun(const fs::path& dir_in, const LoadRunOptions& opt) {
  EvalRun run;
  run.dir = dir_in;
  if (run.dir.filename().empty()) run.dir = run.dir.parent_path();
  const fs::path summary_path = run.dir / kSummaryFile;
  const std::string file = summary_path.string();
  if (!fs::is_directory(run.dir))
    throw InputError(run.dir.string(), 0, "",
                     "not a folder (expected an eval OUT/<result> folder)");
  if (!fs::exists(summary_path) && HasScoreFilesOfOtherStages(run.dir)) {
    // A folder of `bopeval bop24` / `bopeval paper` only: named after its result.
    run.has_bop19 = false;
    run.result_name = run.dir.filename().string();
    try {
      run.name = ParseResultFileName(run.result_name + ".csv");
    } catch (const InputError& e) {
      throw InputError(run.dir.string(), 0, "", e.what());
    }
    run.result_name = run.name.result_name;
    if (const fs::path b24 = run.dir / "scores_bop24.json"; fs::exists(b24)) {
      const Json j = LoadJsonFile(b24);
      if (j.is_object() && j.contains("bop24_average_time_per_image")) {
        const double t = JsonNumber(j["bop24_average_time_per_image"], b24.string(),
                                    "bop24_average_time_per_image");
        if (t >= 0) run.time_per_image = t;
      }
    }
    LoadExtraFiles(&run);
    LoadModelsInfoNames(opt, &run);
    return run;
  }
  if (!fs::exists(summary_path))
    throw InputError(file, 0, "",
                     "missing: not a result folder of `bopeval eval` (nor of `bopeval bop24` "
                     "or `bopeval paper`)");
  const Json s = LoadJsonFile(summary_path);
  if (!s.is_object()) throw InputError(file, 1, "", "expected a JSON object");
  const Json& rn = JsonMember(s, "result_name", file, "");
  if (!rn.is_string()) throw InputError(file, 0, "result_name", "expected a string");
  run.result_name = rn.get<std::string>();
  try {
    run.name = ParseResultFileName(run.result_name + ".csv");
  } catch (const InputError& e) {
    throw InputError(file, 0, "result_name", e.what());
  }
  if (s.contains("bopeval_version") && s["bopeval_version"].is_string())
    run.bopeval_version = s["bopeval_version"].get<std::string>();

  const fs::path bop19_path = run.dir / kBop19File;
  if (fs::exists(bop19_path)) {
    run.scores_bop19 = LoadJsonFile(bop19_path);
    if (!run.scores_bop19.is_object())
      throw InputError(bop19_path.string(), 1, "", "expected a JSON object");
  } else {
    run.scores_bop19 = JsonMember(s, "scores_bop19", file, "");
  }
  const std::string bop19_file = fs::exists(bop19_path) ? bop19_path.string() : file;
  if (run.scores_bop19.contains("bop19_average_recall"))
    run.bop19_ar =
        JsonNumber(run.scores_bop19["bop19_average_recall"], bop19_file, "bop19_average_recall");
  if (run.scores_bop19.contains("bop19_average_time_per_image")) {
    const double t = JsonNumber(run.scores_bop19["bop19_average_time_per_image"], bop19_file,
                                "bop19_average_time_per_image");
    if (t >= 0) run.time_per_image = t;
  }

  const Json& recalls = JsonMember(s, "recalls", file, "");
  const Json& avg = JsonMember(s, "average_recall", file, "");
  if (!recalls.is_object()) throw InputError(file, 0, "recalls", "expected an object");
  for (auto it = recalls.begin(); it != recalls.end(); ++it) {
    const std::string f = "recalls." + it.key();
    ErrorTypeRun t;
    try {
      t.type = ParseErrorType(it.key());
    } catch (const std::invalid_argument& e) {
      throw InputError(file, 0, f, e.what());
    }
    const std::string name = it.key();
    t.thresholds = NumberList(JsonMember(*it, "thresholds", file, f), file, f + ".thresholds");
    if (it->contains("taus")) t.taus = NumberList((*it)["taus"], file, f + ".taus");
    const Json& sc = JsonMember(*it, "scores", file, f);
    if (!sc.is_array()) throw InputError(file, 0, f + ".scores", "expected a list");
    for (size_t i = 0; i < sc.size(); ++i)
      t.scores.push_back(ParseScores(sc[i], file, fmt::format("{}.scores[{}]", f, i)));
    const size_t expected = t.thresholds.size() * (t.taus.empty() ? 1 : t.taus.size());
    if (t.scores.size() != expected || expected == 0)
      throw InputError(
          file, 0, f + ".scores",
          fmt::format("{} entries for {} threshold settings", t.scores.size(), expected));
    t.average_recall =
        JsonNumber(JsonMember(avg, name, file, "average_recall"), file, "average_recall." + name);
    if (s.contains("recall_at_0.1d") && s["recall_at_0.1d"].contains(name))
      t.recall_at_01d = JsonNumber(s["recall_at_0.1d"][name], file, "recall_at_0.1d." + name);
    t.obj_ar = MeanOverSettings(t.scores, &ThresholdScores::obj_recalls);
    t.scene_ar = MeanOverSettings(t.scores, &ThresholdScores::scene_recalls);
    DeriveCurves(&t);
    t.targets = t.scores.back().targets_count;
    t.true_positives = t.scores.back().tp_count;
    t.misses = t.targets - t.true_positives;
    t.error_dirs = FindErrorDirs(run.dir, t.type);
    run.types.push_back(std::move(t));
  }
  std::stable_sort(run.types.begin(), run.types.end(),
                   [](const ErrorTypeRun& a, const ErrorTypeRun& b) { return a.type < b.type; });

  if (opt.load_errors) {
    const NormalizationData norm = LoadNormalization(run, opt);
    for (ErrorTypeRun& t : run.types) LoadErrors(norm, &t);
  }

  LoadExtraFiles(&run);
  LoadModelsInfoNames(opt, &run);
  return run;
}

std::vector<ImageScore> RankImages(const EvalRun& run, ErrorType type) {
  const ErrorTypeRun* t = run.Find(type);
  if (!t)
    throw InputError((run.dir / kSummaryFile).string(), 0, "recalls",
                     fmt::format("error type '{}' was not computed", ErrorTypeName(type)));
  std::map<std::pair<int, int>, std::pair<long, long>> counts;  // valid, matched
  std::map<std::pair<int, int>, long> valid_gt;
  long files = 0;
  for (const fs::path& d : t->error_dirs) {
    for (const fs::path& f : FilesWithPrefix(d, "matches_")) {
      ++files;
      const std::string fname = f.string();
      const Json j = LoadJsonFile(f);
      if (!j.is_array()) throw InputError(fname, 1, "", "expected a JSON list of matches");
      std::map<std::pair<int, int>, long> valid_here;
      for (size_t i = 0; i < j.size(); ++i) {
        const std::string ctx = fmt::format("[{}]", i);
        const Json& m = j[i];
        const Json& v = JsonMember(m, "valid", fname, ctx);
        if (!v.is_boolean()) throw InputError(fname, 0, ctx + ".valid", "expected true/false");
        if (!v.get<bool>()) continue;
        const std::pair<int, int> key{
            JsonInt(JsonMember(m, "scene_id", fname, ctx), fname, ctx + ".scene_id"),
            JsonInt(JsonMember(m, "im_id", fname, ctx), fname, ctx + ".im_id")};
        auto& c = counts[key];
        ++c.first;
        ++valid_here[key];
        if (JsonInt(JsonMember(m, "est_id", fname, ctx), fname, ctx + ".est_id") != -1) ++c.second;
      }
      for (const auto& [k, n] : valid_here) valid_gt[k] = n;
    }
  }
  if (files == 0)
    throw InputError(
        run.dir.string(), 0, "",
        fmt::format("no matches_*.json files for error type '{}'", ErrorTypeName(type)));
  std::vector<ImageScore> out;
  for (const auto& [key, c] : counts) {
    if (c.first == 0) continue;
    ImageScore s;
    s.scene_id = key.first;
    s.im_id = key.second;
    s.score = static_cast<double>(c.second) / static_cast<double>(c.first);
    s.valid_gt = valid_gt[key];
    out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const ImageScore& a, const ImageScore& b) {
    if (a.score != b.score) return a.score < b.score;
    return std::make_pair(a.scene_id, a.im_id) < std::make_pair(b.scene_id, b.im_id);
  });
  return out;
}

}  // namespace bopeval

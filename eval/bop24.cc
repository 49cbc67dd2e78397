#include "eval/bop24.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <tuple>

#include "core/input_error.h"
#include "core/numeric.h"
#include "eval/errors_stage.h"

namespace bopeval {
namespace {

void CheckSpecs(const std::vector<Bop24ErrorSpec>& specs) {
  if (specs.empty()) throw std::invalid_argument("BOP'24: no error setting given");
  for (const Bop24ErrorSpec& s : specs) {
    if (s.type == ErrorType::kVsd)
      throw std::invalid_argument("BOP'24 detection does not use vsd (mssd, mspd, ad, ...)");
    if (s.thresholds.empty())
      throw std::invalid_argument(fmt::format("BOP'24: setting {} has no threshold", s.Name()));
  }
}

// Distinct error types of the settings, first-appearance order.
std::vector<ErrorType> DistinctTypes(const std::vector<Bop24ErrorSpec>& specs) {
  std::vector<ErrorType> out;
  for (const Bop24ErrorSpec& s : specs)
    if (std::find(out.begin(), out.end(), s.type) == out.end()) out.push_back(s.type);
  return out;
}

// Scores every setting of `specs` on the error sets (one per type) and queues
// the matches / scores / mAP files under `dir`.
std::vector<Bop24TypeScores> ScoreAll(const std::map<ErrorType, ErrorSet>& sets,
                                      const DatasetData& data, const Bop24Options& opt,
                                      const std::filesystem::path& dir, StagedOutput* files) {
  std::vector<Bop24TypeScores> out;
  for (const Bop24ErrorSpec& spec : opt.errors) {
    const ErrorSet& set = sets.at(spec.type);
    const ErrorSet norm = Bop24NormalizedErrors(set, spec, data);
    const std::filesystem::path err_dir = dir / ErrorSignature(spec.type, 0);
    Bop24TypeScores ts;
    ts.spec = spec;
    for (double th : spec.thresholds) {
      Bop24ThresholdScores s = ScoreBop24Threshold(norm, data, th, opt.visib_gt_min);
      const std::string sig = ScoreSignature(th, opt.visib_gt_min);
      if (files) {
        if (opt.write_matches)
          files->Add(err_dir / fmt::format("matches_{}.json", sig), MatchesFileText(s.matches));
        files->Add(err_dir / fmt::format("scores_{}.json", sig), Bop24ScoresFileText(s));
      }
      ts.per_threshold.push_back(std::move(s));
    }
    AggregateBop24(&ts, opt.means);
    if (files)
      files->Add(dir / fmt::format("mAP_{}.csv", spec.Name()),
                 Bop24MapCsvText(ts, data.params.obj_ids));
    out.push_back(std::move(ts));
  }
  return out;
}

std::string Repr(double v) { return std::isnan(v) ? std::string() : PyFloatRepr(v); }

}  // namespace

std::string Bop24ErrorSpec::Name() const {
  return ErrorTypeName(type) + (absolute_mm ? "_mm" : "");
}

std::vector<Bop24ErrorSpec> Bop24DefaultErrors() {
  std::vector<double> mm;
  for (int th = 2; th <= 20; th += 2) mm.push_back(th);
  return {{ErrorType::kMssd, Bop19Fractions(), false},
          {ErrorType::kMssd, mm, true},
          {ErrorType::kMspd, Bop19MspdThresholds(), false}};
}

std::vector<Bop24ErrorSpec> Bop24PoseDetrErrors() {
  std::vector<Bop24ErrorSpec> v = Bop24DefaultErrors();
  v.push_back({ErrorType::kAd, {0.1}, false});
  v.push_back({ErrorType::kAd, {100.0}, true});
  return v;
}

const Bop24TypeScores* Bop24Summary::Find(const std::string& name) const {
  for (const Bop24TypeScores& t : types)
    if (t.spec.Name() == name) return &t;
  return nullptr;
}

Json Bop24Summary::Bop24Json() const {
  Json j = Json::object();
  const Bop24TypeScores* mssd = Find("mssd");
  const Bop24TypeScores* mssd_mm = Find("mssd_mm");
  const Bop24TypeScores* mspd = Find("mspd");
  for (const Bop24TypeScores& t : types) j["bop24_mAP_" + t.spec.Name()] = t.map;
  if (mssd && mspd) j["bop24_mAP"] = NumpyMean({mssd->map, mspd->map});
  if (mssd) j["bop25_mAP"] = NumpyMean({mssd->map});
  if (mssd_mm) j["bop25_mAP_mm"] = NumpyMean({mssd_mm->map});
  j["bop24_average_time_per_image"] = average_time_per_image;
  return j;  // BopJsonText sorts the keys, as save_json
}

double CocoAp(const std::vector<bool>& tp, long num_positives) {
  // The curve: recall_k = TPcum / N (float division: NaN/inf when N = 0, as
  // numpy), precision_k = TPcum / (TPcum + FPcum), then (0, 0) prepended and
  // (1, 0) appended. The point order does not matter below (max over a set).
  const size_t n = tp.size();
  std::vector<double> rec(n + 2), pre(n + 2);
  rec[0] = 0.0;
  pre[0] = 0.0;
  long tp_cum = 0, fp_cum = 0;
  for (size_t k = 0; k < n; ++k) {
    tp[k] ? ++tp_cum : ++fp_cum;
    rec[k + 1] = static_cast<double>(tp_cum) / static_cast<double>(num_positives);
    double p = static_cast<double>(tp_cum) / static_cast<double>(tp_cum + fp_cum);
    if (!std::isfinite(p)) p = 0.0;
    pre[k + 1] = p;
  }
  rec[n + 1] = 1.0;
  pre[n + 1] = 0.0;
  // np.linspace(0, 1, 101) = i * 0.01 (the last is exactly 1.0).
  std::vector<double> interp;
  interp.reserve(101);
  for (int i = 0; i <= 100; ++i) {
    const double rt = i == 100 ? 1.0 : i * 0.01;
    bool any = false;
    double best = 0.0;
    for (size_t k = 0; k < rec.size(); ++k) {
      if (rec[k] >= rt) {  // NaN compares false, as numpy
        best = any ? std::max(best, pre[k]) : pre[k];
        any = true;
      }
    }
    interp.push_back(any ? best : 0.0);
  }
  return NumpyMean(interp);
}

int DefaultMaxEstimatesPerImage(const std::string& dataset) {
  return dataset == "xyzibd" ? 200 : 100;
}

std::vector<Estimate> CapEstimatesPerImage(const std::vector<Estimate>& ests, int cap) {
  std::vector<std::pair<int, int>> order;  // images, first appearance
  std::map<std::pair<int, int>, std::vector<const Estimate*>> groups;
  for (const Estimate& e : ests) {
    auto& g = groups[{e.scene_id, e.im_id}];
    if (g.empty()) order.emplace_back(e.scene_id, e.im_id);
    g.push_back(&e);
  }
  std::vector<Estimate> out;
  out.reserve(ests.size());
  for (const auto& key : order) {
    std::vector<const Estimate*>& g = groups.at(key);
    std::stable_sort(g.begin(), g.end(),
                     [](const Estimate* a, const Estimate* b) { return a->score > b->score; });
    for (size_t i = 0; i < g.size() && static_cast<int>(i) < cap; ++i) out.push_back(*g[i]);
  }
  return out;
}

DatasetData WithGtObjectTargets(DatasetData data) {
  for (SceneTargets& st : data.targets) {
    const SceneData& sd = data.scenes.at(st.scene_id);
    for (ImageTargets& it : st.images) {
      it.objects.clear();
      for (const GtInstance& g : sd.gt.at(it.im_id)) {
        Target* t = nullptr;
        for (Target& o : it.objects)
          if (o.obj_id == g.obj_id) t = &o;
        if (!t) {
          it.objects.push_back({st.scene_id, it.im_id, g.obj_id, 0});
          t = &it.objects.back();
        }
        ++t->inst_count;
      }
    }
  }
  return data;
}

DatasetData ScoringDataFromMatchesFile(const std::filesystem::path& matches_json,
                                       const std::string& dataset, const std::string& split,
                                       const std::string& split_type,
                                       const std::filesystem::path& models_info_path,
                                       const DatasetOverrides& overrides) {
  DatasetData d;
  d.params = GetDatasetParams(dataset, split, split_type, overrides);
  d.models_info = LoadModelsInfo(models_info_path);
  const std::string file = matches_json.string();
  const Json j = LoadJsonFile(matches_json);
  if (!j.is_array()) throw InputError(file, 1, "", "expected a JSON list of match records");
  std::vector<Target> images;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& m = j[i];
    const int scene_id = JsonInt(JsonMember(m, "scene_id", file, ctx), file, ctx + ".scene_id");
    const int im_id = JsonInt(JsonMember(m, "im_id", file, ctx), file, ctx + ".im_id");
    const int gt_id = JsonInt(JsonMember(m, "gt_id", file, ctx), file, ctx + ".gt_id");
    GtInstance g;
    g.obj_id = JsonInt(JsonMember(m, "obj_id", file, ctx), file, ctx + ".obj_id");
    GtInfo info;
    info.visib_fract =
        JsonNumber(JsonMember(m, "gt_visib_fract", file, ctx), file, ctx + ".gt_visib_fract");
    SceneData& sd = d.scenes[scene_id];
    auto& im_gt = sd.gt[im_id];
    if (im_gt.empty()) images.push_back({scene_id, im_id, -1, -1});
    if (gt_id != static_cast<int>(im_gt.size()))
      throw InputError(file, 0, ctx + ".gt_id",
                       fmt::format("gt_id {} of scene {} image {} out of order (expected {})",
                                   gt_id, scene_id, im_id, im_gt.size()));
    if (!d.models_info.count(g.obj_id))
      throw InputError(file, 0, ctx + ".obj_id",
                       fmt::format("object {} is not in {}", g.obj_id, models_info_path.string()));
    im_gt.push_back(g);
    sd.gt_info[im_id].push_back(info);
  }
  if (d.params.obj_ids.empty())  // a dataset outside the table: the models_info objects
    for (const auto& [id, info] : d.models_info) d.params.obj_ids.push_back(id);
  d.targets = OrganizeTargets(images);
  return WithGtObjectTargets(std::move(d));
}

ErrorSet Bop24NormalizedErrors(const ErrorSet& set, const Bop24ErrorSpec& spec,
                               const DatasetData& data) {
  if (spec.absolute_mm && NormalizationOf(set.type) == Normalization::kDiameter) return set;
  return NormalizedErrors(set, data);
}

void CalcPoseDetectionScores(const std::vector<MatchRecord>& matches, const ErrorSet& records,
                             const std::vector<int>& obj_ids, double visib_gt_min,
                             Bop24ThresholdScores* out) {
  using Sig = std::tuple<int, int, int, int>;
  // Records in error-file order, scenes in target order.
  std::vector<const ErrorRecord*> all;
  std::vector<int> scenes = records.scene_order;
  for (const auto& [s, recs] : records.scenes)
    if (std::find(scenes.begin(), scenes.end(), s) == scenes.end()) scenes.push_back(s);
  for (int s : scenes) {
    auto it = records.scenes.find(s);
    if (it == records.scenes.end()) continue;
    for (const ErrorRecord& r : it->second) all.push_back(&r);
  }
  for (int obj_id : obj_ids) {
    std::set<Sig> matched, ignored;
    long num_gts = 0;
    for (const MatchRecord& m : matches) {
      if (m.obj_id != obj_id) continue;
      const Sig sig{m.scene_id, m.im_id, m.obj_id, m.est_id};
      if (m.gt_visib_fract >= visib_gt_min) {
        ++num_gts;
        if (m.est_id != -1) matched.insert(sig);
      } else {
        ignored.insert(sig);  // estimates matched to barely visible GT are dropped
      }
    }
    std::vector<std::pair<const ErrorRecord*, bool>> ests;
    for (const ErrorRecord* r : all) {
      if (r->obj_id != obj_id) continue;
      const Sig sig{r->scene_id, r->im_id, r->obj_id, r->est_id};
      if (ignored.count(sig)) continue;
      ests.emplace_back(r, matched.count(sig) > 0);
    }
    std::stable_sort(ests.begin(), ests.end(),
                     [](const auto& a, const auto& b) { return a.first->score > b.first->score; });
    std::vector<bool> tp;
    tp.reserve(ests.size());
    for (const auto& e : ests) tp.push_back(e.second);
    out->num_targets[obj_id] = num_gts;
    out->ap[obj_id] = CocoAp(tp, num_gts);
  }
}

Bop24ThresholdScores ScoreBop24Threshold(const ErrorSet& normalized, const DatasetData& data,
                                         double threshold, double visib_gt_min) {
  GtValidity valid;  // detection: every GT is valid for matching
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images)
      valid[st.scene_id][it.im_id] =
          std::vector<bool>(data.scenes.at(st.scene_id).gt.at(it.im_id).size(), true);
  Bop24ThresholdScores s;
  s.threshold = threshold;
  s.matches = MatchErrors(normalized, data, valid, {threshold}, 0);
  CalcPoseDetectionScores(s.matches, normalized, data.params.obj_ids, visib_gt_min, &s);
  return s;
}

void AggregateBop24(Bop24TypeScores* t, Bop24Means means) {
  t->obj_map.clear();
  std::vector<double> per_obj;  // objects with N > 0
  std::vector<double> filled;   // kPandas: every object, 0 in place of NaN
  if (!t->per_threshold.empty()) {
    for (const auto& [obj_id, n] : t->per_threshold.front().num_targets) {
      if (n <= 0) {
        filled.push_back(0.0);
        continue;
      }
      std::vector<double> aps;
      for (const Bop24ThresholdScores& s : t->per_threshold) aps.push_back(s.ap.at(obj_id));
      double m;
      if (means == Bop24Means::kNumpy) {
        m = NumpyMean(aps);
      } else {
        double sum = 0.0;  // reduction across columns: element by element
        for (double a : aps) sum += a;
        m = sum / static_cast<double>(aps.size());
      }
      t->obj_map[obj_id] = m;
      per_obj.push_back(m);
      filled.push_back(m);
    }
  }
  if (means == Bop24Means::kNumpy || per_obj.empty()) {
    t->map = NumpyMean(per_obj);  // NaN when empty, as np.mean([]) and pandas
  } else {
    t->map = NumpySum(filled.data(), filled.size()) / static_cast<double>(per_obj.size());
  }
}

std::string Bop24ScoresFileText(const Bop24ThresholdScores& s) {
  Json j = Json::object();
  Json n = Json::object(), ap = Json::object();
  for (const auto& [o, v] : s.num_targets) n[std::to_string(o)] = v;
  for (const auto& [o, v] : s.ap) ap[std::to_string(o)] = v;
  j["num_targets_per_object"] = n;
  j["scores"] = ap;
  return BopJsonText(j);
}

std::string Bop24MapCsvText(const Bop24TypeScores& t, const std::vector<int>& obj_ids) {
  std::string out = ",";
  for (double th : t.spec.thresholds) out += PyFloatRepr(th) + ",";
  out += "mean_ths\n";
  for (int obj_id : obj_ids) {
    out += std::to_string(obj_id);
    auto m = t.obj_map.find(obj_id);
    const bool has = m != t.obj_map.end();
    for (const Bop24ThresholdScores& s : t.per_threshold) {
      auto a = s.ap.find(obj_id);
      out += ",";
      if (has && a != s.ap.end()) out += Repr(a->second);
    }
    out += ",";
    if (has) out += Repr(m->second);
    out += "\n";
  }
  return out;
}

namespace {

// The estimates BOP'24 scores: at most the dataset's cap per image (the best by score).
ResultsData CapResults(const DatasetData& data, const ResultsData& all, const Bop24Options& opt) {
  const int cap =
      opt.max_estimates_per_image.value_or(DefaultMaxEstimatesPerImage(data.params.name));
  if (cap <= 0) throw std::invalid_argument("the per-image estimate cap must be > 0");
  ResultsData capped;
  capped.path = all.path;
  capped.name = all.name;
  capped.estimates = CapEstimatesPerImage(all.estimates, cap);
  for (size_t i = 0; i < capped.estimates.size(); ++i) {
    const Estimate& e = capped.estimates[i];
    capped.groups[{e.scene_id, e.im_id, e.obj_id}].push_back(static_cast<int>(i));
  }
  capped.timing = CheckTimings(capped.estimates, all.path.string());
  return capped;
}

ErrorsOptions Bop24ErrorsOptions(const Bop24Options& opt) {
  ErrorsOptions eo;
  eo.n_top = 0;
  eo.quiet = opt.quiet;
  return eo;
}

}  // namespace

Bop24Summary EvaluateBop24(const DatasetData& data, const ResultsData& all, const Bop24Options& opt,
                           StagedOutput* files, const std::optional<PartSet>& parts) {
  CheckSpecs(opt.errors);
  const ResultsData capped = CapResults(data, all, opt);
  Bop24Summary summary;
  summary.result_name = all.name.result_name;
  summary.result_dir = opt.out_dir / all.name.result_name;
  summary.average_time_per_image = capped.timing.average_per_image;
  std::map<ErrorType, ErrorSet> sets;
  for (ErrorType t : DistinctTypes(opt.errors)) {
    ErrorSet set = parts ? LoadMergedErrors(*parts, ErrorTypeName(t), t, 0, data, capped)
                         : ComputeErrors(data, capped, t, Bop24ErrorsOptions(opt));
    if (files)
      for (const ErrorFolder& f : SplitErrorFolders(set, summary.result_dir))
        files->Add(ErrorFolderFiles(f));
    sets.emplace(t, std::move(set));
  }
  summary.types = ScoreAll(sets, data, opt, summary.result_dir, files);
  if (files) files->Add(summary.result_dir / "scores_bop24.json", BopJsonText(summary.Bop24Json()));
  return summary;
}

Bop24Summary RunBop24(const std::filesystem::path& results_csv, const Bop24Options& opt) {
  CheckSpecs(opt.errors);
  const ResultFileName name = ParseResultFileName(results_csv);
  if (opt.shard && opt.merge_parts) throw std::invalid_argument("--shard: not with a merge");
  DatasetOptions input = opt.input;
  input.load_meshes = !opt.merge_parts;
  DatasetData data =
      WithGtObjectTargets(LoadDatasetData(name.dataset, name.split, name.split_type, input));
  // Validates every row against the dataset; then the per-image cap.
  const ResultsData all = LoadResults(results_csv, data, opt.input.csv);
  StagedOutput files(opt.out_dir);  // moved into place once everything is computed
  if (opt.shard) {                  // the shard's errors as its part
    const ResultsData capped = CapResults(data, all, opt);
    const ShardUnits units = ShardUnitsOf(data.targets, opt.shard->shard);
    data.targets = ShardTargets(data.targets, opt.shard->shard);
    const std::filesystem::path part_dir =
        PartsDir(opt.out_dir, name.result_name) / ShardPartName(opt.shard->shard);
    RefuseLinkedFolders(opt.out_dir, part_dir);
    PartWriter part(&files, part_dir);
    for (ErrorType t : DistinctTypes(opt.errors))
      StagePartErrors(&part, ErrorTypeName(t),
                      ComputeErrors(data, capped, t, Bop24ErrorsOptions(opt)));
    part.AddManifest(*opt.shard, results_csv, units);
    std::filesystem::remove_all(part_dir);  // an earlier try of this shard
    files.Commit();
    Bop24Summary summary;
    summary.result_name = name.result_name;
    summary.result_dir = part_dir;
    summary.average_time_per_image = capped.timing.average_per_image;
    return summary;
  }
  std::optional<PartSet> parts;
  if (opt.merge_parts) {
    parts = LoadPartSet(*opt.merge_parts);
    CheckPartResults(*parts, results_csv, data.targets);
  }
  Bop24Summary summary = EvaluateBop24(data, all, opt, &files, parts);
  files.Commit();
  return summary;
}

Bop24Summary ScoreBop24FromErrors(const std::filesystem::path& result_dir_in,
                                  const Bop24Options& opt) {
  CheckSpecs(opt.errors);
  std::filesystem::path result_dir = result_dir_in;
  if (result_dir.filename().empty()) result_dir = result_dir.parent_path();
  const ResultFileName name = ParseResultFileName(result_dir.filename().string() + ".csv");
  DatasetData data;
  if (opt.gt_from_matches) {
    opt.input.Check();
    const DatasetParams params = GetDatasetParams(name.dataset, name.split, name.split_type,
                                                  opt.input.overrides, opt.input.datasets_path);
    const BopPaths paths(opt.input.datasets_path, params);
    data = ScoringDataFromMatchesFile(*opt.gt_from_matches, name.dataset, name.split,
                                      name.split_type, paths.ModelsInfo(), opt.input.overrides);
    data.datasets_path = opt.input.datasets_path;
  } else {
    DatasetOptions input = opt.input;
    input.load_meshes = false;
    data = WithGtObjectTargets(LoadDatasetData(name.dataset, name.split, name.split_type, input));
  }
  std::map<ErrorType, ErrorSet> sets;
  for (ErrorType t : DistinctTypes(opt.errors))
    sets.emplace(t, LoadErrorDir(result_dir / ErrorSignature(t, 0), t, 0, data));

  Bop24Summary summary;
  summary.result_name = name.result_name;
  summary.result_dir = opt.scores_dir.value_or(result_dir);
  if (opt.average_time_per_image) {
    summary.average_time_per_image = *opt.average_time_per_image;
  } else if (opt.times_csv) {
    const int cap = opt.max_estimates_per_image.value_or(DefaultMaxEstimatesPerImage(name.dataset));
    summary.average_time_per_image =
        CheckTimings(CapEstimatesPerImage(LoadResultsCsv(*opt.times_csv, opt.input.csv), cap),
                     opt.times_csv->string())
            .average_per_image;
  }
  StagedOutput files(summary.result_dir);
  summary.types = ScoreAll(sets, data, opt, summary.result_dir, &files);
  files.Add(summary.result_dir / "scores_bop24.json", BopJsonText(summary.Bop24Json()));
  files.Commit();
  return summary;
}

}  // namespace bopeval

#include "eval/paper_metrics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "core/input_error.h"
#include "core/numeric.h"
#include "eval/error_records.h"
#include "eval/errors_stage.h"
#include "eval/scores_stage.h"
#include "metrics/pose_error.h"

namespace bopeval {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The three metrics, in output order.
enum Metric { kMetricAdd = 0, kMetricAdds = 1, kMetricAddS = 2 };
const char* const kMetricNames[3] = {"add", "adds", "add_s"};

// Raw errors of one (estimate, GT) pair.
struct PairErrors {
  int gt_id = 0;
  double visib_fract = 0;
  double add = 0, adi = 0;
  bool far = false;  // bop_toolkit's precheck: ||t_e - t_g|| >= d
};
struct EstErrors {
  int scene_id = 0, im_id = 0, obj_id = 0, est_id = 0;
  double score = 0;
  std::vector<PairErrors> pairs;
};

// Per target the top inst_count estimates (stable by score), in bop_toolkit's
// processing order: the errors stage's add and adi (ComputePaperErrorSets) against
// every GT of the object, without the precheck (the flag records it).
std::vector<EstErrors> RawErrors(const DatasetData& data, const ResultsData& results,
                                 const PaperErrorSets& sets) {
  const ErrorSet& add = sets.add;
  const ErrorSet& adi = sets.adi;
  std::vector<EstErrors> out;
  for (int scene_id : add.scene_order) {
    const SceneErrors& add_recs = add.scenes.at(scene_id);
    const SceneErrors& adi_recs = adi.scenes.at(scene_id);
    for (size_t k = 0; k < add_recs.size(); ++k) {
      const ErrorRecord& ra = add_recs[k];
      const ErrorRecord& ri = adi_recs[k];
      const Estimate& est =
          results.estimates[results.groups.at({ra.scene_id, ra.im_id, ra.obj_id}).at(ra.est_id)];
      const auto& im_gt = data.scenes.at(ra.scene_id).gt.at(ra.im_id);
      const double diameter = data.models_info.at(ra.obj_id).diameter;
      EstErrors e;
      e.scene_id = ra.scene_id;
      e.im_id = ra.im_id;
      e.obj_id = ra.obj_id;
      e.est_id = ra.est_id;
      e.score = ra.score;
      for (size_t g = 0; g < ra.errors.size(); ++g) {
        PairErrors p;
        p.gt_id = ra.errors[g].gt_id;
        p.visib_fract = ra.errors[g].visib_fract;
        p.add = ra.errors[g].values.front();
        p.adi = ri.errors[g].values.front();
        p.far = CentersFarApart(est.cam_from_model.t, im_gt[p.gt_id].cam_from_model.t, diameter);
        e.pairs.push_back(p);
      }
      out.push_back(std::move(e));
    }
  }
  return out;
}

// An ErrorSet of one metric: value = scale(raw) (+inf where the precheck
// fires if `precheck`).
template <typename Scale>
ErrorSet MakeSet(const std::vector<EstErrors>& raw, const DatasetData& data, Metric metric,
                 const std::vector<int>& sym, bool precheck, Scale scale) {
  ErrorSet set;
  set.type = ErrorType::kAd;
  set.n_top = -1;
  for (const SceneTargets& st : data.targets) {
    set.scene_order.push_back(st.scene_id);
    set.scenes[st.scene_id];
  }
  for (const EstErrors& e : raw) {
    ErrorRecord r;
    r.scene_id = e.scene_id;
    r.im_id = e.im_id;
    r.obj_id = e.obj_id;
    r.est_id = e.est_id;
    r.score = e.score;
    const bool is_sym = std::find(sym.begin(), sym.end(), e.obj_id) != sym.end();
    const bool use_adi = metric == kMetricAdds || (metric == kMetricAddS && is_sym);
    for (const PairErrors& p : e.pairs) {
      GtError g;
      g.gt_id = p.gt_id;
      g.visib_fract = p.visib_fract;
      const double v = (precheck && p.far) ? kInf : (use_adi ? p.adi : p.add);
      g.values = {scale(e.obj_id, v)};
      r.errors.push_back(std::move(g));
    }
    set.scenes[e.scene_id].push_back(std::move(r));
  }
  return set;
}

void CheckTargets(const DatasetData& data, const PaperOptions& opt) {
  const std::string file = data.paths().Targets(opt.input.targets_filename).string();
  for (const SceneTargets& st : data.targets) {
    for (const ImageTargets& it : st.images) {
      if (it.objects.empty())
        throw InputError(file, 0, "obj_id",
                         fmt::format("target scene {} image {} has no obj_id/inst_count (the "
                                     "paper metrics need per-object targets)",
                                     st.scene_id, it.im_id));
      for (const Target& t : it.objects)
        if (t.inst_count < 0)
          throw InputError(file, 0, "inst_count",
                           fmt::format("target scene {} image {} object {} has no inst_count",
                                       st.scene_id, it.im_id, t.obj_id));
    }
  }
}

Json ScoresRow(const PaperScores& s) {
  Json j = Json::object();
  j["n_instances"] = s.n_instances;
  j["recall_add"] = s.recall_add;
  j["recall_adds"] = s.recall_adds;
  j["recall_add_s"] = s.recall_add_s;
  j["auc_add"] = s.auc_add;
  j["auc_adds"] = s.auc_adds;
  j["auc_add_s"] = s.auc_add_s;
  if (!s.auc_no_finite_errors.empty()) j["auc_no_finite_errors"] = s.auc_no_finite_errors;
  return j;
}

// Pooled and per-object recall of matches (valid GT records; n_top = -1, so
// the targets are the valid records, as calc_localization_scores counts them).
double PooledRecall(const std::vector<MatchRecord>& matches, std::map<int, double>* per_obj) {
  std::map<int, std::pair<long, long>> counts;  // obj -> (tp, targets)
  long tp = 0, n = 0;
  for (const MatchRecord& m : matches) {
    if (!m.valid) continue;
    auto& c = counts[m.obj_id];
    ++c.second;
    ++n;
    if (m.est_id != -1) {
      ++c.first;
      ++tp;
    }
  }
  per_obj->clear();
  for (const auto& [obj_id, c] : counts)
    (*per_obj)[obj_id] = static_cast<double>(c.first) / static_cast<double>(c.second);
  return n == 0 ? 0.0 : static_cast<double>(tp) / static_cast<double>(n);
}

double& RecallOf(PaperScores& s, int m) {
  return m == kMetricAdd ? s.recall_add : m == kMetricAdds ? s.recall_adds : s.recall_add_s;
}
double& AucOf(PaperScores& s, int m) {
  return m == kMetricAdd ? s.auc_add : m == kMetricAdds ? s.auc_adds : s.auc_add_s;
}

}  // namespace

std::string SymConventionName(SymConvention c) {
  return c == SymConvention::kAuto ? "auto" : c == SymConvention::kPaper ? "paper" : "bop";
}
std::string AucVariantName(AucVariant v) { return v == AucVariant::kVocap ? "vocap" : "gdrnpp"; }

SymConvention ParseSymConvention(const std::string& s) {
  if (s == "auto") return SymConvention::kAuto;
  if (s == "paper") return SymConvention::kPaper;
  if (s == "bop") return SymConvention::kBop;
  throw std::invalid_argument(
      fmt::format("unknown symmetry convention '{}' (auto, paper, bop)", s));
}

AucVariant ParseAucVariant(const std::string& s) {
  if (s == "vocap") return AucVariant::kVocap;
  if (s == "gdrnpp") return AucVariant::kGdrnpp;
  throw std::invalid_argument(fmt::format("unknown AUC variant '{}' (vocap, gdrnpp)", s));
}

std::optional<std::vector<int>> PaperSymmetricObjIds(const std::string& dataset) {
  if (dataset == "ycbv") return std::vector<int>{13, 16, 19, 20, 21};
  if (dataset == "lm" || dataset == "lmo") return std::vector<int>{10, 11};
  return std::nullopt;
}

VocapResult VocapAuc(const std::vector<double>& errors_m, double max_m) {
  VocapResult r;
  std::vector<double> d = errors_m;
  for (double& v : d)
    if (!(v <= max_m)) v = kInf;  // > max, +inf and NaN: not found within max
  std::sort(d.begin(), d.end());
  r.n = static_cast<long>(d.size());
  std::vector<double> x{0.0}, y{0.0};
  for (size_t k = 0; k < d.size(); ++k) {
    if (!std::isfinite(d[k])) break;
    x.push_back(d[k]);
    y.push_back(static_cast<double>(k + 1) / static_cast<double>(d.size()));
  }
  r.m = static_cast<long>(x.size()) - 1;
  if (r.m == 0) {
    r.no_finite_errors = true;
    return r;
  }
  x.push_back(max_m);
  y.push_back(y.back());
  for (size_t i = 1; i < y.size(); ++i) y[i] = std::max(y[i], y[i - 1]);
  std::vector<double> terms;
  for (size_t i = 1; i < x.size(); ++i)
    if (x[i] != x[i - 1]) terms.push_back((x[i] - x[i - 1]) * y[i]);
  r.auc = NumpySum(terms.data(), terms.size()) * (1.0 / max_m);
  return r;
}

std::string PaperOptions::OutputFileName() const {
  std::string s = "scores_paper";
  if (auc == AucVariant::kGdrnpp) s += "_gdrnpp";
  if (symmetric_obj_ids)
    s += "_customsym";
  else if (sym_convention == SymConvention::kBop)
    s += "_bopsym";
  return s + ".json";
}

std::vector<int> ResolveSymmetricObjIds(const DatasetParams& params, const PaperOptions& opt) {
  if (opt.symmetric_obj_ids) return *opt.symmetric_obj_ids;
  if (opt.sym_convention == SymConvention::kBop) return params.symmetric_obj_ids;
  auto p = PaperSymmetricObjIds(params.name);
  if (!p && opt.sym_convention == SymConvention::kAuto) return params.symmetric_obj_ids;
  if (!p)
    throw std::invalid_argument(fmt::format(
        "no papers' symmetric-object convention is known for dataset '{}' (known: ycbv, lm, "
        "lmo); use --sym-convention bop or --sym-obj-ids",
        params.name));
  return *p;
}

PaperErrorSets ComputePaperErrorSets(const DatasetData& data, const ResultsData& results,
                                     bool quiet) {
  ErrorsOptions eo;
  eo.n_top = -1;
  eo.precheck = false;
  eo.quiet = quiet;
  return {ComputeErrors(data, results, ErrorType::kAdd, eo),
          ComputeErrors(data, results, ErrorType::kAdi, eo)};
}

PaperSummary ComputePaperMetrics(const DatasetData& data, const ResultsData& results,
                                 const PaperOptions& opt, const PaperErrorSets* sets) {
  CheckTargets(data, opt);
  PaperSummary s;
  s.result_name = results.name.result_name;
  s.dataset = data.params.name;
  s.options = opt;
  s.symmetric_obj_ids = ResolveSymmetricObjIds(data.params, opt);
  const std::vector<EstErrors> raw =
      RawErrors(data, results, sets ? *sets : ComputePaperErrorSets(data, results, opt.quiet));
  ScoresOptions so;
  so.visib_gt_min = opt.visib_gt_min;
  so.n_top = -1;
  const GtValidity valid = ComputeGtValidity(data, so);
  auto diameter = [&](int obj_id) { return data.models_info.at(obj_id).diameter; };

  // Instances (valid GT records) and the objects that have some.
  std::map<int, long> n_per_obj;
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images) {
      const auto& v = valid.at(st.scene_id).at(it.im_id);
      const auto& im_gt = data.scenes.at(st.scene_id).gt.at(it.im_id);
      for (size_t g = 0; g < v.size(); ++g)
        if (v[g]) ++n_per_obj[im_gt[g].obj_id];
    }
  for (const auto& [obj_id, n] : n_per_obj) s.objects[obj_id].n_instances = n;
  s.all_instances.n_instances = 0;
  for (const auto& [obj_id, n] : n_per_obj) s.all_instances.n_instances += n;

  // Recall at recall_fraction · d: bop_toolkit's errors, normalisation, matching.
  for (int m = 0; m < 3; ++m) {
    const ErrorSet set = MakeSet(raw, data, static_cast<Metric>(m), s.symmetric_obj_ids, true,
                                 [&](int obj_id, double v) { return v / diameter(obj_id); });
    const auto matches = MatchErrors(set, data, valid, {opt.recall_fraction}, -1);
    std::map<int, double> per_obj;
    RecallOf(s.all_instances, m) = PooledRecall(matches, &per_obj);
    for (auto& [obj_id, row] : s.objects) RecallOf(row, m) = per_obj.at(obj_id);
  }

  // VOCap per-instance errors (metres), from the matching at <= max.
  std::map<std::tuple<int, int, int>, PaperInstance> inst;  // (scene, im, gt_id)
  std::vector<std::map<int, std::vector<double>>> vocap_errors(3);
  for (int m = 0; m < 3; ++m) {
    const ErrorSet set = MakeSet(raw, data, static_cast<Metric>(m), s.symmetric_obj_ids, false,
                                 [](int, double v) { return v / 1000.0; });
    const auto matches = MatchErrors(set, data, valid, {std::nextafter(opt.vocap_max_m, kInf)}, -1);
    for (const MatchRecord& r : matches) {
      if (!r.valid) continue;
      const double e_m = r.est_id == -1 ? kInf : r.error.at(0);
      vocap_errors[m][r.obj_id].push_back(e_m);
      PaperInstance& pi = inst[{r.scene_id, r.im_id, r.gt_id}];
      pi.scene_id = r.scene_id;
      pi.im_id = r.im_id;
      pi.obj_id = r.obj_id;
      pi.gt_id = r.gt_id;
      (m == kMetricAdd    ? pi.est_id_add
       : m == kMetricAdds ? pi.est_id_adds
                          : pi.est_id_add_s) = r.est_id;
    }
  }
  // Keep the target order (scene, image, gt_id) for the instance list.
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images) {
      const auto& v = valid.at(st.scene_id).at(it.im_id);
      for (size_t g = 0; g < v.size(); ++g) {
        auto f = inst.find({st.scene_id, it.im_id, static_cast<int>(g)});
        if (f != inst.end()) s.instances.push_back(f->second);
      }
    }
  // The per-instance errors in mm: the raw error of the assigned estimate.
  {
    std::map<std::tuple<int, int, int, int>, const EstErrors*> by_est;
    for (const EstErrors& e : raw) by_est[{e.scene_id, e.im_id, e.obj_id, e.est_id}] = &e;
    for (PaperInstance& pi : s.instances) {
      auto exact = [&](int est_id, Metric m) {
        if (est_id < 0) return kInf;
        const EstErrors* e = by_est.at({pi.scene_id, pi.im_id, pi.obj_id, est_id});
        for (const PairErrors& p : e->pairs) {
          if (p.gt_id != pi.gt_id) continue;
          const bool is_sym = std::find(s.symmetric_obj_ids.begin(), s.symmetric_obj_ids.end(),
                                        pi.obj_id) != s.symmetric_obj_ids.end();
          const bool use_adi = m == kMetricAdds || (m == kMetricAddS && is_sym);
          return use_adi ? p.adi : p.add;
        }
        return kInf;
      };
      pi.add = exact(pi.est_id_add, kMetricAdd);
      pi.adds = exact(pi.est_id_adds, kMetricAdds);
      pi.add_s = exact(pi.est_id_add_s, kMetricAddS);
    }
  }

  if (opt.auc == AucVariant::kVocap) {
    for (int m = 0; m < 3; ++m) {
      std::vector<double> pooled;
      for (auto& [obj_id, row] : s.objects) {
        const std::vector<double>& errs = vocap_errors[m][obj_id];
        pooled.insert(pooled.end(), errs.begin(), errs.end());
        const VocapResult v = VocapAuc(errs, opt.vocap_max_m);
        AucOf(row, m) = v.auc;
        if (v.no_finite_errors) row.auc_no_finite_errors.push_back(kMetricNames[m]);
      }
      const VocapResult v = VocapAuc(pooled, opt.vocap_max_m);
      AucOf(s.all_instances, m) = v.auc;
      if (v.no_finite_errors) s.all_instances.auc_no_finite_errors.push_back(kMetricNames[m]);
    }
  } else {
    if (opt.gdrnpp_thresholds_cm.empty())
      throw std::invalid_argument("the GDRNPP AUC needs at least one threshold");
    for (int m = 0; m < 3; ++m) {
      const ErrorSet set = MakeSet(raw, data, static_cast<Metric>(m), s.symmetric_obj_ids, true,
                                   [](int, double v) { return v / 10.0; });
      std::vector<double> pooled;
      std::map<int, std::vector<double>> per_obj;
      for (double th : opt.gdrnpp_thresholds_cm) {
        const auto matches = MatchErrors(set, data, valid, {th}, -1);
        std::map<int, double> rec;
        pooled.push_back(PooledRecall(matches, &rec));
        for (const auto& [obj_id, row] : s.objects) per_obj[obj_id].push_back(rec.at(obj_id));
      }
      AucOf(s.all_instances, m) = NumpyMean(pooled);
      for (auto& [obj_id, row] : s.objects) AucOf(row, m) = NumpyMean(per_obj[obj_id]);
    }
  }

  // Means over the objects (ascending id).
  s.mean_over_objects.n_instances = s.all_instances.n_instances;
  for (int m = 0; m < 3; ++m) {
    std::vector<double> rec, auc;
    for (auto& [obj_id, row] : s.objects) {
      rec.push_back(RecallOf(row, m));
      auc.push_back(AucOf(row, m));
    }
    RecallOf(s.mean_over_objects, m) = NumpyMean(rec);
    AucOf(s.mean_over_objects, m) = NumpyMean(auc);
  }
  return s;
}

Json PaperSummary::ToJson() const {
  Json j = Json::object();
  Json set = Json::object();
  set["dataset"] = dataset;
  set["targets_filename"] = options.input.targets_filename;
  set["sym_convention"] =
      options.symmetric_obj_ids ? std::string("custom") : SymConventionName(options.sym_convention);
  set["symmetric_obj_ids"] = symmetric_obj_ids;
  set["auc"] = AucVariantName(options.auc);
  if (options.auc == AucVariant::kVocap)
    set["auc_max_m"] = options.vocap_max_m;
  else
    set["auc_thresholds_cm"] = options.gdrnpp_thresholds_cm;
  set["recall_threshold_diameter_fraction"] = options.recall_fraction;
  set["visib_gt_min"] = options.visib_gt_min;
  set["per_instance_error"] =
      "per target the top inst_count estimates by score; bop_toolkit's greedy matching at the "
      "metric's loosest threshold assigns them to GT instances; unassigned instances: +inf";
  set["values"] = "fractions in [0, 1]";
  j["settings"] = set;
  Json objs = Json::object();
  for (const auto& [obj_id, row] : objects) objs[std::to_string(obj_id)] = ScoresRow(row);
  j["objects"] = objs;
  j["mean_over_objects"] = ScoresRow(mean_over_objects);
  j["all_instances"] = ScoresRow(all_instances);
  Json table = Json::object();
  table["columns"] = {"obj_id", "auc_adds", "auc_add_s", "recall_add_s"};
  Json rows = Json::array();
  for (const auto& [obj_id, row] : objects)
    rows.push_back({obj_id, row.auc_adds, row.auc_add_s, row.recall_add_s});
  rows.push_back({"mean", mean_over_objects.auc_adds, mean_over_objects.auc_add_s,
                  mean_over_objects.recall_add_s});
  rows.push_back(
      {"all", all_instances.auc_adds, all_instances.auc_add_s, all_instances.recall_add_s});
  table["rows"] = rows;
  j["table"] = table;
  if (options.write_instances) {
    Json list = Json::array();
    for (const PaperInstance& pi : instances) {
      Json e = Json::object();
      e["scene_id"] = pi.scene_id;
      e["im_id"] = pi.im_id;
      e["obj_id"] = pi.obj_id;
      e["gt_id"] = pi.gt_id;
      e["add_mm"] = pi.add;
      e["adds_mm"] = pi.adds;
      e["add_s_mm"] = pi.add_s;
      e["est_id_add"] = pi.est_id_add;
      e["est_id_adds"] = pi.est_id_adds;
      e["est_id_add_s"] = pi.est_id_add_s;
      list.push_back(e);
    }
    j["instances"] = list;
  }
  return j;
}

PaperSummary RunPaperMetrics(const std::filesystem::path& results_csv, const PaperOptions& opt) {
  const ResultFileName name = ParseResultFileName(results_csv);
  if (opt.shard && opt.merge_parts) throw std::invalid_argument("--shard: not with a merge");
  DatasetOptions input = opt.input;
  input.load_meshes = !opt.merge_parts;
  DatasetData data = LoadDatasetData(name.dataset, name.split, name.split_type, input);
  ResolveSymmetricObjIds(data.params, opt);  // fail before the errors
  const ResultsData results = LoadResults(results_csv, data, opt.input.csv);
  CheckTargets(data, opt);
  if (opt.shard) {  // the shard's raw errors as its part
    const ShardUnits units = ShardUnitsOf(data.targets, opt.shard->shard);
    data.targets = ShardTargets(data.targets, opt.shard->shard);
    const std::filesystem::path part_dir =
        PartsDir(opt.out_dir, name.result_name) / ShardPartName(opt.shard->shard);
    RefuseLinkedFolders(opt.out_dir, part_dir);
    const PaperErrorSets sets = ComputePaperErrorSets(data, results, opt.quiet);
    StagedOutput files(opt.out_dir);
    PartWriter part(&files, part_dir);
    StagePartErrors(&part, "add", sets.add);
    StagePartErrors(&part, "adi", sets.adi);
    part.AddManifest(*opt.shard, results_csv, units);
    std::filesystem::remove_all(part_dir);  // an earlier try of this shard
    files.Commit();
    PaperSummary s;
    s.result_name = name.result_name;
    s.dataset = data.params.name;
    s.options = opt;
    s.output_path = part_dir;
    return s;
  }
  std::optional<PaperErrorSets> merged;
  if (opt.merge_parts) {
    const PartSet parts = LoadPartSet(*opt.merge_parts);
    CheckPartResults(parts, results_csv, data.targets);
    merged = PaperErrorSets{LoadMergedErrors(parts, "add", ErrorType::kAdd, -1, data, results),
                            LoadMergedErrors(parts, "adi", ErrorType::kAdi, -1, data, results)};
  }
  PaperSummary s = ComputePaperMetrics(data, results, opt, merged ? &*merged : nullptr);
  s.output_path = opt.out_dir / name.result_name / opt.OutputFileName();
  RefuseLinkedFolders(opt.out_dir, s.output_path);
  WriteFileAtomic(s.output_path, BopJsonText(s.ToJson()));
  return s;
}

}  // namespace bopeval

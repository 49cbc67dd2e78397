#include "eval/scores_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "core/input_error.h"
#include "core/numeric.h"

namespace bopeval {

GtValidity ComputeGtValidity(const DatasetData& data, const ScoresOptions& opt) {
  GtValidity out;
  for (const SceneTargets& st : data.targets) {
    const SceneData& sd = data.scenes.at(st.scene_id);
    for (const ImageTargets& it : st.images) {
      const auto& im_gt = sd.gt.at(it.im_id);
      const auto& im_info = sd.gt_info.at(it.im_id);
      std::vector<bool> valid(im_gt.size(), false);
      if (opt.visib_gt_min >= 0) {
        for (size_t g = 0; g < im_gt.size(); ++g) {
          bool is_target = false;
          for (const Target& t : it.objects) is_target |= t.obj_id == im_gt[g].obj_id;
          valid[g] = is_target && im_info[g].visib_fract >= opt.visib_gt_min;
        }
      } else {
        std::vector<int> order(im_gt.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          return im_info[a].visib_fract > im_info[b].visib_fract;
        });
        std::map<int, int> to_add;
        for (const Target& t : it.objects) to_add[t.obj_id] = t.inst_count;
        for (int g : order) {
          auto f = to_add.find(im_gt[g].obj_id);
          if (f != to_add.end() && f->second > 0) {
            valid[g] = true;
            --f->second;
          }
        }
      }
      out[st.scene_id][it.im_id] = std::move(valid);
    }
  }
  return out;
}

double NormalizedError(ErrorType type, double value, int obj_id,
                       const std::map<int, ModelInfo>& models_info, double mspd_factor,
                       const std::string& file) {
  switch (NormalizationOf(type)) {
    case Normalization::kDiameter: {
      auto it = models_info.find(obj_id);
      if (it == models_info.end())
        throw InputError(file, 0, "obj_id",
                         fmt::format("object {} is not in models_info.json", obj_id));
      return value / it->second.diameter;
    }
    case Normalization::kImageWidth:
      return mspd_factor * value;
    case Normalization::kNone:
      break;
  }
  return value;
}

ErrorSet NormalizedErrors(const ErrorSet& set, const DatasetData& data) {
  ErrorSet out = set;
  if (NormalizationOf(set.type) == Normalization::kNone) return out;
  for (auto& [scene_id, recs] : out.scenes) {
    const double factor = data.params.MspdFactor(scene_id);  // the scene's eval sensor
    const std::string file = fmt::format("errors_{:06d}.json", scene_id);
    for (ErrorRecord& r : recs)
      for (GtError& g : r.errors)
        for (double& v : g.values)
          v = NormalizedError(set.type, v, r.obj_id, data.models_info, factor, file);
  }
  return out;
}

std::vector<MatchRecord> MatchErrors(const ErrorSet& normalized, const DatasetData& data,
                                     const GtValidity& valid, const std::vector<double>& ths,
                                     int n_top) {
  std::vector<MatchRecord> all;
  for (const SceneTargets& st : data.targets) {
    const SceneData& sd = data.scenes.at(st.scene_id);
    // Records of this scene grouped by (im, obj) in file order.
    std::map<std::pair<int, int>, std::vector<const ErrorRecord*>> org;
    auto sit = normalized.scenes.find(st.scene_id);
    if (sit != normalized.scenes.end())
      for (const ErrorRecord& r : sit->second) org[{r.im_id, r.obj_id}].push_back(&r);
    for (const ImageTargets& it : st.images) {
      const auto& im_gt = sd.gt.at(it.im_id);
      const auto& im_info = sd.gt_info.at(it.im_id);
      const auto& im_valid = valid.at(st.scene_id).at(it.im_id);
      std::vector<MatchRecord> im_matches(im_gt.size());
      for (size_t g = 0; g < im_gt.size(); ++g) {
        MatchRecord& m = im_matches[g];
        m.scene_id = st.scene_id;
        m.im_id = it.im_id;
        m.obj_id = im_gt[g].obj_id;
        m.gt_id = static_cast<int>(g);
        m.valid = im_valid[g];
        m.gt_visib_fract = im_info[g].visib_fract;
      }
      std::set<int> obj_ids;
      for (const GtInstance& g : im_gt) obj_ids.insert(g.obj_id);
      for (int obj_id : obj_ids) {
        auto f = org.find({it.im_id, obj_id});
        if (f == org.end()) continue;
        std::vector<const ErrorRecord*> sorted = f->second;
        std::stable_sort(
            sorted.begin(), sorted.end(),
            [](const ErrorRecord* a, const ErrorRecord* b) { return a->score > b->score; });
        if (n_top > 0 && static_cast<int>(sorted.size()) > n_top) sorted.resize(n_top);
        std::vector<int> matched;
        for (const ErrorRecord* e : sorted) {
          int best_gt = -1;
          std::vector<double> best = ths;
          for (const GtError& ge : e->errors) {
            const bool is_valid =
                ge.gt_id >= 0 && ge.gt_id < static_cast<int>(im_valid.size()) && im_valid[ge.gt_id];
            if (!is_valid) continue;
            if (std::find(matched.begin(), matched.end(), ge.gt_id) != matched.end()) continue;
            if (ge.values.size() < ths.size()) continue;
            bool all_lower = true;
            for (size_t i = 0; i < ths.size(); ++i) all_lower &= ge.values[i] < best[i];
            if (all_lower) {
              best_gt = ge.gt_id;
              best = ge.values;
            }
          }
          if (best_gt >= 0) {
            matched.push_back(best_gt);
            MatchRecord& m = im_matches[best_gt];
            m.est_id = e->est_id;
            m.score = e->score;
            m.error = best;
            m.error_norm.clear();
            for (size_t i = 0; i < ths.size(); ++i) m.error_norm.push_back(best[i] / ths[i]);
          }
        }
      }
      for (MatchRecord& m : im_matches) all.push_back(std::move(m));
    }
  }
  return all;
}

LocalizationScores CalcLocalizationScores(const std::vector<MatchRecord>& matches,
                                          const DatasetData& data, int n_top) {
  LocalizationScores s;
  // insts[obj][scene][im] = number of valid GT.
  std::map<int, std::map<int, std::map<int, long>>> insts;
  for (const MatchRecord& m : matches)
    if (m.valid) insts[m.obj_id][m.scene_id][m.im_id] += 1;
  std::map<int, long> obj_tars, scene_tars, obj_tps, scene_tps;
  for (int o : data.params.obj_ids) obj_tars[o] = obj_tps[o] = 0;
  for (int sc : data.params.scene_ids) scene_tars[sc] = scene_tps[sc] = 0;
  for (const auto& [obj, per_scene] : insts) {
    for (const auto& [scene, per_im] : per_scene) {
      long count = 0;
      for (const auto& [im, n] : per_im) count += n_top > 0 ? std::min<long>(n_top, n) : n;
      s.targets_count += count;
      obj_tars[obj] += count;
      scene_tars[scene] += count;
    }
  }
  for (const MatchRecord& m : matches) {
    if (m.valid && m.est_id != -1) {
      ++s.tp_count;
      ++obj_tps[m.obj_id];
      ++scene_tps[m.scene_id];
    }
  }
  auto recall = [](long tp, long t) {
    return t == 0 ? 0.0 : static_cast<double>(tp) / static_cast<double>(t);
  };
  s.recall = recall(s.tp_count, s.targets_count);
  std::vector<double> ov, sv;
  for (int o : data.params.obj_ids) {
    s.obj_recalls[o] = recall(obj_tps[o], obj_tars[o]);
    ov.push_back(s.obj_recalls[o]);
  }
  for (int sc : data.params.scene_ids) {
    s.scene_recalls[sc] = recall(scene_tps[sc], scene_tars[sc]);
    sv.push_back(s.scene_recalls[sc]);
  }
  s.mean_obj_recall = NumpyMean(ov);
  s.mean_scene_recall = NumpyMean(sv);
  s.gt_count = static_cast<long>(matches.size());
  return s;
}

std::string MatchesFileText(const std::vector<MatchRecord>& matches) {
  return BopJsonListText(matches.size(), 240, [&](size_t i) {
    const MatchRecord& m = matches[i];
    Json e = Json::object();
    if (m.est_id == -1) {
      e["error"] = -1;
      e["error_norm"] = -1;
      e["score"] = -1;
    } else {
      e["error"] = m.error;
      e["error_norm"] = m.error_norm;
      e["score"] = m.score;
    }
    e["est_id"] = m.est_id;
    e["gt_id"] = m.gt_id;
    e["gt_visib_fract"] = m.gt_visib_fract;
    e["im_id"] = m.im_id;
    e["obj_id"] = m.obj_id;
    e["scene_id"] = m.scene_id;
    e["valid"] = m.valid;
    return PyDumps(e);
  });
}

Json ScoresJson(const LocalizationScores& s) {
  Json j = Json::object();
  j["gt_count"] = s.gt_count;
  j["mean_obj_recall"] = s.mean_obj_recall;
  j["mean_scene_recall"] = s.mean_scene_recall;
  Json o = Json::object(), sc = Json::object();
  for (const auto& [k, v] : s.obj_recalls) o[std::to_string(k)] = v;
  for (const auto& [k, v] : s.scene_recalls) sc[std::to_string(k)] = v;
  j["obj_recalls"] = o;
  j["recall"] = s.recall;
  j["scene_recalls"] = sc;
  j["targets_count"] = s.targets_count;
  j["tp_count"] = s.tp_count;
  return j;
}

std::string ScoresFileText(const LocalizationScores& s) { return BopJsonText(ScoresJson(s)); }

ErrorSet LoadErrorDir(const std::filesystem::path& dir, ErrorType type, int n_top,
                      const DatasetData& data) {
  ErrorSet set;
  set.type = type;
  set.n_top = n_top;
  for (const SceneTargets& st : data.targets) {
    set.scene_order.push_back(st.scene_id);
    set.scenes[st.scene_id] = LoadErrorFile(dir / fmt::format("errors_{:06d}.json", st.scene_id));
  }
  return set;
}

}  // namespace bopeval

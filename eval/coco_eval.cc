#include "eval/coco_eval.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

#include "core/input_error.h"
#include "core/numeric.h"
#include "dataset/bop_dataset.h"
#include "dataset/dataset_params.h"
#include "dataset/json_io.h"
#include "dataset/targets.h"

namespace bopeval {

const std::array<const char*, 12> kCocoStatNames = {
    "AP",  "AP50", "AP75",  "AP_small", "AP_medium", "AP_large",
    "AR1", "AR10", "AR100", "AR_small", "AR_medium", "AR_large"};

double CocoBboxIou(const std::array<double, 4>& D, const std::array<double, 4>& G, bool crowd) {
  const double ga = G[2] * G[3], da = D[2] * D[3];
  const double w = std::fmin(D[2] + D[0], G[2] + G[0]) - std::fmax(D[0], G[0]);
  if (w <= 0) return 0.0;
  const double h = std::fmin(D[3] + D[1], G[3] + G[1]) - std::fmax(D[1], G[1]);
  if (h <= 0) return 0.0;
  const double i = w * h;
  const double u = crowd ? da : da + ga - i;
  return i / u;
}

double CocoRleIou(const CocoRle& dt, const CocoRle& gt, bool crowd) {
  // maskApi.c rleIou: the boxes first (no overlap: 0), then the runs.
  if (CocoBboxIou(RleToBbox(dt), RleToBbox(gt), crowd) <= 0) return 0.0;
  if (dt.height != gt.height || dt.width != gt.width) return -1.0;
  // Intersection and union by walking both run lists.
  std::uint32_t i = 0, u = 0;
  size_t a = 0, b = 0;
  long ca = dt.counts.empty() ? 0 : dt.counts[0], cb = gt.counts.empty() ? 0 : gt.counts[0];
  bool va = false, vb = false;
  a = b = 1;
  long ct = 1;
  while (ct > 0) {
    const long c = std::min(ca, cb);
    if (va || vb) {
      u += static_cast<std::uint32_t>(c);
      if (va && vb) i += static_cast<std::uint32_t>(c);
    }
    ct = 0;
    ca -= c;
    if (!ca && a < dt.counts.size()) {
      ca = dt.counts[a++];
      va = !va;
    }
    ct += ca;
    cb -= c;
    if (!cb && b < gt.counts.size()) {
      cb = gt.counts[b++];
      vb = !vb;
    }
    ct += cb;
  }
  if (i == 0)
    u = 1;
  else if (crowd)
    u = static_cast<std::uint32_t>(RleArea(dt));
  return static_cast<double>(i) / static_cast<double>(u);
}

namespace {

constexpr int kT = 10, kR = 101, kA = 4, kM = 3;
constexpr int kMaxDets[kM] = {1, 10, 100};
constexpr double kAreaRng[kA][2] = {{0.0, 1e10}, {0.0, 1024.0}, {1024.0, 9216.0}, {9216.0, 1e10}};

// np.linspace(start, stop, num): i * step + start, the last exactly stop.
std::vector<double> Linspace(double start, double stop, int num) {
  std::vector<double> y(num);
  const double step = (stop - start) / (num - 1);
  for (int i = 0; i < num; ++i) y[i] = static_cast<double>(i) * step + start;
  y[num - 1] = stop;
  return y;
}

struct EvalImg {
  bool valid = false;
  std::vector<double> scores;               // D
  std::vector<std::vector<long long>> dtm;  // T x D: matched GT id or 0
  std::vector<std::vector<char>> dtig;      // T x D
  std::vector<char> gtig;                   // G
};

}  // namespace

std::array<double, 12> CocoEvaluate(const CocoEvalInput& in) {
  std::vector<long long> imgs = in.img_ids;
  std::sort(imgs.begin(), imgs.end());
  imgs.erase(std::unique(imgs.begin(), imgs.end()), imgs.end());
  std::vector<int> cats = in.cat_ids;
  std::sort(cats.begin(), cats.end());
  cats.erase(std::unique(cats.begin(), cats.end()), cats.end());
  const size_t I = imgs.size(), K = cats.size();
  std::map<long long, size_t> img_index;
  for (size_t i = 0; i < I; ++i) img_index[imgs[i]] = i;
  std::map<int, size_t> cat_index;
  for (size_t k = 0; k < K; ++k) cat_index[cats[k]] = k;

  // _gts / _dts per (image, category), in annotation / results order.
  std::vector<std::vector<int>> gts(I * K), dts(I * K);
  for (size_t n = 0; n < in.gts.size(); ++n) {
    auto ii = img_index.find(in.gts[n].image_id);
    auto kk = cat_index.find(in.gts[n].category_id);
    if (ii != img_index.end() && kk != cat_index.end())
      gts[ii->second * K + kk->second].push_back(static_cast<int>(n));
  }
  for (size_t n = 0; n < in.dts.size(); ++n) {
    auto ii = img_index.find(in.dts[n].image_id);
    auto kk = cat_index.find(in.dts[n].category_id);
    if (ii != img_index.end() && kk != cat_index.end())
      dts[ii->second * K + kk->second].push_back(static_cast<int>(n));
  }

  const std::vector<double> iou_thrs = Linspace(0.5, 0.95, kT);
  const std::vector<double> rec_thrs = Linspace(0.0, 1.0, kR);

  // evalImgs[(k * A + a) * I + i]
  std::vector<EvalImg> eval_imgs(K * kA * I);
  for (size_t k = 0; k < K; ++k) {
    for (size_t i = 0; i < I; ++i) {
      const std::vector<int>& g = gts[i * K + k];
      std::vector<int> d = dts[i * K + k];
      if (g.empty() && d.empty()) continue;
      std::stable_sort(d.begin(), d.end(),
                       [&](int x, int y) { return in.dts[x].score > in.dts[y].score; });
      if (d.size() > static_cast<size_t>(kMaxDets[kM - 1])) d.resize(kMaxDets[kM - 1]);
      const size_t D = d.size(), G = g.size();
      // ious[dind][gind], GT in annotation order.
      std::vector<std::vector<double>> ious(D, std::vector<double>(G, 0.0));
      for (size_t x = 0; x < D; ++x)
        for (size_t y = 0; y < G; ++y) {
          const CocoEvalDt& dt = in.dts[d[x]];
          const CocoEvalGt& gt = in.gts[g[y]];
          ious[x][y] = in.segm ? CocoRleIou(*dt.segm, *gt.segm, gt.iscrowd)
                               : CocoBboxIou(dt.bbox, gt.bbox, gt.iscrowd);
        }
      for (int a = 0; a < kA; ++a) {
        const double lo = kAreaRng[a][0], hi = kAreaRng[a][1];
        std::vector<char> ignore(G);
        for (size_t y = 0; y < G; ++y) {
          const CocoEvalGt& gt = in.gts[g[y]];
          ignore[y] = gt.ignore || gt.area < lo || gt.area > hi;
        }
        std::vector<size_t> gtind(G);
        std::iota(gtind.begin(), gtind.end(), 0);
        std::stable_sort(gtind.begin(), gtind.end(),
                         [&](size_t x, size_t y) { return ignore[x] < ignore[y]; });
        EvalImg& e = eval_imgs[(k * kA + a) * I + i];
        e.valid = true;
        e.gtig.resize(G);
        std::vector<char> crowd(G);
        for (size_t y = 0; y < G; ++y) {
          e.gtig[y] = ignore[gtind[y]];
          crowd[y] = in.gts[g[gtind[y]]].iscrowd;
        }
        e.scores.resize(D);
        for (size_t x = 0; x < D; ++x) e.scores[x] = in.dts[d[x]].score;
        e.dtm.assign(kT, std::vector<long long>(D, 0));
        e.dtig.assign(kT, std::vector<char>(D, 0));
        if (D > 0 && G > 0) {
          for (int t = 0; t < kT; ++t) {
            std::vector<long long> gtm(G, 0);
            for (size_t x = 0; x < D; ++x) {
              double iou = std::min(iou_thrs[t], 1 - 1e-10);
              long m = -1;
              for (size_t y = 0; y < G; ++y) {
                if (gtm[y] > 0 && !crowd[y]) continue;
                if (m > -1 && e.gtig[m] == 0 && e.gtig[y] == 1) break;
                const double v = ious[x][gtind[y]];
                if (v < iou) continue;
                iou = v;
                m = static_cast<long>(y);
              }
              if (m == -1) continue;
              e.dtig[t][x] = e.gtig[m];
              e.dtm[t][x] = in.gts[g[gtind[m]]].id;
              gtm[m] = in.dts[d[x]].id;
            }
          }
        }
        for (size_t x = 0; x < D; ++x) {
          const double area = in.dts[d[x]].area;
          const bool out = area < lo || area > hi;
          for (int t = 0; t < kT; ++t) e.dtig[t][x] = e.dtig[t][x] || (e.dtm[t][x] == 0 && out);
        }
      }
    }
  }

  // accumulate: precision [T][R][K][A][M], recall [T][K][A][M].
  auto pidx = [&](int t, int r, size_t k, int a, int m) {
    return (((static_cast<size_t>(t) * kR + r) * K + k) * kA + a) * kM + m;
  };
  auto ridx = [&](int t, size_t k, int a, int m) {
    return ((static_cast<size_t>(t) * K + k) * kA + a) * kM + m;
  };
  std::vector<double> precision(static_cast<size_t>(kT) * kR * K * kA * kM, -1.0);
  std::vector<double> recall(static_cast<size_t>(kT) * K * kA * kM, -1.0);
  const double eps = std::nextafter(1.0, 2.0) - 1.0;  // np.spacing(1)
  for (size_t k = 0; k < K; ++k)
    for (int a = 0; a < kA; ++a)
      for (int m = 0; m < kM; ++m) {
        const size_t max_det = kMaxDets[m];
        struct Col {
          double score;
          const EvalImg* e;
          size_t x;
        };
        std::vector<Col> cols;
        long npig = 0;
        bool any = false;
        for (size_t i = 0; i < I; ++i) {
          const EvalImg& e = eval_imgs[(k * kA + a) * I + i];
          if (!e.valid) continue;
          any = true;
          for (size_t x = 0; x < std::min(max_det, e.scores.size()); ++x)
            cols.push_back({e.scores[x], &e, x});
          for (char ig : e.gtig) npig += ig == 0;
        }
        if (!any || npig == 0) continue;
        std::stable_sort(cols.begin(), cols.end(),
                         [](const Col& p, const Col& q) { return p.score > q.score; });
        const size_t nd = cols.size();
        for (int t = 0; t < kT; ++t) {
          std::vector<double> rc(nd), pr(nd);
          double tp = 0, fp = 0;
          for (size_t j = 0; j < nd; ++j) {
            const bool matched = cols[j].e->dtm[t][cols[j].x] != 0;
            const bool ig = cols[j].e->dtig[t][cols[j].x] != 0;
            if (matched && !ig) tp += 1;
            if (!matched && !ig) fp += 1;
            rc[j] = tp / static_cast<double>(npig);
            pr[j] = tp / (fp + tp + eps);
          }
          recall[ridx(t, k, a, m)] = nd ? rc[nd - 1] : 0.0;
          for (size_t j = nd; j-- > 1;)
            if (pr[j] > pr[j - 1]) pr[j - 1] = pr[j];
          for (int r = 0; r < kR; ++r) {
            const size_t pi = std::lower_bound(rc.begin(), rc.end(), rec_thrs[r]) - rc.begin();
            double q = 0.0;
            if (pi < nd)
              q = pr[pi];
            else {
              for (; r < kR; ++r) precision[pidx(t, r, k, a, m)] = 0.0;
              break;
            }
            precision[pidx(t, r, k, a, m)] = q;
          }
        }
      }

  // summarize
  auto summarize = [&](bool ap, int t_only, int a, int m) {
    std::vector<double> v;
    for (int t = 0; t < kT; ++t) {
      if (t_only >= 0 && t != t_only) continue;
      if (ap) {
        for (int r = 0; r < kR; ++r)
          for (size_t k = 0; k < K; ++k) {
            const double s = precision[pidx(t, r, k, a, m)];
            if (s > -1) v.push_back(s);
          }
      } else {
        for (size_t k = 0; k < K; ++k) {
          const double s = recall[ridx(t, k, a, m)];
          if (s > -1) v.push_back(s);
        }
      }
    }
    return v.empty() ? -1.0 : NumpyMean(v);
  };
  auto thr_index = [&](double thr) {
    for (int t = 0; t < kT; ++t)
      if (iou_thrs[t] == thr) return t;
    return kT;  // np.where finds nothing: no entry, -1
  };
  const int t50 = thr_index(.5), t75 = thr_index(.75);
  std::array<double, 12> s{};
  s[0] = summarize(true, -1, 0, 2);
  s[1] = summarize(true, t50, 0, 2);
  s[2] = summarize(true, t75, 0, 2);
  s[3] = summarize(true, -1, 1, 2);
  s[4] = summarize(true, -1, 2, 2);
  s[5] = summarize(true, -1, 3, 2);
  s[6] = summarize(false, -1, 0, 0);
  s[7] = summarize(false, -1, 0, 1);
  s[8] = summarize(false, -1, 0, 2);
  s[9] = summarize(false, -1, 1, 2);
  s[10] = summarize(false, -1, 2, 2);
  s[11] = summarize(false, -1, 3, 2);
  return s;
}

std::string Bop22CocoScores::ScoresFileName(CocoAnnType type, bool modal_bbox) const {
  std::string name = fmt::format("scores_bop22_coco_{}", CocoAnnTypeName(type));
  if (type == CocoAnnType::kBbox && modal_bbox) name += "_modal";
  return name + ".json";
}

std::string Bop22CocoScores::JsonText() const {
  Json j = Json::object();
  for (size_t n = 0; n < stats.size(); ++n) j[kCocoStatNames[n]] = stats[n];
  j["average_time_per_image"] = average_time_per_image;
  return BopJsonText(j);
}

Bop22CocoScores RunBop22Coco(const Bop22CocoOptions& opt) {
  const std::string results_file = opt.results.string();
  const ResultFileName rn = ParseResultFileName(opt.results);
  DatasetOverrides ov;
  ov.im_width = opt.im_width;
  ov.im_height = opt.im_height;
  if (!opt.obj_ids.empty()) ov.obj_ids = opt.obj_ids;
  const std::string split_type = opt.split_type.empty() ? rn.split_type : opt.split_type;
  DatasetParams params;
  try {
    params = GetDatasetParams(rn.dataset, rn.split, split_type, ov, opt.datasets_path);
  } catch (const std::invalid_argument& e) {
    throw InputError(results_file, 0, "", e.what());
  }
  const BopPaths paths(opt.datasets_path, params);
  const bool segm = opt.ann_type == CocoAnnType::kSegm;

  std::vector<CocoResult> results = LoadCocoResults(opt.results, params.obj_ids, opt.ann_type);
  const std::vector<SceneTargets> targets =
      OrganizeTargets(LoadTargets(paths.Targets(opt.targets_filename), false));

  // results_org: the results with the annotation type, per scene in file order.
  std::map<int, std::vector<size_t>> by_scene;
  for (size_t n = 0; n < results.size(); ++n) {
    const CocoResult& r = results[n];
    const bool keep = segm ? (r.has_segm && !r.segm_empty) : (r.has_bbox && !r.bbox.empty());
    if (keep) by_scene[r.scene_id].push_back(n);
  }

  Bop22CocoScores out;
  out.result_name = rn.result_name;
  // The merged dataset (pycoco_utils.merge_coco_annotations / merge_coco_results).
  std::vector<CocoGtCategory> categories;
  std::vector<CocoGtImage> images;
  std::vector<CocoGtAnnotation> anns;
  std::vector<size_t> merged_results;               // indices into results
  std::vector<long long> image_id(results.size());  // image_id after the offsets
  for (size_t n = 0; n < results.size(); ++n) image_id[n] = results[n].image_id;
  std::vector<std::string> ann_source;  // file of each merged annotation
  for (size_t s = 0; s < targets.size(); ++s) {
    const int scene_id = targets[s].scene_id;
    std::set<long long> target_ims;
    std::vector<int> target_list;
    for (const auto& im : targets[s].images) {
      target_ims.insert(im.im_id);
      target_list.push_back(im.im_id);
    }
    std::filesystem::path gt_path =
        paths.SceneDir(scene_id) / (opt.ann_type == CocoAnnType::kBbox && opt.modal_bbox
                                        ? "scene_gt_coco_modal.json"
                                        : "scene_gt_coco.json");
    CocoGt gt;
    if (std::filesystem::exists(gt_path)) {
      gt = LoadCocoGt(gt_path);
    } else {
      gt = ComputeSceneCocoGt(paths.SceneDir(scene_id), target_list, params.obj_ids, params.name,
                              params.im_width, params.im_height,
                              !(opt.ann_type == CocoAnnType::kBbox && opt.modal_bbox));
      ++out.scenes_computed;
    }
    std::vector<CocoGtImage> s_images;
    for (const auto& im : gt.images)
      if (target_ims.count(im.id)) s_images.push_back(im);
    std::vector<CocoGtAnnotation> s_anns;
    for (auto& a : gt.annotations)
      if (target_ims.count(a.image_id)) s_anns.push_back(std::move(a));
    std::vector<size_t> s_results;
    auto it = by_scene.find(scene_id);
    if (it != by_scene.end())
      for (size_t n : it->second)
        if (target_ims.count(results[n].image_id)) s_results.push_back(n);
    if (s == 0) {
      categories = gt.categories;
      images = std::move(s_images);
    } else {
      for (const auto& c : gt.categories)
        if (std::find(categories.begin(), categories.end(), c) == categories.end())
          categories.push_back(c);
      if (images.empty())
        throw InputError(paths.SceneDir(targets[0].scene_id).string(), 0, "",
                         "no GT image of the targets in the first target scene (bop_toolkit's "
                         "merge needs one)");
      long long img_off = std::numeric_limits<long long>::min();
      for (const auto& im : images) img_off = std::max(img_off, im.id);
      ++img_off;
      long long ann_off = 0;
      if (!anns.empty()) {
        ann_off = std::numeric_limits<long long>::min();
        for (const auto& a : anns) ann_off = std::max(ann_off, a.id);
        ++ann_off;
      }
      for (auto& im : s_images) {
        im.id += img_off;
        images.push_back(im);
      }
      for (auto& a : s_anns) {
        a.id += ann_off;
        a.image_id += img_off;
      }
      for (size_t n : s_results) image_id[n] += img_off;
    }
    for (auto& a : s_anns) {
      anns.push_back(std::move(a));
      ann_source.push_back(gt_path.string());
    }
    for (size_t n : s_results) merged_results.push_back(n);
  }

  // Timings (check_consistent_timings on the results, after the merge changed image ids).
  {
    std::map<std::pair<int, long long>, double> seen;
    std::vector<double> times;
    bool available = true;
    for (size_t n = 0; n < results.size(); ++n) {
      const CocoResult& r = results[n];
      if (!r.has_time || r.time < 0) {
        available = false;
        continue;
      }
      auto [it, fresh] = seen.emplace(std::make_pair(r.scene_id, image_id[n]), r.time);
      if (fresh)
        times.push_back(r.time);
      else if (std::abs(it->second - r.time) > 0.001)
        break;  // bop_toolkit returns what it has so far
    }
    out.average_time_per_image = available ? NumpyMean(times) : -1.0;
  }

  std::set<long long> image_ids;
  for (const auto& im : images) image_ids.insert(im.id);
  out.num_images = static_cast<int>(images.size());
  out.num_results = static_cast<int>(merged_results.size());
  if (merged_results.empty()) {  // loadRes on an empty list: IndexError, every score -1
    out.stats.fill(-1.0);
    out.average_time_per_image = -1.0;
    return out;
  }
  for (size_t n : merged_results)
    if (!image_ids.count(image_id[n]))
      throw InputError(results_file, 0, fmt::format("/{}/image_id", results[n].index),
                       fmt::format("scene {} image {} is a target but has no GT image in "
                                   "scene_gt_coco.json",
                                   results[n].scene_id, results[n].image_id));

  CocoEvalInput in;
  in.segm = segm;
  in.img_ids.assign(image_ids.begin(), image_ids.end());
  for (const auto& c : categories) in.cat_ids.push_back(c.id);
  std::set<int> cat_set(in.cat_ids.begin(), in.cat_ids.end());
  for (size_t n = 0; n < anns.size(); ++n) {
    const CocoGtAnnotation& a = anns[n];
    if (!image_ids.count(a.image_id) || !cat_set.count(a.category_id)) continue;
    if (segm && !a.has_segm)
      throw InputError(ann_source[n], 0, "segmentation",
                       a.segm_is_polygon ? "polygon GT masks are not supported (RLE only)"
                                         : "missing (needed for ann_type segm)");
    CocoEvalGt g;
    g.id = a.id;
    g.image_id = a.image_id;
    g.category_id = a.category_id;
    g.iscrowd = a.iscrowd;
    g.ignore = a.ignore;
    g.area = a.area;
    g.bbox = a.bbox;
    g.segm = &a.segm;
    in.gts.push_back(g);
  }
  out.num_gt = static_cast<int>(in.gts.size());
  // loadRes: the first result decides whether the areas are the boxes' (w * h) or the masks'.
  const CocoResult& first = results[merged_results.front()];
  const bool box_area = first.has_bbox && !first.bbox.empty();
  long long id = 0;
  for (size_t n : merged_results) {
    const CocoResult& r = results[n];
    CocoEvalDt d;
    d.id = ++id;
    d.image_id = image_id[n];
    d.category_id = r.category_id;
    d.score = r.score;
    if (box_area) {
      if (!r.has_bbox)
        throw InputError(results_file, 0, fmt::format("/{}/bbox", r.index),
                         "missing while the first result has one (pycocotools' loadRes needs "
                         "it in every result)");
      if (r.bbox.empty()) {  // bb[2] of [] in loadRes: IndexError, every score -1
        out.stats.fill(-1.0);
        out.average_time_per_image = -1.0;
        return out;
      }
      d.area = r.bbox[2] * r.bbox[3];
    } else {
      d.area = static_cast<double>(RleArea(r.segm));
    }
    if (!r.bbox.empty()) d.bbox = {r.bbox[0], r.bbox[1], r.bbox[2], r.bbox[3]};
    d.segm = &r.segm;
    in.dts.push_back(d);
  }
  out.stats = CocoEvaluate(in);
  return out;
}

}  // namespace bopeval

// WriteSynthPredictions and WriteSynthDetections (synth/synth.h): estimates and detections
// derived from the ground truth of a BOP dataset, with seeded, labelled errors.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <stdexcept>

#include "core/input_error.h"
#include "core/pose.h"
#include "dataset/bop_writers.h"
#include "dataset/detections.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "synth/synth.h"
#include "synth/synth_random.h"

namespace bopeval {
namespace fs = std::filesystem;

namespace {

double Round3(double v) { return std::round(v * 1e3) / 1e3; }

void CheckMethodName(const std::string& method) {
  if (method.empty() || method.find_first_of("_./") != std::string::npos)
    throw std::invalid_argument("synth: the method name must be non-empty, without '_', '.', '/'");
}

// The GT-side data of one target image.
struct ImageGt {
  int scene_id = 0;
  int im_id = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<GtInstance> gts;
  std::vector<GtInfo> infos;
};

// The target images of test_targets_bop19.json with their GT, in the targets' order.
std::vector<ImageGt> LoadTargetImages(const fs::path& dataset_dir, const std::string& split) {
  const std::vector<SceneTargets> targets =
      OrganizeTargets(LoadTargets(dataset_dir / "test_targets_bop19.json", true));
  std::vector<ImageGt> images;
  for (const SceneTargets& st : targets) {
    const fs::path scene_dir = dataset_dir / split / fmt::format("{:06d}", st.scene_id);
    const SceneGt gt = LoadSceneGt(scene_dir / "scene_gt.json");
    const SceneGtInfo gt_info = LoadSceneGtInfo(scene_dir / "scene_gt_info.json");
    const SceneCamera camera = LoadSceneCamera(scene_dir / "scene_camera.json");
    for (const ImageTargets& it : st.images) {
      ImageGt im;
      im.scene_id = st.scene_id;
      im.im_id = it.im_id;
      const std::string where = (scene_dir / "scene_gt.json").string();
      auto g = gt.find(it.im_id);
      auto gi = gt_info.find(it.im_id);
      auto c = camera.find(it.im_id);
      if (g == gt.end() || gi == gt_info.end() || c == camera.end())
        throw InputError(where, 0, std::to_string(it.im_id),
                         "target image missing in scene_gt / scene_gt_info / scene_camera");
      if (g->second.size() != gi->second.size())
        throw InputError((scene_dir / "scene_gt_info.json").string(), 0, std::to_string(it.im_id),
                         "not aligned with scene_gt.json");
      im.gts = g->second;
      im.infos = gi->second;
      im.K = c->second.K;
      images.push_back(std::move(im));
    }
  }
  return images;
}

// A rotation by `deg` degrees about a random axis.
Eigen::Matrix3d RandomTurn(SynthRng& rng, double deg) {
  return Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, rng.UnitVector()).toRotationMatrix();
}

// A random non-trivial symmetry of the object: model_from_model_sym.
Pose RandomSymmetry(const ModelInfo& info, SynthRng& rng) {
  const int n_disc = static_cast<int>(info.symmetries_discrete.size());
  Pose model_from_model_sym;
  const bool has_cont = !info.symmetries_continuous.empty();
  // With a continuous symmetry, the discrete part may be the identity; without, it may not.
  const int d = has_cont ? rng.UniformInt(0, n_disc) : rng.UniformInt(1, std::max(1, n_disc));
  if (d > 0 && d <= n_disc) {
    model_from_model_sym.R = info.symmetries_discrete[d - 1].topLeftCorner<3, 3>();
    model_from_model_sym.t = info.symmetries_discrete[d - 1].topRightCorner<3, 1>();
  }
  for (const ContinuousSymmetry& cs : info.symmetries_continuous) {
    const double angle = d == 0 ? rng.Uniform(0.3, 2.0 * std::numbers::pi - 0.3)
                                : rng.Uniform(0.0, 2.0 * std::numbers::pi);
    const Eigen::Matrix3d Rc = Eigen::AngleAxisd(angle, cs.axis.normalized()).toRotationMatrix();
    const Pose continuous{Rc, cs.offset - Rc * cs.offset};
    // bop_toolkit's composition order: continuous after discrete.
    model_from_model_sym = continuous * model_from_model_sym;
  }
  return model_from_model_sym;
}

struct Row {
  Estimate est;
  Json label;
};

class PredictionMaker {
 public:
  PredictionMaker(const SynthPredictionOptions& opt, const std::map<int, ModelInfo>& info)
      : opt_(opt), info_(info) {
    for (const SynthNoiseLevel& l : opt.noise_levels) weights_.push_back(l.weight);
    if (weights_.empty()) throw std::invalid_argument("synth: no noise levels");
  }

  // All rows of one image (before the file-wide shuffle).
  std::vector<Row> Image(const ImageGt& im, std::uint64_t seed, int* misses) {
    SynthRng rng(StreamSeed(seed, kPredictionStream, static_cast<std::uint64_t>(im.scene_id),
                            static_cast<std::uint64_t>(im.im_id)));
    rows_.clear();
    im_ = &im;
    time_ = Round3(rng.Uniform(0.1, 1.5));
    for (size_t k = 0; k < im.gts.size(); ++k) {
      const double visib = im.infos[k].visib_fract;
      if (visib >= kSynthMinVisibFract) {
        if (rng.Bernoulli(opt_.miss_prob)) {
          ++*misses;
          continue;
        }
        const int level = rng.Choose(weights_);
        const double score = std::clamp(rng.Uniform(0.55, 1.0) - 0.06 * level, 0.05, 1.0);
        FromGt(static_cast<int>(k), level, score, 0, true, rng);
        if (rng.Bernoulli(opt_.duplicate_prob)) {
          const int level2 = std::min(level + 1, static_cast<int>(weights_.size()) - 1);
          const double score2 = rng.Bernoulli(0.25) ? std::min(1.0, score + rng.Uniform(0.0, 0.1))
                                                    : score * rng.Uniform(0.5, 0.98);
          FromGt(static_cast<int>(k), level2, score2, 1, false, rng);
        }
      } else if (rng.Bernoulli(opt_.low_visib_estimate_prob)) {
        // Drawn right to left in separate statements (see SynthRng::Vector3dRightToLeft).
        const double low_score = rng.Uniform(0.05, 0.5);
        const int level = rng.Choose(weights_);
        FromGt(static_cast<int>(k), level, low_score, 0, false, rng);
      }
    }
    std::set<int> present;
    for (const GtInstance& g : im.gts) present.insert(g.obj_id);
    if (!im.gts.empty() && rng.Bernoulli(opt_.fp_present_prob)) {
      const int k = rng.UniformInt(0, static_cast<int>(im.gts.size()) - 1);
      FalsePositive(im.gts[k].obj_id, "false_positive_present_object", rng);
    }
    std::vector<int> absent;
    for (const auto& [obj_id, mi] : info_)
      if (!present.count(obj_id)) absent.push_back(obj_id);
    if (!absent.empty() && rng.Bernoulli(opt_.fp_absent_prob)) {
      const int obj_id = absent[rng.UniformInt(0, static_cast<int>(absent.size()) - 1)];
      FalsePositive(obj_id, "false_positive_absent_object", rng);
    }
    return std::move(rows_);
  }

 private:
  const ModelInfo& Info(int obj_id) const {
    auto it = info_.find(obj_id);
    if (it == info_.end())
      throw std::invalid_argument("synth: GT object " + std::to_string(obj_id) +
                                  " is not in models_info.json");
    return it->second;
  }

  void Emit(int obj_id, double score, const Pose& cam_from_model, Json label) {
    Row r;
    r.est.scene_id = im_->scene_id;
    r.est.im_id = im_->im_id;
    r.est.obj_id = obj_id;
    r.est.score = RoundDecimals6(score);
    r.est.cam_from_model = cam_from_model;
    r.est.time = time_;
    label["scene_id"] = im_->scene_id;
    label["im_id"] = im_->im_id;
    label["obj_id"] = obj_id;
    label["score"] = r.est.score;
    r.label = std::move(label);
    rows_.push_back(std::move(r));
  }

  // An estimate of GT instance k: with `allow_kinds`, possibly a gross error or (symmetric
  // objects) a symmetric-equivalent pose; noise of the given level on top.
  void FromGt(int k, int level, double score, int nth, bool allow_kinds, SynthRng& rng) {
    const GtInstance& g = im_->gts[k];
    const ModelInfo& info = Info(g.obj_id);
    const Eigen::Vector3d centre_m = info.min + 0.5 * info.size;
    const bool symmetric = !info.symmetries_discrete.empty() || !info.symmetries_continuous.empty();
    std::string kind = "noisy_gt";
    Pose cam_from_model = g.cam_from_model;
    Eigen::Matrix3d& R = cam_from_model.R;
    Eigen::Vector3d& t = cam_from_model.t;
    const SynthNoiseLevel& noise = opt_.noise_levels[level];
    double rot_sigma = noise.rot_deg, trans_sigma = noise.trans_mm;
    if (allow_kinds && rng.Bernoulli(opt_.gross_prob)) {
      const int which = rng.UniformInt(0, 2);
      const Eigen::Vector3d c = cam_from_model * centre_m;  // object centre in the camera
      if (which == 0) {
        kind = "gross_random_rotation";
        R = rng.Rotation();
        t = c - R * centre_m;
      } else if (which == 1) {
        kind = "gross_far";
        const double far = rng.Uniform(1.0, 2.5);  // before the direction, in this order
        t += rng.UnitVector() * far * info.diameter;
      } else {
        kind = "gross_flip180";
        R = R * Eigen::AngleAxisd(std::numbers::pi, rng.UnitVector()).toRotationMatrix();
        t = c - R * centre_m;
      }
      rot_sigma = 0.5;
      trans_sigma = 2.0;
      score = rng.Uniform(0.3, 0.9);
    } else if (allow_kinds && symmetric && rng.Bernoulli(opt_.symmetric_prob)) {
      kind = "symmetric_equivalent";
      cam_from_model = cam_from_model * RandomSymmetry(info, rng);
    }
    // Noise: a turn about the object centre and a shift of it.
    const double angle = std::abs(rng.Normal()) * rot_sigma;
    const Eigen::Matrix3d Rn = RandomTurn(rng, angle);
    const double shift_norm = std::abs(rng.Normal()) * trans_sigma;  // before the direction
    const Eigen::Vector3d shift = rng.UnitVector() * shift_norm;
    const Eigen::Vector3d c = cam_from_model * centre_m;
    R = Rn * R;
    t = c + shift - R * centre_m;
    Json label = Json::object();
    label["kind"] = kind;
    label["gt_id"] = k;
    label["gt_visib_fract"] = im_->infos[k].visib_fract;
    label["noise_deg"] = angle;
    label["noise_mm"] = shift.norm();
    label["nth_estimate_of_gt"] = nth;
    Emit(g.obj_id, score, cam_from_model, std::move(label));
  }

  // A pose of obj_id somewhere in the view, unrelated to any GT instance.
  void FalsePositive(int obj_id, const std::string& kind, SynthRng& rng) {
    const ModelInfo& info = Info(obj_id);
    const Eigen::Vector3d centre_m = info.min + 0.5 * info.size;
    const Eigen::Matrix3d& K = im_->K;
    const double w = 2.0 * K(0, 2), h = 2.0 * K(1, 2);
    const double u = rng.Uniform(0.1, 0.9) * w, v = rng.Uniform(0.1, 0.9) * h;
    const double z = rng.Uniform(500.0, 900.0);
    const Eigen::Vector3d c(z * (u - K(0, 2)) / K(0, 0), z * (v - K(1, 2)) / K(1, 1), z);
    const Eigen::Matrix3d R = rng.Rotation();
    const double score = rng.Uniform(0.2, 0.85);
    Json label = Json::object();
    label["kind"] = kind;
    Emit(obj_id, score, {R, c - R * centre_m}, std::move(label));
  }

  const SynthPredictionOptions& opt_;
  const std::map<int, ModelInfo>& info_;
  std::vector<double> weights_;
  const ImageGt* im_ = nullptr;
  double time_ = 0.0;
  std::vector<Row> rows_;
};

// Image size from camera.json when the dataset has one, else from the principal point.
std::pair<int, int> ImageSize(const fs::path& dataset_dir, const Eigen::Matrix3d& K) {
  const fs::path cam = dataset_dir / "camera.json";
  if (fs::exists(cam)) {
    const Json j = LoadJsonFile(cam);
    if (j.contains("width") && j.contains("height"))
      return {JsonInt(j["width"], cam.string(), "width"),
              JsonInt(j["height"], cam.string(), "height")};
  }
  return {static_cast<int>(std::lround(2.0 * K(0, 2))),
          static_cast<int>(std::lround(2.0 * K(1, 2)))};
}

double AsFloat32(double v) { return static_cast<double>(static_cast<float>(v)); }

}  // namespace

SynthPredictionFiles WriteSynthPredictions(const fs::path& datasets_path,
                                           const std::string& dataset_name, const fs::path& out_dir,
                                           const SynthPredictionOptions& opt) {
  CheckMethodName(opt.method);
  const fs::path dataset_dir = datasets_path / dataset_name;
  const std::map<int, ModelInfo> info =
      LoadModelsInfo(dataset_dir / "models_eval" / "models_info.json");
  const std::vector<ImageGt> images = LoadTargetImages(dataset_dir, opt.split);

  PredictionMaker maker(opt, info);
  SynthPredictionFiles out;
  std::vector<Row> rows;
  for (const ImageGt& im : images) {
    std::vector<Row> r = maker.Image(im, opt.seed, &out.num_misses);
    for (Row& x : r) rows.push_back(std::move(x));
  }
  SynthRng shuffle(StreamSeed(opt.seed, kShuffleStream));
  shuffle.Shuffle(&rows);

  std::vector<Estimate> ests;
  Json labels = Json::array();
  for (const Row& r : rows) {
    ests.push_back(r.est);
    labels.push_back(r.label);
    ++out.kind_counts[r.label["kind"].get<std::string>()];
  }
  const std::string base = opt.method + "_" + dataset_name + "-" + opt.split;
  out.csv = out_dir / (base + ".csv");
  out.labels = out_dir / (base + ".labels.json");
  out.num_rows = static_cast<int>(rows.size());
  WriteFileAtomic(out.csv, ResultsCsvText(ests));
  WriteFileAtomic(out.labels, BopJsonText(labels));
  return out;
}

SynthDetectionFile WriteSynthDetections(const fs::path& datasets_path,
                                        const std::string& dataset_name, const fs::path& out_dir,
                                        const SynthDetectionOptions& opt) {
  CheckMethodName(opt.method);
  const fs::path dataset_dir = datasets_path / dataset_name;
  const std::map<int, ModelInfo> info =
      LoadModelsInfo(dataset_dir / "models_eval" / "models_info.json");
  std::vector<int> obj_ids;
  for (const auto& [id, mi] : info) obj_ids.push_back(id);
  const std::vector<ImageGt> images = LoadTargetImages(dataset_dir, opt.split);

  SynthDetectionFile out;
  std::vector<Detection> all;
  for (const ImageGt& im : images) {
    SynthRng rng(StreamSeed(opt.seed, kDetectionStream, static_cast<std::uint64_t>(im.scene_id),
                            static_cast<std::uint64_t>(im.im_id)));
    const auto [W, H] = ImageSize(dataset_dir, im.K);
    const double time = rng.Uniform(0.03, 0.09);
    std::vector<Detection> dets;
    for (size_t k = 0; k < im.gts.size(); ++k) {
      const GtInfo& gi = im.infos[k];
      if (gi.px_count_visib <= 0 || gi.bbox_visib[2] < 0) continue;
      const double p_miss = opt.miss_prob + (gi.visib_fract < kSynthMinVisibFract ? 0.5 : 0.0);
      if (rng.Bernoulli(p_miss)) continue;
      const double bw = gi.bbox_visib[2], bh = gi.bbox_visib[3];
      double x0 = gi.bbox_visib[0] + opt.bbox_jitter * bw * rng.Normal();
      double y0 = gi.bbox_visib[1] + opt.bbox_jitter * bh * rng.Normal();
      double x1 = gi.bbox_visib[0] + bw + opt.bbox_jitter * bw * rng.Normal();
      double y1 = gi.bbox_visib[1] + bh + opt.bbox_jitter * bh * rng.Normal();
      x0 = std::clamp(x0, 0.0, W - 1.0);
      y0 = std::clamp(y0, 0.0, H - 1.0);
      x1 = std::clamp(x1, x0 + 1.0, static_cast<double>(W));
      y1 = std::clamp(y1, y0 + 1.0, static_cast<double>(H));
      Detection d;
      d.scene_id = im.scene_id;
      d.im_id = im.im_id;
      d.obj_id = im.gts[k].obj_id;
      d.score =
          AsFloat32(std::clamp(0.55 + 0.45 * gi.visib_fract + 0.04 * rng.Normal(), 0.05, 0.99999));
      d.bbox = {AsFloat32(x0), AsFloat32(y0), AsFloat32(x1 - x0), AsFloat32(y1 - y0)};
      d.time = time;
      if (opt.segmentation) {
        const fs::path mask_path = dataset_dir / opt.split / fmt::format("{:06d}", im.scene_id) /
                                   "mask_visib" /
                                   (fmt::format("{:06d}", im.im_id) + "_" +
                                    fmt::format("{:06d}", static_cast<int>(k)) + ".png");
        d.segmentation = MaskToCocoRle(LoadMask(mask_path));
      }
      dets.push_back(std::move(d));
    }
    if (rng.Bernoulli(opt.false_per_image)) {
      Detection d;
      d.scene_id = im.scene_id;
      d.im_id = im.im_id;
      d.obj_id = obj_ids[rng.UniformInt(0, static_cast<int>(obj_ids.size()) - 1)];
      const double w = rng.Uniform(20.0, 120.0), h = rng.Uniform(20.0, 120.0);
      const double x = rng.Uniform(0.0, std::max(1.0, W - w)),
                   y = rng.Uniform(0.0, std::max(1.0, H - h));
      d.score = AsFloat32(rng.Uniform(0.05, 0.6));
      d.bbox = {AsFloat32(x), AsFloat32(y), AsFloat32(w), AsFloat32(h)};
      d.time = time;
      if (opt.segmentation) {
        Mask m;
        m.width = W;
        m.height = H;
        m.data.assign(static_cast<size_t>(W) * H, 0);
        const double cx = x + 0.5 * w, cy = y + 0.5 * h;
        for (int py = std::max(0, static_cast<int>(y));
             py < std::min(H, static_cast<int>(y + h) + 1); ++py) {
          for (int px = std::max(0, static_cast<int>(x));
               px < std::min(W, static_cast<int>(x + w) + 1); ++px) {
            const double ex = (px + 0.5 - cx) / (0.5 * w), ey = (py + 0.5 - cy) / (0.5 * h);
            if (ex * ex + ey * ey <= 1.0) m.data[static_cast<size_t>(py) * W + px] = 1;
          }
        }
        d.segmentation = MaskToCocoRle(m);
      }
      dets.push_back(std::move(d));
      ++out.num_false;
    }
    std::stable_sort(dets.begin(), dets.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    for (Detection& d : dets) all.push_back(std::move(d));
  }
  out.path = out_dir / (opt.method + "_" + dataset_name + "-" + opt.split + ".json");
  out.num_detections = static_cast<int>(all.size());
  WriteFileAtomic(out.path, DetectionsJsonText(all));
  return out;
}

}  // namespace bopeval

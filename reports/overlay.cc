#include "reports/overlay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "eval/error_records.h"
#include "eval/error_type.h"
#include "eval/eval_data.h"
#include "eval/scores_stage.h"
#include "render/renderer.h"
#include "reports/object_names.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

cv::Mat MaskMat(const Mask& m) {
  cv::Mat out(m.height, m.width, CV_8UC1);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      out.at<std::uint8_t>(y, x) = m.data[static_cast<size_t>(y) * m.width + x] ? 255 : 0;
  return out;
}

cv::Scalar Scalar(const RgbColour& c) { return cv::Scalar(c[0], c[1], c[2]); }

// Text with a dark box behind it; (x, y) is the top-left corner of the box.
void Label(cv::Mat* img, const std::string& text, int x, int y, const RgbColour& colour) {
  constexpr int kFace = cv::FONT_HERSHEY_SIMPLEX;
  constexpr double kScale = 0.4;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFace, kScale, 1, &baseline);
  const int w = size.width + 4, h = size.height + baseline + 4;
  x = std::clamp(x, 0, std::max(0, img->cols - w));
  y = std::clamp(y, 0, std::max(0, img->rows - h));
  cv::rectangle(*img, cv::Rect(x, y, w, h), cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_8);
  cv::putText(*img, text, cv::Point(x + 2, y + 2 + size.height), kFace, kScale, Scalar(colour), 1,
              cv::LINE_8);
}

std::string ErrorText(ErrorType type, double e) {
  if (!std::isfinite(e)) return "far";  // bop_toolkit computed no error: no GT within reach
  if (type == ErrorType::kMssd || type == ErrorType::kAd || type == ErrorType::kAdd ||
      type == ErrorType::kAdi)
    return fmt::format("{:.3f}d", e);
  if (type == ErrorType::kMspd || type == ErrorType::kProj) return fmt::format("{:.1f}px", e);
  if (type == ErrorType::kRe) return fmt::format("{:.1f}deg", e);
  if (type == ErrorType::kTe) return fmt::format("{:.1f}mm", e);
  return fmt::format("{:.3f}", e);
}

using EstKey = std::tuple<int, int, int>;  // im_id, obj_id, est_id

// The matches file of the loosest threshold in an error folder for a scene (the largest
// "th=" value of matches_th=<th>_..._<scene>.json; file names do not sort numerically).
std::optional<fs::path> LoosestMatchesFile(const fs::path& dir) {
  std::optional<fs::path> best;
  double best_th = -1;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("matches_th=", 0) != 0 || e.path().extension() != ".json") continue;
    try {
      const double th = std::stod(n.substr(11));
      if (th > best_th || (th == best_th && best && e.path() < *best)) {
        best_th = th;
        best = e.path();
      }
    } catch (const std::exception&) {
    }
  }
  return best;
}

// (gt_id, obj_id) of the valid GT instances of an image that the matches file leaves unmatched.
std::vector<std::pair<int, int>> UnmatchedGt(const fs::path& file, int scene_id, int im_id) {
  std::vector<std::pair<int, int>> out;
  const std::string f = file.string();
  const Json j = LoadJsonFile(file);
  if (!j.is_array()) throw InputError(f, 1, "", "expected a JSON list of matches");
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& m = j[i];
    if (JsonInt(JsonMember(m, "scene_id", f, ctx), f, ctx + ".scene_id") != scene_id ||
        JsonInt(JsonMember(m, "im_id", f, ctx), f, ctx + ".im_id") != im_id)
      continue;
    const Json& v = JsonMember(m, "valid", f, ctx);
    if (!v.is_boolean() || !v.get<bool>()) continue;
    if (JsonInt(JsonMember(m, "est_id", f, ctx), f, ctx + ".est_id") != -1) continue;
    out.emplace_back(JsonInt(JsonMember(m, "gt_id", f, ctx), f, ctx + ".gt_id"),
                     JsonInt(JsonMember(m, "obj_id", f, ctx), f, ctx + ".obj_id"));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<std::vector<std::array<int, 2>>> SilhouetteContours(const Mask& silhouette) {
  if (silhouette.width <= 0 || silhouette.height <= 0) return {};
  cv::Mat m = MaskMat(silhouette);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(m, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<std::vector<std::array<int, 2>>> out;
  for (const auto& c : contours) {
    std::vector<std::array<int, 2>> pts;
    for (const cv::Point& p : c) pts.push_back({p.x, p.y});
    out.push_back(std::move(pts));
  }
  return out;
}

void DrawSilhouetteContours(const Mask& silhouette, const RgbColour& colour, int thickness,
                            RgbImage* image) {
  if (silhouette.width != image->width || silhouette.height != image->height)
    throw std::invalid_argument(fmt::format("silhouette {}x{} does not match the image {}x{}",
                                            silhouette.width, silhouette.height, image->width,
                                            image->height));
  cv::Mat m = MaskMat(silhouette);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(m, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  cv::Mat img(image->height, image->width, CV_8UC3, image->data.data());
  cv::drawContours(img, contours, -1, Scalar(colour), std::max(1, thickness), cv::LINE_8);
}

namespace {

// The rank type, else the first type with an error folder.
ErrorType RankTypeOf(const EvalRun& run, ErrorType preferred) {
  std::optional<ErrorType> rank;
  if (const ErrorTypeRun* t = run.Find(preferred); t && !t->error_dirs.empty()) rank = preferred;
  for (const ErrorTypeRun& t : run.types)
    if (!rank && !t.error_dirs.empty()) rank = t.type;
  if (!rank)
    throw InputError(run.dir.string(), 0, "", "no error=... folders to rank the images with");
  return *rank;
}

// Draws `ranked` (scene, image, score; NaN: no score) and writes one PNG each. With a run:
// the estimates of its rank type's error files with their errors, misses from its matches
// files, GT of the target objects; without: every CSV estimate of the image and every GT
// instance. obj_ids (non-empty) keeps those objects only.
std::vector<OverlayImage> DrawOverlays(const EvalRun* run_ptr, const ResultFileName& name,
                                       ErrorType rank_type, const std::vector<ImageScore>& ranked,
                                       const std::vector<int>& obj_ids, const fs::path& results_csv,
                                       const fs::path& datasets_path, const fs::path& out_dir,
                                       const OverlayOptions& opt) {
  std::vector<OverlayImage> out;
  auto keep = [&](int obj_id) {
    return obj_ids.empty() || std::find(obj_ids.begin(), obj_ids.end(), obj_id) != obj_ids.end();
  };
  DatasetOptions lo;
  lo.datasets_path = datasets_path;
  lo.targets_filename = opt.targets_filename;
  lo.overrides = opt.overrides;
  lo.load_meshes = false;
  DatasetData data;
  try {
    data = LoadDatasetData(name.dataset, name.split, name.split_type, lo);
  } catch (const std::invalid_argument& e) {
    throw InputError(results_csv.string(), 0, "dataset", e.what());
  }
  const ResultsData results = LoadResults(results_csv, data);
  const BopPaths paths = data.paths();

  // Smallest error per (im, obj, est) and type, for the images drawn.
  std::set<int> scenes;
  for (const ImageScore& s : ranked) scenes.insert(s.scene_id);
  std::map<int, std::map<EstKey, std::map<ErrorType, double>>> errors;  // scene -> ...
  std::map<int, std::vector<EstKey>> drawn_estimates;                   // scene -> rank type
  static const EvalRun kNoRun;
  const EvalRun& run = run_ptr ? *run_ptr : kNoRun;
  const std::map<int, std::string> info_names =
      run_ptr ? run.models_info_names : ModelsInfoNames(paths.ModelsInfo());
  auto obj_name = [&](int obj_id) { return ObjectDisplayName(name.dataset, obj_id, info_names); };
  for (const ImageScore& s : ranked) {  // chosen images must exist
    auto sc = data.scenes.find(s.scene_id);
    if (sc == data.scenes.end() || !sc->second.camera.count(s.im_id) ||
        !sc->second.gt.count(s.im_id))
      throw InputError("--images", 0, "",
                       fmt::format("scene {} image {} is not among the dataset's target images "
                                   "({})",
                                   s.scene_id, s.im_id, opt.targets_filename));
  }
  for (const ErrorTypeRun& t : run.types) {
    if (t.error_dirs.empty()) continue;
    for (int scene : scenes) {
      const fs::path f = t.error_dirs.front() / fmt::format("errors_{:06d}.json", scene);
      for (const ErrorRecord& r : LoadErrorFile(f)) {
        double e = std::numeric_limits<double>::infinity();
        for (const GtError& g : r.errors)
          if (!g.values.empty()) e = std::min(e, g.values.front());
        e = NormalizedError(t.type, e, r.obj_id, data.models_info, data.params.MspdFactor(scene),
                            f.string());  // as the scores stage normalises
        const EstKey key{r.im_id, r.obj_id, r.est_id};
        errors[scene][key][t.type] = e;
        if (t.type == rank_type && keep(r.obj_id)) drawn_estimates[scene].push_back(key);
      }
    }
  }
  if (!run_ptr)  // every estimate of the CSV in the images drawn
    for (const auto& [key, idx] : results.groups) {
      const auto& [scene, im, obj] = key;
      if (!scenes.count(scene) || !keep(obj)) continue;
      for (size_t e = 0; e < idx.size(); ++e)
        drawn_estimates[scene].push_back({im, obj, static_cast<int>(e)});
    }

  Renderer renderer;
  auto ensure_model = [&](int obj_id) {
    if (!renderer.HasModel(obj_id)) renderer.AddModel(LoadPlyModel(paths.Model(obj_id), obj_id));
  };
  RenderOptions ro;
  ro.output_mask = true;
  ro.parallel = true;

  for (const ImageScore& s : ranked) {
    const fs::path rgb_path = paths.Rgb(s.scene_id, s.im_id);
    // InputError naming the file when unreadable or (from its header, before decoding) not of
    // the scene's image size.
    const SensorLayout layout = data.params.Layout(s.scene_id);
    RgbImage image = LoadRgbImage(rgb_path, layout.im_width, layout.im_height);

    const SceneData& sd = data.scenes.at(s.scene_id);
    const CameraInfo& cam = sd.camera.at(s.im_id);
    Eigen::Matrix3d K;
    if (!cam.model.PinholeMatrix(&K))  // overlays are drawn with a pinhole renderer
      throw InputError(paths.SceneCamera(s.scene_id).string(), 0,
                       fmt::format("{}.cam_model", s.im_id),
                       "overlays need a pinhole camera; this image has a fisheye cam_model");
    const PinholeCamera camera = PinholeCamera::FromK(K, image.width, image.height);

    std::set<int> target_objs;
    for (const SceneTargets& st : data.targets)
      if (st.scene_id == s.scene_id)
        for (const ImageTargets& it : st.images)
          if (it.im_id == s.im_id)
            for (const Target& t : it.objects) target_objs.insert(t.obj_id);
    OverlayImage ov;
    ov.scene_id = s.scene_id;
    ov.im_id = s.im_id;
    ov.image_score = s.score;
    ov.rank_type = rank_type;
    std::vector<std::pair<PixelBox, std::string>> labels, miss_labels;
    std::set<int> missed_gt;
    const ErrorTypeRun* rt = run.Find(rank_type);
    if (rt && !rt->error_dirs.empty())
      if (const auto mf = LoosestMatchesFile(rt->error_dirs.front())) {
        // matches files hold every scene; bop_toolkit writes one per threshold.
        for (const auto& [gt_id, obj_id] : UnmatchedGt(*mf, s.scene_id, s.im_id)) {
          if (!keep(obj_id)) continue;
          missed_gt.insert(gt_id);
          ov.misses.push_back({obj_id, gt_id, obj_name(obj_id)});
        }
      }
    const std::vector<GtInstance>& gts = sd.gt.at(s.im_id);
    for (size_t gi = 0; gi < gts.size(); ++gi) {
      const GtInstance& g = gts[gi];
      const bool missed = missed_gt.count(static_cast<int>(gi)) > 0;
      if (!keep(g.obj_id) || !opt.draw_gt) continue;  // misses stay listed in ov.misses
      // With a run: the GT of the target objects (what was evaluated); without: all of it.
      if (!missed && run_ptr && !target_objs.count(g.obj_id)) continue;
      ensure_model(g.obj_id);
      const RenderResult r = renderer.Render(g.obj_id, g.cam_from_model, camera, ro);
      DrawSilhouetteContours(r.mask, missed ? opt.miss_colour : opt.gt_colour, opt.thickness,
                             &image);
      if (missed && !r.hit_box.empty())
        miss_labels.emplace_back(r.hit_box,
                                 fmt::format("miss {} {}", g.obj_id, obj_name(g.obj_id)));
    }
    std::vector<std::pair<PixelBox, std::string>>& est_labels = labels;
    for (const EstKey& key : drawn_estimates[s.scene_id]) {
      const auto& [im_id, obj_id, est_id] = key;
      if (im_id != s.im_id) continue;
      auto g = results.groups.find({s.scene_id, im_id, obj_id});
      if (g == results.groups.end() || est_id < 0 || est_id >= static_cast<int>(g->second.size()))
        throw InputError(results_csv.string(), 0, "",
                         fmt::format("estimate {} of object {} in scene {} image {} is in the "
                                     "error files but not in the CSV",
                                     est_id, obj_id, s.scene_id, im_id));
      const Estimate& est = results.estimates[g->second[est_id]];
      OverlayEstimate oe;
      oe.obj_id = obj_id;
      oe.est_id = est_id;
      oe.score = est.score;
      oe.errors = errors[s.scene_id][key];
      oe.obj_name = obj_name(obj_id);
      oe.label = run_ptr ? fmt::format("{}#{} {} {}", obj_id, est_id, ErrorTypeName(rank_type),
                                       ErrorText(rank_type, oe.errors[rank_type]))
                         : fmt::format("{}#{} score {:.3g}", obj_id, est_id, est.score);
      ensure_model(obj_id);
      const RenderResult r = renderer.Render(obj_id, est.cam_from_model, camera, ro);
      DrawSilhouetteContours(r.mask, opt.estimate_colour, opt.thickness, &image);
      if (!r.hit_box.empty()) est_labels.emplace_back(r.hit_box, oe.label);
      ov.estimates.push_back(std::move(oe));
    }
    cv::Mat img(image.height, image.width, CV_8UC3, image.data.data());
    for (const auto& [box, text] : labels) Label(&img, text, box.x0, box.y0 - 16, opt.label_colour);
    for (const auto& [box, text] : miss_labels)  // inside the silhouette's box, below the top
      Label(&img, text, box.x0, box.y0 + 2, opt.miss_colour);
    Label(&img,
          std::isnan(s.score) ? fmt::format("{}  scene {} im {}", name.method, s.scene_id, s.im_id)
                              : fmt::format("scene {} im {}  image {} {:.3f}", s.scene_id, s.im_id,
                                            ErrorTypeLabel(rank_type), s.score),
          0, 0, opt.label_colour);

    ov.file = out_dir / fmt::format("{}_{:06d}_{:06d}.png", name.result_name, s.scene_id, s.im_id);
    WriteFileAtomic(ov.file, EncodeRgbPng(image));  // img drew into image's pixels
    out.push_back(std::move(ov));
  }
  return out;
}

}  // namespace

std::vector<OverlayImage> WriteOverlays(const EvalRun& run, const fs::path& results_csv,
                                        const fs::path& datasets_path, const fs::path& out_dir,
                                        const OverlayOptions& opt) {
  if (opt.num_images <= 0) return {};
  const ResultFileName csv_name = ParseResultFileName(results_csv);
  if (csv_name.result_name != run.result_name)
    throw InputError(results_csv.string(), 0, "",
                     fmt::format("results file is for '{}', the eval folder for '{}'",
                                 csv_name.result_name, run.result_name));
  const ErrorType rank_type = RankTypeOf(run, opt.rank_type);
  std::vector<ImageScore> ranked = RankImages(run, rank_type);
  if (static_cast<int>(ranked.size()) > opt.num_images) ranked.resize(opt.num_images);
  return DrawOverlays(&run, csv_name, rank_type, ranked, {}, results_csv, datasets_path, out_dir,
                      opt);
}

std::vector<OverlayImage> WriteChosenOverlays(const fs::path& results_csv,
                                              const fs::path& datasets_path,
                                              const fs::path& out_dir, const VisSelection& sel,
                                              const EvalRun* run, const OverlayOptions& opt) {
  const ResultFileName csv_name = ParseResultFileName(results_csv);
  if (run && csv_name.result_name != run->result_name)
    throw InputError(results_csv.string(), 0, "",
                     fmt::format("results file is for '{}', the eval folder for '{}'",
                                 csv_name.result_name, run->result_name));
  const ErrorType rank_type = run ? RankTypeOf(*run, opt.rank_type) : opt.rank_type;
  std::vector<ImageScore> images;
  std::map<std::pair<int, int>, double> scores;
  if (run)
    for (const ImageScore& s : RankImages(*run, rank_type)) scores[{s.scene_id, s.im_id}] = s.score;
  for (int im : sel.im_ids) {
    ImageScore s;
    s.scene_id = sel.scene_id;
    s.im_id = im;
    auto it = scores.find({sel.scene_id, im});
    s.score = it == scores.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
    images.push_back(s);
  }
  return DrawOverlays(run, csv_name, rank_type, images, sel.obj_ids, results_csv, datasets_path,
                      out_dir, opt);
}

}  // namespace bopeval

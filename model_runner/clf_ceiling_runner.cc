#include "model_runner/clf_ceiling_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/image.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/mrcnet_model.h"
#include "model_runner/runner_options.h"
#include "symmetry/symmetry.h"

namespace bopeval {
namespace {

constexpr const char* kName = "clf-ceiling";

DepthRange ParseDepthRange(const std::string& value) {
  const auto fail = [&] {
    return std::invalid_argument(fmt::format(
        "runner {}: depth_range must be near,far with 0 <= near < far, got '{}'", kName, value));
  };
  const size_t comma = value.find(',');
  if (comma == std::string::npos || value.find(',', comma + 1) != std::string::npos) throw fail();
  DepthRange r;
  try {
    r.near = ParseRunnerNumber(kName, "depth_range", value.substr(0, comma));
    r.far = ParseRunnerNumber(kName, "depth_range", value.substr(comma + 1));
  } catch (const std::invalid_argument&) {
    throw fail();
  }
  if (!(r.near >= 0.0 && r.far > r.near)) throw fail();
  return r;
}

}  // namespace

ClfCeilingSettings ParseClfCeilingSettings(const RunnerConfig& config) {
  const auto& opts = config.options;
  CheckRunnerOptionKeys(kName, opts, {"K", "depth_bins", "depth_range", "input_size", "xy_cells"});
  ClfCeilingSettings s;
  if (!config.model.empty()) {
    if (!opts.empty())
      throw std::invalid_argument(fmt::format(
          "runner {}: option '{}' cannot be combined with --model (K, input_size, xy_cells, "
          "depth_bins and depth_range come from {})",
          kName, opts.begin()->first, (config.model / "model.json").string()));
    const MrcNetModelInfo info = LoadMrcNetModelInfo(config.model);
    const std::string file = info.json_path.string();
    if (info.dataset != config.dataset)
      throw InputError(file, 0, "dataset",
                       fmt::format("the model was exported for dataset {}, the run is on {}",
                                   info.dataset, config.dataset));
    try {
      So3Grid::NsideForBins(info.num_rotation_bins);
    } catch (const std::invalid_argument& e) {
      throw InputError(file, 0, "num_rotation_bins", e.what());
    }
    s.num_rotation_bins = info.num_rotation_bins;
    s.input_size = info.input_size;
    s.xy_cells = info.xy_cells;
    s.depth_bins = info.depth_bins;
    s.depth_range = info.depth_range;
    s.mesh_folder = info.mesh_folder;
    return s;
  }
  if (auto it = opts.find("K"); it != opts.end()) {
    const auto fail = [&] {
      return std::invalid_argument(
          fmt::format("runner {}: K must be a HEALPix x Hopf grid size (576, 1944, 4608, ...), "
                      "got '{}'",
                      kName, it->second));
    };
    try {
      s.num_rotation_bins = ParseRunnerInt(kName, "K", it->second, 1, INT_MAX);
      So3Grid::NsideForBins(s.num_rotation_bins);
    } catch (const std::invalid_argument&) {
      throw fail();
    }
  }
  if (auto it = opts.find("input_size"); it != opts.end())
    s.input_size = ParseRunnerInt(kName, "input_size", it->second, 1, 16384);
  if (auto it = opts.find("xy_cells"); it != opts.end()) {
    s.xy_cells = ParseRunnerInt(kName, "xy_cells", it->second, 1, 4096);
  } else {
    s.xy_cells = s.input_size / 4;
    if (s.xy_cells < 1)
      throw std::invalid_argument(fmt::format(
          "runner {}: input_size {} / 4 leaves no xy cell; give xy_cells", kName, s.input_size));
  }
  if (auto it = opts.find("depth_bins"); it != opts.end())
    s.depth_bins = ParseRunnerInt(kName, "depth_bins", it->second, 1, 10000000);
  if (auto it = opts.find("depth_range"); it != opts.end()) {
    s.depth_range = ParseDepthRange(it->second);
  } else {
    try {
      s.depth_range = DepthRangeForDataset(config.dataset);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(fmt::format(
          "runner {}: no default depth_range for dataset '{}' (known: tless, itodd, ycbv, lmo, "
          "synth); give --option depth_range=near,far",
          kName, config.dataset));
    }
  }
  return s;
}

// ---- rotation

// ---- translation

QuantizedTranslation QuantizeTranslation(const Eigen::Vector3d& t_gt, const Eigen::Matrix3d& K_roi,
                                         const ClfCeilingSettings& settings) {
  QuantizedTranslation q;
  const int S = settings.input_size, cells = settings.xy_cells, bins = settings.depth_bins;
  q.tau = EncodeSite(t_gt, K_roi, S);
  const auto index = [](double x, int n) {
    return static_cast<int>(std::clamp(std::floor(x), 0.0, static_cast<double>(n - 1)));
  };
  const int col = index((q.tau.x() + 0.5) * cells, cells);
  const int row = index((q.tau.y() + 0.5) * cells, cells);
  const DepthRange& r = settings.depth_range;
  q.xy_cell = row * cells + col;
  q.depth_bin = index((q.tau.z() - r.near) / ((r.far - r.near) / bins), bins);
  const Eigen::Vector2d centre = XyCellCentre(q.xy_cell, cells);
  q.tau_q = {centre.x(), centre.y(), DepthBinCentre(q.depth_bin, r, bins)};
  q.t = DecodeSite(q.tau_q, K_roi, S);
  return q;
}

// ---- helpers

std::pair<int, int> ImageFileSize(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string(), 0, "", "image file missing");
  {
    std::ifstream f(path, std::ios::binary);
    unsigned char h[24] = {};
    static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (f.read(reinterpret_cast<char*>(h), sizeof(h)) && std::equal(kPng, kPng + 8, h) &&
        std::equal(h + 12, h + 16, "IHDR")) {
      const auto be32 = [&](int o) {
        return (static_cast<long>(h[o]) << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3];
      };
      const long w = be32(16), hgt = be32(20);
      if (w > 0 && hgt > 0 && w <= INT_MAX && hgt <= INT_MAX)
        return {static_cast<int>(w), static_cast<int>(hgt)};
    }
  }
  const RgbImage m = LoadRgbImage(path);  // InputError for anything but a PNG, JPEG or TIFF
  return {m.width, m.height};
}

double BoxIou(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  if (!(a[2] > 0 && a[3] > 0 && b[2] > 0 && b[3] > 0)) return 0.0;
  const double iw = std::min(a[0] + a[2], b[0] + b[2]) - std::max(a[0], b[0]);
  const double ih = std::min(a[1] + a[3], b[1] + b[3]) - std::max(a[1], b[1]);
  if (!(iw > 0 && ih > 0)) return 0.0;
  const double inter = iw * ih;
  return inter / (a[2] * a[3] + b[2] * b[3] - inter);
}

// ---- runner

ClfCeilingRunner::ClfCeilingRunner() = default;
ClfCeilingRunner::~ClfCeilingRunner() = default;

void ClfCeilingRunner::Configure(const RunnerConfig& config) {
  settings_ = ParseClfCeilingSettings(config);
  grid_ = std::make_unique<So3Grid>(So3Grid::NsideForBins(settings_.num_rotation_bins));
  objects_.clear();
  scenes_.clear();
  const std::filesystem::path mesh_dir = config.dataset_dir / settings_.mesh_folder;
  std::filesystem::path info_path = mesh_dir / "models_info.json";
  if (!std::filesystem::exists(info_path))
    info_path = config.dataset_dir / "models_eval" / "models_info.json";
  const std::map<int, ModelInfo> infos = LoadModelsInfo(info_path);
  for (const Detection& d : config.detections) {
    if (objects_.count(d.obj_id)) continue;
    auto it = infos.find(d.obj_id);
    if (it == infos.end())
      throw InputError(info_path.string(), 0, std::to_string(d.obj_id),
                       fmt::format("no entry for object {} (detection [{}])", d.obj_id, d.index));
    const ObjectModel model = LoadPlyModel(mesh_dir / fmt::format("obj_{:06d}.ply", d.obj_id),
                                           d.obj_id, /*require_faces=*/false);
    objects_[d.obj_id] = std::make_unique<SymmetricBinQuantizer>(*grid_, model, it->second);
  }
}

const ClfCeilingRunner::SceneFiles& ClfCeilingRunner::Scene(const std::filesystem::path& dir) {
  auto it = scenes_.find(dir);
  if (it != scenes_.end()) return it->second;
  SceneFiles f;
  f.gt = LoadSceneGt(dir / "scene_gt.json");
  f.info = LoadSceneGtInfo(dir / "scene_gt_info.json");
  return scenes_.emplace(dir, std::move(f)).first->second;
}

ImageResult ClfCeilingRunner::Run(const ImageRequest& request) {
  if (!grid_) throw std::logic_error("ClfCeilingRunner::Run before Configure");
  const auto [width, height] = ImageFileSize(request.image_path);
  // <split>/<scene>/rgb/<im>.png: the scene folder is two levels up.
  const std::filesystem::path scene_dir = request.image_path.parent_path().parent_path();
  const SceneFiles& scene = Scene(scene_dir);
  const std::string gt_file = (scene_dir / "scene_gt.json").string();
  const std::string info_file = (scene_dir / "scene_gt_info.json").string();
  const auto gt_it = scene.gt.find(request.im_id);
  if (gt_it == scene.gt.end())
    throw InputError(
        gt_file, 0, std::to_string(request.im_id),
        fmt::format("no ground truth for image {} (runner {} needs it)", request.im_id, kName));
  const auto info_it = scene.info.find(request.im_id);
  if (info_it == scene.info.end() || info_it->second.size() != gt_it->second.size())
    throw InputError(
        info_file, 0, std::to_string(request.im_id),
        fmt::format("needs one entry per instance of {} for image {}", gt_file, request.im_id));
  const std::vector<GtInstance>& gts = gt_it->second;
  const std::vector<GtInfo>& infos = info_it->second;

  ImageResult out;
  for (const Detection& det : request.detections) {
    auto obj = objects_.find(det.obj_id);
    if (obj == objects_.end())
      throw std::logic_error(fmt::format(
          "runner {}: object {} was not in the configured detections", kName, det.obj_id));
    int best = -1;
    double best_iou = 0.0;
    for (size_t g = 0; g < gts.size(); ++g) {
      if (gts[g].obj_id != det.obj_id) continue;
      const auto& b = infos[g].bbox_visib;
      const double iou = BoxIou(det.bbox, {double(b[0]), double(b[1]), double(b[2]), double(b[3])});
      if (iou > best_iou) {
        best_iou = iou;
        best = static_cast<int>(g);
      }
    }
    if (best < 0) continue;
    const Pose& gt = gts[best].cam_from_model;
    const CropBox box = MakeCropBox(det.bbox, width, height);
    if (!(box.side > 0) || !(gt.t.z() > 0)) continue;
    const CropGeometry geo = MakeCropGeometry(box, request.K, 0, settings_.input_size);
    const QuantizedTranslation q = QuantizeTranslation(gt.t, geo.K_roi, settings_);
    const SymmetricBinQuantizer::Match match = obj->second->Nearest(gt.R);
    Estimate e;
    e.scene_id = request.scene_id;
    e.im_id = request.im_id;
    e.obj_id = det.obj_id;
    e.score = det.score;
    e.cam_from_model = {grid_->Rotation(match.bin), q.t};
    out.estimates.push_back(e);
  }
  return out;
}

}  // namespace bopeval

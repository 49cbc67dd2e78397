#include "model_runner/mrcnet/mrcnet_runner.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>

#include "core/input_error.h"
#include "dataset/image.h"
#include "dataset/model.h"
#include "model_runner/mrcnet/rotation6d.h"
#include "model_runner/mrcnet/site.h"
#include "model_runner/runner_options.h"

namespace bopeval {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// First index of the maximum (torch.argmax / numpy argmax on ties).
int ArgMax(const float* v, int n, double* max_value) {
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (v[i] > v[best]) best = i;
  if (max_value) *max_value = v[best];
  return best;
}

}  // namespace

MrcNetRunner::MrcNetRunner() = default;
MrcNetRunner::~MrcNetRunner() = default;

const MrcNetModelInfo& MrcNetRunner::model_info() const { return nets_->info(); }

void MrcNetRunner::Load(const std::filesystem::path& model_dir,
                        const std::filesystem::path& dataset_dir, const MrcNetOptions& options) {
  if (options.stage != 1 && options.stage != 2)
    throw std::invalid_argument(
        fmt::format("runner mrcnet: stage must be 1 or 2, got {}", options.stage));
  options_ = options;
  dataset_dir_ = dataset_dir;
  MrcNetModelInfo info = LoadMrcNetModelInfo(model_dir);
  try {
    grid_ = std::make_unique<So3Grid>(So3Grid::NsideForBins(info.num_rotation_bins));
  } catch (const std::invalid_argument& e) {
    throw InputError(info.json_path.string(), 0, "num_rotation_bins", e.what());
  }
  const int n = options.tta ? 4 : 1;
  if (!info.HasBatch(n))
    throw InputError(info.json_path.string(), 0, "batch_sizes",
                     fmt::format("TTA {} needs batch size {}; export it with --batch-sizes",
                                 options.tta ? "on" : "off", n));
  fov_mode_ = options.fov_mode.value_or(info.fov_mode);
  persp_correction_ = options.persp_correction.value_or(info.persp_correction);
  nets_ = std::make_unique<MrcNetNetworks>(std::move(info), options.threads, options.backend);
}

MrcNetOptions ParseMrcNetOptions(const RunnerConfig& config) {
  CheckRunnerOptionKeys("mrcnet", config.options,
                        {"backend", "fov_mode", "persp_correction", "stage"});
  MrcNetOptions o;
  o.tta = config.tta;
  o.threads = config.threads;
  if (auto it = config.options.find("fov_mode"); it != config.options.end()) {
    if (it->second == "official")
      o.fov_mode = FovMode::kOfficial;
    else if (it->second == "training")
      o.fov_mode = FovMode::kTraining;
    else
      throw std::invalid_argument("runner mrcnet: fov_mode must be official or training, got '" +
                                  it->second + "'");
  }
  if (auto it = config.options.find("stage"); it != config.options.end()) {
    if (it->second == "1")
      o.stage = 1;
    else if (it->second == "2")
      o.stage = 2;
    else
      throw std::invalid_argument("runner mrcnet: stage must be 1 or 2, got '" + it->second + "'");
  }
  if (auto it = config.options.find("persp_correction"); it != config.options.end())
    o.persp_correction = ParseRunnerOnOff("mrcnet", "persp_correction", it->second);
  if (auto it = config.options.find("backend"); it != config.options.end()) {
    if (it->second == "opencv")
      o.backend = MrcNetBackend::kOpenCv;
    else if (it->second == "torch")
      o.backend = MrcNetBackend::kTorch;
    else
      throw std::invalid_argument("runner mrcnet: backend must be opencv or torch, got '" +
                                  it->second + "'");
    if (o.backend == MrcNetBackend::kTorch && !MrcNetTorchBackendAvailable())
      throw std::invalid_argument(
          "runner mrcnet: backend=torch needs a bopeval built with libtorch "
          "(cmake -DBOPEVAL_WITH_TORCH=ON, Debian's libtorch-dev installed)");
  }
  return o;
}

void MrcNetRunner::Configure(const RunnerConfig& config) {
  const MrcNetOptions o = ParseMrcNetOptions(config);
  if (config.model.empty())
    throw std::invalid_argument("runner mrcnet: --model DIR (export_mrcnet.py output) is required");
  Load(config.model, config.dataset_dir, o);
  const MrcNetModelInfo& info = nets_->info();
  if (info.dataset != config.dataset)
    throw InputError(info.json_path.string(), 0, "dataset",
                     fmt::format("the model was exported for dataset {}, the run is on {}",
                                 info.dataset, config.dataset));
  std::vector<int> model_objects;
  for (const auto& [obj, idx] : info.decoder_index) model_objects.push_back(obj);
  for (const Detection& d : config.detections) {
    if (info.decoder_index.count(d.obj_id)) continue;
    throw InputError(config.detections_file.string(), 0, fmt::format("[{}].category_id", d.index),
                     fmt::format("object {} has no decoder in {} (objects: {})", d.obj_id,
                                 info.json_path.string(), fmt::join(model_objects, ", ")));
  }
  // Load the graphs and meshes of the objects that occur, so bad files fail before the run
  // (stage=1: the stage-1 graphs only, no meshes).
  const int n = o.tta ? 4 : 1;
  const bool stage2 = o.stage == 2;
  for (const Detection& d : config.detections) {
    if (stage2) EnsureObject(d.obj_id);
    nets_->Preload(d.obj_id, n, stage2);
  }
}

void MrcNetRunner::EnsureObject(int obj_id) {
  if (renderer_.HasModel(obj_id)) return;
  const auto path =
      dataset_dir_ / nets_->info().mesh_folder / fmt::format("obj_{:06d}.ply", obj_id);
  renderer_.AddModel(LoadPlyModel(path, obj_id));
}

MrcNetDetectionResult MrcNetRunner::RunDetection(const FloatImage& bgr, const Eigen::Matrix3d& K,
                                                 const Detection& det, bool keep_logits) {
  const MrcNetModelInfo& info = nets_->info();
  auto dec = info.decoder_index.find(det.obj_id);
  if (dec == info.decoder_index.end())
    throw InputError(info.json_path.string(), 0, "objects",
                     fmt::format("object {} has no decoder in the model", det.obj_id));
  const bool stage2 = options_.stage == 2;
  if (stage2) EnsureObject(det.obj_id);
  const int S = info.input_size;
  const size_t plane = static_cast<size_t>(S) * S;
  const int n = options_.tta ? 4 : 1;

  MrcNetDetectionResult res;
  const auto t_start = Clock::now();
  const CropBox box = MakeCropBox(det.bbox, bgr.width, bgr.height);
  std::vector<CropGeometry> geos;
  std::vector<float> img4(n * 4 * plane), fov(n * 3);
  res.crops.resize(n);
  for (int k = 0; k < n; ++k) {
    MrcNetCropTrace& tr = res.crops[k];
    const CropGeometry g = MakeCropGeometry(box, K, k, S);
    geos.push_back(g);
    std::vector<float> crop = WarpCropChw(bgr, g.crop_from_image, S);
    float* dst = &img4[k * 4 * plane];
    for (size_t i = 0; i < 3 * plane; ++i) dst[i] = crop[i] / 255.0f;
    tr.box_rect = InputBoxRect(box, g, S);
    const std::vector<float> map = RasterizeBoxMap(tr.box_rect, S);
    std::copy(map.begin(), map.end(), dst + 3 * plane);
    for (int c = 0; c < 4; ++c) {
      double sum = 0;
      for (size_t i = 0; i < plane; ++i) sum += dst[c * plane + i];
      tr.input_sums[c] = sum;
    }
    tr.k = k;
    tr.K_roi = g.K_roi;
    if (persp_correction_) tr.fov = FovVector(g, box, K, fov_mode_);  // else (0, 0, 0)
    for (int c = 0; c < 3; ++c) fov[k * 3 + c] = static_cast<float>(tr.fov[c]);
  }
  const auto t_pre = Clock::now();
  const Stage1Output s1 = nets_->Stage1(det.obj_id, n, img4, fov);
  const auto t_s1 = Clock::now();

  const int Kb = info.num_rotation_bins, Zb = info.depth_bins;
  const int XYb = info.xy_cells * info.xy_cells;
  std::vector<float> render4(stage2 ? n * 4 * plane : 0, 0.0f), fov2(n * 3);
  for (int k = 0; k < n; ++k) {
    MrcNetCropTrace& tr = res.crops[k];
    const float* rot = &s1.rot_logits[static_cast<size_t>(k) * Kb];
    const float* z = &s1.z_logits[static_cast<size_t>(k) * Zb];
    const float* xy = &s1.xy_logits[static_cast<size_t>(k) * XYb];
    tr.rot_bin = ArgMax(rot, Kb, &tr.rot_max);
    tr.z_bin = ArgMax(z, Zb, &tr.z_max);
    tr.xy_cell = ArgMax(xy, XYb, nullptr);
    if (keep_logits) {
      tr.rot_logits.assign(rot, rot + Kb);
      tr.z_logits.assign(z, z + Zb);
      tr.xy_logits.assign(xy, xy + XYb);
    }
    const Eigen::Vector2d cell = XyCellCentre(tr.xy_cell, info.xy_cells);
    tr.tau0 = {cell.x(), cell.y(), DepthBinCentre(tr.z_bin, info.depth_range, Zb)};
    Pose& classified = tr.rotated_cam_from_model_classified;
    classified.R = grid_->Rotation(tr.rot_bin);
    classified.t = DecodeSite(tr.tau0, tr.K_roi, S);
    if (!stage2) {
      tr.cam_from_model = UndoInplaneRotation(geos[k].rotated_cam_from_cam, classified);
      continue;
    }
    const ShadedRender r = renderer_.Render(det.obj_id, classified, tr.K_roi, S);
    tr.render_rect = BoxMapFromSilhouette(r.mask, S, 0.125);
    const std::vector<float> map = RasterizeBoxMap(tr.render_rect, S);
    float* dst = &render4[k * 4 * plane];
    for (int c = 0; c < 3; ++c) std::copy(r.grey.begin(), r.grey.end(), dst + c * plane);
    std::copy(map.begin(), map.end(), dst + 3 * plane);
    tr.render_sum = 0;
    tr.render_pixels = 0;
    for (size_t i = 0; i < plane; ++i) {
      tr.render_sum += r.grey[i];
      tr.render_pixels += r.mask[i];
    }
    if (persp_correction_) tr.fov2 = Fov2Vector(classified.t, box, K);  // else (0, 0, 0)
    for (int c = 0; c < 3; ++c) fov2[k * 3 + c] = static_cast<float>(tr.fov2[c]);
  }
  const auto t_render = Clock::now();
  Stage2Output s2;
  if (stage2) s2 = nets_->Stage2(det.obj_id, n, s1, render4, fov2);
  const auto t_s2 = Clock::now();

  for (int k = 0; stage2 && k < n; ++k) {
    MrcNetCropTrace& tr = res.crops[k];
    for (int c = 0; c < 6; ++c) tr.rot6d[c] = s2.rot6d[k * 6 + c];
    tr.z_res = s2.z_res[k];
    tr.xy_res = {s2.xy_res[k * 2], s2.xy_res[k * 2 + 1]};
    const Eigen::Vector3d tau = tr.tau0 + Eigen::Vector3d(tr.xy_res.x(), tr.xy_res.y(), tr.z_res);
    const Pose rotated_cam_from_model{
        ComposeResidualRotation(Rotation6dToMatrix(tr.rot6d),
                                tr.rotated_cam_from_model_classified.R),
        DecodeSite(tau, tr.K_roi, S)};
    tr.cam_from_model = UndoInplaneRotation(geos[k].rotated_cam_from_cam, rotated_cam_from_model);
  }
  // TTA selection on raw logits, first crop on ties.
  for (int k = 1; k < n; ++k) {
    if (res.crops[k].rot_max > res.crops[res.rot_crop].rot_max) res.rot_crop = k;
    if (res.crops[k].z_max > res.crops[res.trans_crop].z_max) res.trans_crop = k;
  }
  res.cam_from_model = {res.crops[res.rot_crop].cam_from_model.R,
                        res.crops[res.trans_crop].cam_from_model.t};
  const auto t_end = Clock::now();
  res.preprocess_s = Seconds(t_start, t_pre);
  res.stage1_s = Seconds(t_pre, t_s1);
  res.render_s = Seconds(t_s1, t_render);
  res.stage2_s = Seconds(t_render, t_s2);
  res.total_s = Seconds(t_start, t_end);
  return res;
}

ImageResult MrcNetRunner::Run(const ImageRequest& request) {
  if (!nets_) throw std::logic_error("MrcNetRunner::Run before Configure");
  const FloatImage image = LoadBgrImage(request.image_path);
  ImageResult out;
  double time = 0.0;
  for (const Detection& d : request.detections) {
    const MrcNetDetectionResult r = RunDetection(image, request.K, d);
    Estimate e;
    e.scene_id = request.scene_id;
    e.im_id = request.im_id;
    e.obj_id = d.obj_id;
    e.score = d.score;
    e.cam_from_model = r.cam_from_model;
    out.estimates.push_back(e);
    time += r.total_s;
  }
  out.time_s = time;
  return out;
}

}  // namespace bopeval

// The MRC-Net runner (spec data_specs/mrcnet_inference.md §2-§7, §9): per detection,
//   crops (4 in-plane rotations with TTA, 1 without) -> stage 1 (one batch) -> argmax bins ->
//   classified pose -> shaded Embree render per crop -> stage 2 (one batch) -> 6D residual on
//   the bin rotation, additive tau residuals -> undo Rz -> TTA selection: R from the crop with
//   the largest raw rotation logit, t from the crop with the largest raw depth logit.
// The 4 crops of one detection form one batch (BatchNorm uses batch statistics); different
// detections are never batched together.
// Ablation switches (MrcNetOptions, `--option`): stage=1 stops after the argmax bins (the
// classified pose, Rz undone, same TTA selection; no render, no stage 2); persp_correction=off
// feeds zeros for both perspective-correction vectors (stage-1 fov and stage-2 fov2), which is
// what a model trained without perspective correction saw in training.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/pose.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/mrcnet_model.h"
#include "model_runner/mrcnet/shaded_render.h"
#include "model_runner/mrcnet/so3_grid.h"
#include "model_runner/runner.h"

namespace bopeval {

struct MrcNetOptions {
  bool tta = true;
  // Empty: model.json's fov_mode (official unless the export says otherwise).
  std::optional<FovMode> fov_mode;
  int threads = 0;  // OpenCV (or libtorch) threads; 0 = the library's default
  // backend=opencv|torch: OpenCV dnn on the ONNX graphs, or libtorch on the TorchScript traces.
  MrcNetBackend backend = MrcNetBackend::kOpenCv;
  // stage=1|2: 2 = the whole pipeline; 1 = classification only: per crop the classified pose
  // (bin rotation R0, translation t0 of the argmax xy cell and depth bin centres) with Rz
  // undone, then the usual TTA selection on the raw logits. No render and no stage-2 graphs.
  int stage = 2;
  // persp_correction=on|off: off feeds (0, 0, 0) as the stage-1 fov AND the stage-2 fov2
  // vector. Empty: model.json's persp_correction (true unless the export says otherwise).
  std::optional<bool> persp_correction = std::nullopt;
};

// Everything computed for one crop (for tests and diagnostics).
struct MrcNetCropTrace {
  int k = 0;                                      // TTA rotation index
  Eigen::Vector3d fov = Eigen::Vector3d::Zero();  // as fed to stage 1 (zero: persp_correction off)
  Eigen::Matrix3d K_roi = Eigen::Matrix3d::Identity();
  BoxMapRect box_rect;                 // input box channel
  std::array<double, 4> input_sums{};  // per input channel
  std::vector<float> rot_logits, z_logits, xy_logits;
  int rot_bin = 0, z_bin = 0, xy_cell = 0;
  double rot_max = 0, z_max = 0;
  Eigen::Vector3d tau0 = Eigen::Vector3d::Zero();
  // The classified pose in the rotated camera: R = the bin rotation R0, t = the classified
  // translation t0 (decoded tau0).
  Pose rotated_cam_from_model_classified;
  double render_sum = 0;
  int render_pixels = 0;
  BoxMapRect render_rect;
  // Stage 2 only (left zero with stage=1): render, fov2 as fed (zero: persp_correction off),
  // residuals.
  Eigen::Vector3d fov2 = Eigen::Vector3d::Zero();
  std::array<double, 6> rot6d{};
  double z_res = 0;
  Eigen::Vector2d xy_res = Eigen::Vector2d::Zero();
  Pose cam_from_model;  // refined (stage=1: classified), real camera (Rz undone)
};

struct MrcNetDetectionResult {
  Pose cam_from_model;               // R of crop rot_crop, t (mm) of crop trans_crop
  int rot_crop = 0, trans_crop = 0;  // crops the pose was taken from
  std::vector<MrcNetCropTrace> crops;
  double preprocess_s = 0, stage1_s = 0, render_s = 0, stage2_s = 0, total_s = 0;
};

class MrcNetRunner : public PoseRunner {
 public:
  MrcNetRunner();
  ~MrcNetRunner() override;

  // config.model: the export folder (model.json); config.tta; options: fov_mode=official|
  // training, backend=opencv|torch (torch: libtorch on the TorchScript traces; needs a build
  // with BOPEVAL_WITH_TORCH), stage=1|2, persp_correction=on|off. Meshes (stage 2):
  // <dataset_dir>/<mesh_folder>/obj_XXXXXX.ply. Throws std::invalid_argument for an unknown
  // option key or a bad value, InputError when the model folder, model.json or a mesh is bad,
  // and for detections of objects the model does not have.
  void Configure(const RunnerConfig& config) override;
  // Reads the image (rgb PNG, or gray TIFF as 3 channels) and runs every detection.
  ImageResult Run(const ImageRequest& request) override;

  // Lower-level entry points (tests, benchmarks).
  void Load(const std::filesystem::path& model_dir, const std::filesystem::path& dataset_dir,
            const MrcNetOptions& options);
  // bgr: 3-channel float image, values 0..255, channels B, G, R.
  MrcNetDetectionResult RunDetection(const FloatImage& bgr, const Eigen::Matrix3d& K,
                                     const Detection& detection, bool keep_logits = false);
  const MrcNetModelInfo& model_info() const;
  // Renders the classified pose of a crop as stage 2 sees it (grey, box map).
  const ShadedRenderer& renderer() const { return renderer_; }

 private:
  void EnsureObject(int obj_id);

  MrcNetOptions options_;
  FovMode fov_mode_ = FovMode::kOfficial;
  bool persp_correction_ = true;
  std::filesystem::path dataset_dir_;
  std::unique_ptr<MrcNetNetworks> nets_;
  std::unique_ptr<So3Grid> grid_;
  ShadedRenderer renderer_;
};

// The options of a run: config.tta, config.threads and config.options (backend, fov_mode,
// persp_correction, stage). Throws std::invalid_argument for an unknown key ("runner mrcnet:
// unknown option 'foo' (known: backend, fov_mode, persp_correction, stage)") or a bad value.
MrcNetOptions ParseMrcNetOptions(const RunnerConfig& config);

// LoadBgrImage (the test image as BGR float): crop.h.

}  // namespace bopeval

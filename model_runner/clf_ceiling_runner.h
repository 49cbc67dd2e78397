// The `clf-ceiling` runner: the "classification ceiling" of MRC-Net, no network. For every
// detection it outputs the best pose a perfect stage-1 classifier could output (what
// `--runner mrcnet --option stage=1` would give with perfect logits), from the ground truth:
//
// * GT instance: of the detection's object in the image (scene_gt.json, scene_gt_info.json of
//   the scene folder two levels above ImageRequest::image_path), the one whose bbox_visib has
//   the highest IoU with the detection box (first gt_id on ties); none with IoU > 0 (or a
//   detection box under one pixel) -> no estimate for the detection.
// * Rotation: the bin of the SO(3) grid (model_runner/mrcnet/so3_grid.h) nearest to the GT as
//   the soft rotation labels of spec data_specs/mrcnet_inference.md §8 measure it (the frame
//   of crop k = 0, i.e. the real camera): for each bin k the symmetry S = (R_s, t_s)
//   (symmetry/symmetry.h, bop_toolkit's discretisation with max_sym_disc_step 0.01) that
//   maximises tr(Sigma R_k^T R_gt R_s), Sigma = the second-moment matrix of all mesh vertices
//   (the official utils.top_matched_pose), then
//     d_k = mean_v || R_gt (R_s v + t_s) - R_k v ||
//   over the mesh vertices (a deterministic subsample of at most kClfCeilingMaxVertices: every
//   ceil(N / 1000)-th vertex in file order); the output is the bin with the smallest d_k (first
//   on ties). The GT translation is common to both poses, as in the official labels, so a
//   symmetry with t_s != 0 (an off-origin axis) leaves d_k = |t_s| > 0 at the bin R_gt R_s.
// * Translation: the SITE code (spec §5) of the GT translation in the crop of the detection box
//   (MakeCropBox / MakeCropGeometry with k = 0 and crop size S, as the mrcnet runner), quantised
//   to its xy cell (cells x cells over tau in [-0.5, 0.5), clamped to the grid) and depth bin
//   (clamped), decoded at the cell and bin centres.
//
// Score = the detection score. The per-image time is the measured wall time (the driver's).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "model_runner/mrcnet/rotation_labels.h"
#include "model_runner/mrcnet/site.h"
#include "model_runner/mrcnet/so3_grid.h"
#include "model_runner/runner.h"

namespace bopeval {

inline constexpr int kClfCeilingMaxVertices = 1000;

// The classifier's grids: options K, input_size, xy_cells, depth_bins, depth_range, or an
// MRC-Net export's model.json (num_rotation_bins, input_size, xy_cells, depth_bins,
// depth_range, mesh_folder).
struct ClfCeilingSettings {
  int num_rotation_bins = 4608;  // K
  int input_size = kMrcCropSize;
  int xy_cells = kMrcXyCells;  // per side
  int depth_bins = kMrcDepthBins;
  DepthRange depth_range;
  std::string mesh_folder = "models";  // <dataset_dir>/<mesh_folder>/obj_XXXXXX.ply
};

// config.options: K=576|1944|4608 (any HEALPix x Hopf grid size; default 4608),
// input_size (default 256), xy_cells (default input_size / 4), depth_bins (default 1000),
// depth_range=near,far (default the dataset's, DepthRangeForDataset). With config.model (an
// MRC-Net export folder) everything comes from its model.json and these options are an error.
// Throws std::invalid_argument for an unknown key or a bad value ("runner clf-ceiling: ..."),
// InputError for a bad model.json or one exported for another dataset.
ClfCeilingSettings ParseClfCeilingSettings(const RunnerConfig& config);

// The quantised translation of one GT translation in one crop (K_roi, crop size S).
struct QuantizedTranslation {
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();  // EncodeSite of the GT
  int xy_cell = 0;                                // row * cells + col
  int depth_bin = 0;
  Eigen::Vector3d tau_q = Eigen::Vector3d::Zero();  // cell and bin centres
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // DecodeSite(tau_q), mm
};
QuantizedTranslation QuantizeTranslation(const Eigen::Vector3d& t_gt, const Eigen::Matrix3d& K_roi,
                                         const ClfCeilingSettings& settings);

class ClfCeilingRunner : public PoseRunner {
 public:
  ClfCeilingRunner();
  ~ClfCeilingRunner() override;

  // Settings (ParseClfCeilingSettings), the grid, and per object of the detections its mesh
  // (<dataset_dir>/<mesh_folder>/obj_XXXXXX.ply) and models_info entry
  // (<dataset_dir>/<mesh_folder>/models_info.json, else models_eval/models_info.json).
  void Configure(const RunnerConfig& config) override;
  // Reads the image size (PNG header, else the whole image), the scene's GT files (cached per
  // scene) and outputs one estimate per detection with a GT match.
  ImageResult Run(const ImageRequest& request) override;

  const ClfCeilingSettings& settings() const { return settings_; }

 private:
  struct SceneFiles {
    SceneGt gt;
    SceneGtInfo info;
  };
  const SceneFiles& Scene(const std::filesystem::path& scene_dir);

  ClfCeilingSettings settings_;
  std::unique_ptr<So3Grid> grid_;
  std::map<int, std::unique_ptr<SymmetricBinQuantizer>> objects_;
  std::map<std::filesystem::path, SceneFiles> scenes_;
};

// Width and height of an image file: from the IHDR chunk of a PNG, else by decoding it
// (OpenCV). Throws InputError naming the file when it is missing or unreadable.
std::pair<int, int> ImageFileSize(const std::filesystem::path& path);

// IoU of two [x, y, w, h] boxes as continuous rectangles; 0 when either is empty.
double BoxIou(const std::array<double, 4>& a, const std::array<double, 4>& b);

}  // namespace bopeval

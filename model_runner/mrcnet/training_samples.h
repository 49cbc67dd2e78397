// Training samples for MRC-Net (model_runner/mrcnet/train/train_mrcnet.py): every GT instance
// of a BOP split (e.g. the train_pbr split of `bopeval synth --random-appearance`) cut into the
// four in-plane-rotated crops exactly as the runner cuts them at inference (crop.h: box, warp,
// box channel, fov vector), with everything the losses need:
//
//   OUT/img4.npy      uint8  (N, 4, 4, S, S)   crop k of instance n: B, G, R (0..255), box map
//                                              (0/255)
//   OUT/mask.npy      uint8  (N, 4, S/4, S/4)  visible mask (mask_visib) on the xy-cell grid
//   OUT/fov.npy       f32    (N, 4, 3)         stage-1 perspective vector (fov_mode)
//   OUT/tau.npy       f32    (N, 4, 3)         GT (tau_x, tau_y, tau_z) in crop k (spec §5)
//   OUT/rot_label.npy uint8  (N, 4, K)         symmetry-aware soft rotation labels x 255
//                                              (rotation_labels.h)
//   OUT/rot_nearest.npy i32  (N, 4)            the nearest bin (the hard label)
//   OUT/render4.npy   uint8  (N, 4, 4, S, S)   stage-2 input: the shaded render (x 255) of a
//                                              classified pose near the GT, and its box map
//   OUT/fov2.npy      f32    (N, 4, 3)         stage-2 perspective vector of that pose
//   OUT/tau0.npy      f32    (N, 4, 3)         the bin centres the render was made at
//   OUT/tau_reg.npy   f32    (N, 4, 3)         tau of the symmetric GT closest to the render's
//                                              rotation (the regression target is tau_reg-tau0)
//   OUT/delta_R.npy   f32    (N, 4, 3, 3)      residual rotation target: R_gt R_s R0^T
//   OUT/obj_index.npy i32    (N,)              decoder index of the instance's object
//   OUT/samples.json  the options, counts, object list
//
// The classified pose of a render: with probability 1/2 the nearest bin, else one of the
// next 7 nearest; the xy cell and depth bin of the GT tau plus Gaussian noise of half a cell
// and one bin. The box is bbox_visib with corner jitter (like `bopeval synth` detections).
// Same options, same bytes, whatever the thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/rotation_labels.h"
#include "model_runner/mrcnet/site.h"

namespace bopeval {

struct MrcNetSampleOptions {
  std::filesystem::path dataset_dir;  // a BOP dataset folder (models/, models_eval/, SPLIT/)
  std::string split = "train_pbr";
  std::string mesh_folder = "models";  // meshes for the renders and labels
  int input_size = 64;                 // S: crop side (multiple of 32)
  int xy_cells = 16;                   // per side: S / 4 (the network's mask resolution)
  int depth_bins = 200;
  DepthRange depth_range{0.2, 5.0};  // tau_z range of the depth bins
  int num_rotation_bins = 576;       // K: 576, 1944, 4608, ...
  FovMode fov_mode = FovMode::kTraining;
  std::vector<int> obj_ids;      // decoder index = position; empty: every object of models_info
  double min_visib_fract = 0.2;  // instances less visible are skipped
  double box_jitter = 0.04;      // sigma of the box corner jitter, fraction of the box size
  std::uint64_t seed = 1;
  int max_vertices = kRotationLabelMaxVertices;  // vertices of the rotation labels' d_k
  bool quiet = false;
  // Throws std::invalid_argument for inconsistent sizes.
  void Check() const;
};

struct MrcNetSampleSummary {
  int num_instances = 0;
  int num_images = 0;
  std::vector<int> obj_ids;
};

// Reads SPLIT/*/scene_gt.json, scene_gt_info.json, scene_camera.json, rgb/, mask_visib/ and the
// meshes; writes OUT (created; files replaced atomically). Throws InputError for bad files.
MrcNetSampleSummary WriteMrcNetTrainingSamples(const MrcNetSampleOptions& options,
                                               const std::filesystem::path& out_dir);

}  // namespace bopeval

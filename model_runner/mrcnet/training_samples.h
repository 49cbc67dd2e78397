// Training samples for MRC-Net (model_runner/mrcnet/train/train_mrcnet.py): every GT instance
// of a BOP split (e.g. the train_pbr split of `bopeval synth --random-appearance`, or a BOP
// dataset's own train_pbr) cut into the four in-plane-rotated crops exactly as the runner cuts
// them at inference (crop.h: box, warp, box channel, fov vector), with everything the losses
// need. MrcNetSampler makes one instance's sample on the fly (the Python module's
// bopeval.MrcNetSampler, model_runner/mrcnet/train/bop_samples.py); WriteMrcNetTrainingSamples
// (`bopeval mrcnet-samples`) writes every instance's through the same code:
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
// Each instance's random stream is a function of (seed, scene_id, im_id, gt_id) only: same
// options, same bytes, whatever the thread count, and MrcNetSampler::Make(i, seed) is row i
// of the files written with that seed.
//
// Split layout: SPLIT/<scene:06d>/scene_gt.json, scene_gt_info.json (bbox_visib, visib_fract:
// `bopeval gt-info` makes it), scene_camera.json, rgb/<im:06d>.png or .jpg (BOP's train_pbr of
// LM-O, YCB-V and T-LESS are JPEG), mask_visib/<im:06d>_<gt:06d>.png; meshes
// MESH_FOLDER/obj_<id:06d>.ply; models_info.json from models_eval/, else MESH_FOLDER/, else
// models/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dataset/json_io.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/rotation_labels.h"
#include "model_runner/mrcnet/site.h"

namespace bopeval {

struct MrcNetSampleOptions {
  std::filesystem::path dataset_dir;  // a BOP dataset folder (models/, models_eval/, SPLIT/)
  std::string split = "train_pbr";
  std::string mesh_folder = "models";  // meshes for the renders and labels (T-LESS: models_cad)
  int input_size = 64;                 // S: crop side (multiple of 32)
  int xy_cells = 16;                   // per side: S / 4 (the network's mask resolution)
  int depth_bins = 200;
  DepthRange depth_range{0.2, 5.0};  // tau_z range of the depth bins
  int num_rotation_bins = 576;       // K: a HEALPix x Hopf grid size (576, 1944, 4608, ...)
  FovMode fov_mode = FovMode::kTraining;
  std::vector<int> obj_ids;      // decoder index = position; empty: every object of models_info
  double min_visib_fract = 0.2;  // instances less visible are skipped
  double box_jitter = 0.04;      // sigma of the box corner jitter, fraction of the box size
  std::uint64_t seed = 1;        // WriteMrcNetTrainingSamples only (Make takes its seed)
  int max_vertices = kRotationLabelMaxVertices;  // vertices of the rotation labels' d_k
  bool quiet = false;
  // Throws std::invalid_argument for inconsistent sizes or a K no grid has.
  void Check() const;
};

// One instance's four crops, in the layout of one row of the npy files.
struct MrcNetSample {
  std::vector<std::uint8_t> img4;                    // 4 x 4 x S x S
  std::vector<std::uint8_t> render4;                 // 4 x 4 x S x S
  std::vector<std::uint8_t> mask;                    // 4 x C x C
  std::vector<std::uint8_t> rot_label;               // 4 x K
  std::vector<float> fov, tau, fov2, tau0, tau_reg;  // 4 x 3 each
  std::vector<float> delta_R;                        // 4 x 3 x 3
  std::vector<std::int32_t> rot_nearest;             // 4
  int obj_index = 0;
};

struct MrcNetInstanceRef {
  int scene_id = 0, im_id = 0, gt_id = 0;
  int obj_index = 0;  // decoder index: position of the object in obj_ids()
};

// Loads models_info, the meshes, the label quantisers, the renderer and the instance list of
// the split once; Make is const and thread-safe (reads the image and mask of one instance).
// Throws std::invalid_argument for bad options, InputError for bad or missing files (a split
// without scene_gt_info.json, an object of obj_ids not in models_info or without any instance
// visible enough in the split, no instance at all).
class MrcNetSampler {
 public:
  explicit MrcNetSampler(const MrcNetSampleOptions& options);
  ~MrcNetSampler();
  MrcNetSampler(const MrcNetSampler&) = delete;
  MrcNetSampler& operator=(const MrcNetSampler&) = delete;

  int num_instances() const;
  int num_images() const;                          // images with at least one instance
  const MrcNetInstanceRef& instance(int i) const;  // 0 <= i < num_instances()
  const std::vector<int>& obj_ids() const;         // decoder order
  const MrcNetSampleOptions& options() const;
  int num_rotation_bins() const;

  // Instance i's sample with the random stream of (seed, scene_id, im_id, gt_id). Throws
  // std::out_of_range for a bad i, InputError for a missing or bad rgb / mask_visib image.
  MrcNetSample Make(int i, std::uint64_t seed) const;
  // The samples of every instance of image j (0 <= j < num_images()), in instance order,
  // reading the image once: Make of each of them.
  std::vector<MrcNetSample> MakeImage(int j, std::uint64_t seed) const;
  // What samples.json holds: the options, counts and object list; with `seed`, the seed too
  // (as the writer writes it).
  Json Meta(std::optional<std::uint64_t> seed = std::nullopt) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct MrcNetSampleSummary {
  int num_instances = 0;
  int num_images = 0;
  std::vector<int> obj_ids;
};

// Reads SPLIT/*/scene_gt.json, scene_gt_info.json, scene_camera.json, rgb/, mask_visib/ and the
// meshes; writes OUT (created; files replaced atomically), nothing when the input is bad.
// Throws InputError for bad files.
MrcNetSampleSummary WriteMrcNetTrainingSamples(const MrcNetSampleOptions& options,
                                               const std::filesystem::path& out_dir);

}  // namespace bopeval

// A synthetic BOP dataset with ground truth, predictions and detections (GitHub issue #3).
//
// WriteSynthDataset renders procedural objects (synth/procedural_mesh.h: a cup with a
// continuous symmetry about an off-origin axis, an off-centre box with 3 discrete symmetries,
// a cylinder with continuous + flip symmetry, 3 asymmetric shapes) into scenes with
// occlusion, truncation and repeated objects, in front of a tilted background plane, and
// writes a BOP-format dataset:
//
//   <out>/<dataset>/camera.json, test_targets_bop19.json, test_targets_bop24.json,
//     bopeval_synth.json (the options and counts; marks the folder as generated),
//     models/ and models_eval/ (obj_XXXXXX.ply, models_info.json),
//     <split>/<scene_id:06d>/scene_camera.json, scene_gt.json, scene_gt_info.json,
//       depth/ (16-bit PNG: the composed scene with Gaussian noise and holes),
//       rgb/ (shaded colour PNG), mask/, mask_visib/ (annotate/gt_info.h).
//
// WriteSynthPredictions writes a BOP'19 results CSV derived from the ground truth with
// controlled errors, and a labels JSON saying what each row is; WriteSynthDetections writes
// BOP'22 default detections from the visible GT boxes and masks.
//
// Everything is a function of the seeds: the random numbers come from std::mt19937_64
// through fixed formulas (synth/synth_random.h), each image has its own stream, and the
// output bytes do not depend on the number of threads (tbb::global_control).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/dataset_params.h"
#include "synth/procedural_mesh.h"

namespace bopeval {

struct SynthOptions {
  std::uint64_t seed = 1;
  int num_objects = 6;  // obj_ids 1..num_objects (synth/procedural_mesh.h SynthShapeOf)
  int num_scenes = 4;   // scene_ids 1..num_scenes
  int images_per_scene = 5;
  int width = 640;
  int height = 480;
  std::string split = "test";
  // Object instances per image (uniform in [min, max]; placement may drop one that does
  // not fit).
  int min_instances = 2;
  int max_instances = 5;
  // Nominal intrinsics (camera.json); each scene jitters fx, fy by up to 2 % and the
  // principal point by up to 8 px.
  double fx = 572.0;
  double fy = 572.0;
  // depth_scale of scene i is depth_scales[(i - 1) % size] (BOP uses 1.0 and 0.1).
  std::vector<double> depth_scales = {1.0, 0.1};
  // Probabilities per instance (after the first): placed in front of an earlier instance,
  // cut by the image border, an object that is already in the image.
  double occlusion_prob = 0.45;
  double truncation_prob = 0.2;
  double repeat_prob = 0.35;
  // Depth sensor model: sigma = depth_noise_sigma + depth_noise_quadratic * z^2 (mm), a
  // fraction of isolated missing pixels, up to hole_blobs elliptic holes per image, and
  // missing pixels at depth discontinuities (> 20 mm) with probability edge_dropout.
  double depth_noise_sigma = 0.8;
  double depth_noise_quadratic = 1.5e-6;
  double hole_pixel_fraction = 0.01;
  int hole_blobs = 5;
  double edge_dropout = 0.5;
  // Visibility tolerance of scene_gt_info / mask_visib (bop_toolkit's calc_gt_info: 15 mm).
  double gt_info_delta = 15.0;
  bool write_rgb = true;
  bool write_masks = true;
  // Training-data appearance (a train_pbr-like split): per image a random light direction and
  // strength, a random background (plane colour, checker size and contrast, or a flat colour)
  // and a random brightness and tint of each object instance, from a stream of its own (off:
  // the per-scene light and grey checker of a test split, byte for byte as before).
  bool random_appearance = false;
  // Object orientations: "uniform" (uniform over SO(3)) or "resting" (as in LM-O or YCB-V:
  // every object upright on a table, its model +z along the table normal with up to
  // resting_tilt_deg of tilt, any turn about the normal; per image the camera looks at the
  // table from an elevation in [resting_elevation_deg[0], [1]] above it, its image up along the
  // table's up to within resting_roll_deg, and the background plane is that table).
  std::string poses = "uniform";
  double resting_elevation_deg[2] = {25.0, 85.0};
  double resting_roll_deg = 15.0;
  double resting_tilt_deg = 5.0;
  // Throws std::invalid_argument for an unknown poses value or ranges out of order.
  void Check() const;
};

// What WriteSynthDataset wrote, and how to evaluate it.
struct SynthDatasetInfo {
  std::filesystem::path dataset_dir;
  std::string dataset_name;
  std::string split;
  int width = 0, height = 0;
  double vsd_delta = 15.0;
  std::vector<int> obj_ids;
  std::vector<int> symmetric_obj_ids;  // objects with declared symmetries
  std::vector<int> scene_ids;
  int num_images = 0;
  int num_instances = 0;         // GT instances
  int num_targets = 0;           // test_targets_bop19.json entries
  int num_target_instances = 0;  // sum of inst_count (instances with visib_fract >= 0.1)
  // The table entry a dataset of this name needs (im size, VSD delta, obj/scene/symmetric
  // ids) as overrides for GetDatasetParams / LoadDatasetData / RunEval.
  DatasetOverrides Overrides() const;
};

// The objects of a synthetic dataset: MakeSynthObject(1..num_objects).
std::vector<SynthObject> MakeSynthObjects(int num_objects);
// Ids among 1..num_objects that have declared symmetries (cup, box, cylinder kinds).
std::vector<int> SynthSymmetricObjIds(int num_objects);

// Writes <out_datasets_path>/<dataset_name>/. An existing folder is replaced only when it
// holds bopeval_synth.json (made by a previous run); any other non-empty folder is an error
// (std::invalid_argument), so a real dataset is never overwritten.
SynthDatasetInfo WriteSynthDataset(const std::filesystem::path& out_datasets_path,
                                   const std::string& dataset_name,
                                   const SynthOptions& options = {});

struct SynthNoiseLevel {
  double rot_deg = 1.0;   // sigma of the rotation error angle
  double trans_mm = 3.0;  // sigma of the translation error length
  double weight = 1.0;    // relative frequency
};

struct SynthPredictionOptions {
  std::uint64_t seed = 1;
  std::string method = "synth";  // the results file is <method>_<dataset>-<split>.csv
  std::string split = "test";
  // Per GT instance with visib_fract >= 0.1: no estimate (a miss) ...
  double miss_prob = 0.12;
  // ... else one estimate: a gross error (random rotation, far translation or a 180 degree
  // flip), for symmetric objects a symmetric-equivalent pose (GT composed with a random
  // symmetry, plus noise), or GT plus noise of one of noise_levels; then possibly a
  // duplicate with more noise.
  double gross_prob = 0.06;
  double symmetric_prob = 0.5;
  double duplicate_prob = 0.12;
  std::vector<SynthNoiseLevel> noise_levels = {
      {0.3, 1.0, 3.0}, {1.5, 4.0, 3.0}, {4.0, 12.0, 2.0}, {10.0, 30.0, 1.0}};
  // Estimates for GT instances below 10 % visibility (not targets; low scores).
  double low_visib_estimate_prob = 0.3;
  // Per image: a false positive of an object in the image (wrong position) and of an
  // object absent from the image.
  double fp_present_prob = 0.3;
  double fp_absent_prob = 0.4;
};

struct SynthPredictionFiles {
  std::filesystem::path csv;     // <out_dir>/<method>_<dataset>-<split>.csv
  std::filesystem::path labels;  // <out_dir>/<method>_<dataset>-<split>.labels.json
  int num_rows = 0;
  int num_misses = 0;  // visible GT instances without an estimate
  std::map<std::string, int> kind_counts;
};

// Reads <datasets_path>/<dataset_name>/ (models_eval/models_info.json, test_targets_bop19.json,
// the target scenes' scene_gt, scene_gt_info, scene_camera) and writes the CSV (rows in a
// seeded random order; the time column is the same for all rows of an image) and the labels
// file: one entry per CSV row, in the same order, with kind (noisy_gt, symmetric_equivalent,
// gross_random_rotation, gross_far, gross_flip180, false_positive_present_object,
// false_positive_absent_object), scene_id, im_id, obj_id, score and, for rows derived from
// a GT instance, gt_id, gt_visib_fract, noise_deg, noise_mm, nth_estimate_of_gt.
// Works on any BOP dataset with those files.
SynthPredictionFiles WriteSynthPredictions(const std::filesystem::path& datasets_path,
                                           const std::string& dataset_name,
                                           const std::filesystem::path& out_dir,
                                           const SynthPredictionOptions& options = {});

struct SynthDetectionOptions {
  std::uint64_t seed = 1;
  std::string method = "synth";  // the file is <method>_<dataset>-<split>.json
  std::string split = "test";
  double miss_prob = 0.05;       // per visible instance (0.5 more below 10 % visibility)
  double bbox_jitter = 0.04;     // sigma of box corner jitter, fraction of the box size
  double false_per_image = 0.5;  // probability of one false detection per image
  bool segmentation = true;      // COCO uncompressed RLE of mask_visib
};

struct SynthDetectionFile {
  std::filesystem::path path;
  int num_detections = 0;
  int num_false = 0;
};

// BOP'22 default-detections JSON (as detections_bop22_default/*.json) for the images of
// test_targets_bop19.json: one detection per GT instance with visible pixels (bbox_visib
// jittered, score rising with visib_fract, mask_visib as RLE), a few false detections, one
// time per image; within an image sorted by decreasing score.
SynthDetectionFile WriteSynthDetections(const std::filesystem::path& datasets_path,
                                        const std::string& dataset_name,
                                        const std::filesystem::path& out_dir,
                                        const SynthDetectionOptions& options = {});

struct SynthCocoOptions {
  std::uint64_t seed = 1;
  std::string method = "synth";  // the file is <method>_<dataset>-<split>_coco.json
  std::string split = "test";
  double miss_prob = 0.08;         // per visible instance (0.4 more below 10 % visibility)
  int max_shift_px = 3;            // the mask is moved by up to this many pixels
  double wrong_class_prob = 0.04;  // category_id of a random object
  double duplicate_prob = 0.12;    // a second, lower-scored result of the same instance
  double false_per_image = 0.5;    // probability of one rectangle where no object is
};

struct SynthCocoFile {
  std::filesystem::path path;
  int num_results = 0;
  int num_duplicates = 0;
  int num_false = 0;
};

// COCO results of BOP's 2D tasks (synth/synth_coco.cc; data_specs/coco_files.md) for the images
// of test_targets_bop19.json: per GT instance with visible pixels (less a few misses) its
// mask_visib moved by up to max_shift_px and grown or shrunk by a pixel, as compressed RLE, with
// the box of that mask jittered (0.1 px grid), score on a 0.01 grid (ties), sometimes the wrong
// category or a duplicate; a false rectangle in some images; one time per image. Readable by
// `bopeval coco` and by bop_toolkit's eval_bop22_coco.py, for bbox and segm.
SynthCocoFile WriteSynthCocoResults(const std::filesystem::path& datasets_path,
                                    const std::string& dataset_name,
                                    const std::filesystem::path& out_dir,
                                    const SynthCocoOptions& options = {});

}  // namespace bopeval

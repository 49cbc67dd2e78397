// An exported MRC-Net (model_runner/mrcnet/export/export_mrcnet.py): model.json and the ONNX
// graphs, run through OpenCV 4.6 dnn.
//
// model.json: {"format": "bopeval-mrcnet", "version": 1, "dataset": "lmo",
//   "layout": "split" | "monolithic", "num_rotation_bins": 4608, "input_size": 256,
//   "depth_bins": 1000, "xy_cells": 64, "depth_range": [near, far], "batch_sizes": [1, 4],
//   "fov_mode": "official" | "training", "persp_correction": true | false,
//   "mesh_folder": "models",
//   "objects": [{"obj_id": 1, "decoder_index": 0}, ...]}
// Files, N = batch size: monolithic: stage1_obj{obj:06d}_b{N}.onnx, stage2_obj{obj:06d}_b{N}.onnx;
// split: encoder_b{N}.onnx, decoder_obj{obj:06d}_b{N}.onnx, heads1_b{N}.onnx, stage2_b{N}.onnx.
// Optional "torchscript": [file names]: TorchScript traces of the split graphs (same stems,
// .pt), run through libtorch with backend torch (only when built with BOPEVAL_WITH_TORCH).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/site.h"

namespace bopeval {

struct MrcNetModelInfo {
  std::filesystem::path dir;
  std::filesystem::path json_path;
  std::string dataset;
  std::string layout = "split";
  int num_rotation_bins = 4608;
  int input_size = 256;
  int depth_bins = 1000;
  int xy_cells = 64;
  DepthRange depth_range;
  std::vector<int> batch_sizes;
  FovMode fov_mode = FovMode::kOfficial;
  // "persp_correction" (optional, default true): false = the model was trained without
  // perspective correction, i.e. with zeros for the stage-1 fov and the stage-2 fov2 vectors.
  bool persp_correction = true;
  std::string mesh_folder = "models";
  std::map<int, int> decoder_index;            // obj_id -> decoder index
  std::vector<std::string> torchscript_files;  // "torchscript" (optional)

  bool HasBatch(int n) const;
};

// Reads and validates DIR/model.json. Throws InputError naming the file and the field.
MrcNetModelInfo LoadMrcNetModelInfo(const std::filesystem::path& dir);

// Network outputs of one stage-1 call, N = batch rows.
struct Stage1Output {
  int batch = 0;
  std::vector<float> rot_logits, z_logits, xy_logits;  // N x K, N x depth_bins, N x cells^2
  struct Blobs;                                        // feat_x4/x8/x16 (OpenCV)
  std::shared_ptr<Blobs> features;
};

struct Stage2Output {
  std::vector<float> rot6d;   // N x 6
  std::vector<float> z_res;   // N
  std::vector<float> xy_res;  // N x 2
};

enum class MrcNetBackend { kOpenCv, kTorch };

// "opencv" | "torch"; throws InputError (field "backend") for anything else.
MrcNetBackend ParseMrcNetBackend(const std::string& name);
// Whether this build has the libtorch backend (BOPEVAL_WITH_TORCH and libtorch found).
bool MrcNetTorchBackendAvailable();

// The ONNX graphs (or, with MrcNetBackend::kTorch, the TorchScript traces) of one model
// folder, loaded on first use (per object and batch size).
class MrcNetNetworks {
 public:
  // Throws InputError for kTorch when this build has no libtorch, the layout is not split or
  // model.json has no "torchscript" list.
  explicit MrcNetNetworks(MrcNetModelInfo info, int threads = 0,
                          MrcNetBackend backend = MrcNetBackend::kOpenCv);
  ~MrcNetNetworks();
  MrcNetNetworks(const MrcNetNetworks&) = delete;
  MrcNetNetworks& operator=(const MrcNetNetworks&) = delete;

  const MrcNetModelInfo& info() const { return info_; }

  // Loads (and checks) every graph needed for obj_id at batch n (only the stage-1 graphs when
  // stage2 is false). Throws InputError naming a missing or unreadable ONNX file.
  void Preload(int obj_id, int n, bool stage2 = true);

  // img4: N x 4 x S x S planar, fov: N x 3. Throws InputError when the outputs do not have
  // the model.json sizes (num_rotation_bins, depth_bins, xy_cells).
  Stage1Output Stage1(int obj_id, int n, const std::vector<float>& img4,
                      const std::vector<float>& fov);
  // render4: N x 4 x S x S, fov2: N x 3; features from Stage1 of the same batch.
  Stage2Output Stage2(int obj_id, int n, const Stage1Output& stage1,
                      const std::vector<float>& render4, const std::vector<float>& fov2);

 private:
  struct Impl;
  MrcNetModelInfo info_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bopeval

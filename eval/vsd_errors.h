// VSD errors for the errors stage, with the reference's sphere precheck; a bridge between the
// errors stage and metrics/vsd.h. ComputeImageVsdErrors does one image: each GT instance and
// each estimate is rendered once (when some pair passes the precheck) and the test depth is
// decoded only for the rows the pairs' boxes need.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "core/pose.h"
#include "dataset/image.h"
#include "metrics/vsd.h"
#include "render/renderer.h"

namespace bopeval {

DepthPatch RenderGtForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_gt,
                          const Eigen::Matrix3d& K, int width, int height);

// One pair; same values as ComputeImageVsdErrors.
std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                     const DepthPatch& gt_render, const Eigen::Matrix3d& K,
                                     const DepthImage& depth, double delta,
                                     const std::vector<double>& taus, bool normalized_by_diameter);

// The VSD pairs of one image: every estimate against the GT instances listed with it (of the
// same object). Poses are referenced, not copied: they must outlive the call.
struct VsdImageJob {
  struct Gt {
    int obj_id = 0;
    const Pose* cam_from_model = nullptr;
  };
  struct Est {
    int obj_id = 0;
    const Pose* cam_from_model = nullptr;
    double diameter = 0.0;
    std::vector<int> gts;  // indices into VsdImageJob::gts
  };
  const Renderer* renderer = nullptr;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  int width = 0, height = 0;  // render size = the expected depth image size (0: not checked)
  std::filesystem::path depth_path;
  double depth_scale = 1.0;
  VsdParams params;
  std::vector<Gt> gts;
  std::vector<Est> ests;
};

// Thread CPU seconds and counts per part, summed over calls (for bench/bench_vsd).
struct VsdPartTimes {
  double decode = 0, gt_render = 0, est_render = 0, vsd = 0;
  long images = 0, pairs = 0, gt_renders = 0, est_renders = 0, depth_rows = 0;
};

// errors[e][k]: the VSD values (one per tau) of ests[e] against gts[ests[e].gts[k]], the same
// as ComputeVsdErrors on that pair. Runs on the calling thread only. Throws InputError for a
// missing or broken depth image (its header is always read).
std::vector<std::vector<std::vector<double>>> ComputeImageVsdErrors(const VsdImageJob& job,
                                                                    VsdPartTimes* times = nullptr);

}  // namespace bopeval

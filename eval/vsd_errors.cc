#include "eval/vsd_errors.h"

#include "metrics/vsd.h"

namespace bopeval {
namespace {
RenderOptions SingleThreaded() {
  RenderOptions ro;
  ro.parallel = false;  // the errors stage runs estimates in parallel
  return ro;
}
}  // namespace

DepthPatch RenderGtForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_gt,
                          const Eigen::Matrix3d& K, int width, int height) {
  return RenderForVsd(renderer, obj_id, cam_from_model_gt, K, width, height, SingleThreaded());
}

std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                     const DepthPatch& gt_render, const Eigen::Matrix3d& K,
                                     const DepthImage& depth, double delta,
                                     const std::vector<double>& taus, bool normalized_by_diameter) {
  VsdParams p;
  p.delta = delta;
  p.taus = taus;
  p.normalized_by_diameter = normalized_by_diameter;
  return VsdWithGtRender(renderer, obj_id, cam_from_model_est, cam_from_model_gt, gt_render, depth,
                         K, diameter, p, SingleThreaded());
}

}  // namespace bopeval

// VSD errors of one estimate-GT pair with the reference's sphere precheck;
// a thin bridge between the errors stage and metrics/vsd.h. The GT render is
// made once per GT instance (RenderGtForVsd) and reused for its estimates.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "dataset/image.h"
#include "render/renderer.h"

namespace bopeval {

DepthPatch RenderGtForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_gt,
                          const Eigen::Matrix3d& K, int width, int height);

std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                     const DepthPatch& gt_render, const Eigen::Matrix3d& K,
                                     const DepthImage& depth, double delta,
                                     const std::vector<double>& taus, bool normalized_by_diameter);

}  // namespace bopeval

// VSD errors of one estimate-GT pair with the reference's sphere precheck;
// a thin bridge between the errors stage and metrics/vsd.h.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dataset/image.h"

namespace bopeval {

class Renderer;

std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Eigen::Matrix3d& R_e, const Eigen::Vector3d& t_e,
                                     const Eigen::Matrix3d& R_g, const Eigen::Vector3d& t_g,
                                     const Eigen::Matrix3d& K, const DepthImage& depth,
                                     double delta, const std::vector<double>& taus,
                                     bool normalized_by_diameter);

}  // namespace bopeval

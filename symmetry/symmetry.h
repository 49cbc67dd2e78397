// Symmetry transformations of an object, exactly as bop_toolkit's
// misc.get_symmetry_transformations builds them (spec §2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dataset/model.h"

namespace bopeval {

// model_from_model_sym: x = R * x_sym + t.
struct SymTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct SymmetryOptions {
  double max_sym_disc_step = 0.01;  // rad; continuous symmetries get ceil(pi / step) samples
};

// Identity first, then the discrete symmetries in file order; each combined
// with every sample of the continuous symmetries (outer loop discrete).
std::vector<SymTransform> SymmetryTransformations(const ModelInfo& info,
                                                  const SymmetryOptions& opt = {});

// Symmetric GT pose: R_g * R_s, R_g * t_s + t_g.
inline SymTransform ApplySymmetry(const Eigen::Matrix3d& R_g, const Eigen::Vector3d& t_g,
                                  const SymTransform& s) {
  return {R_g * s.R, R_g * s.t + t_g};
}

}  // namespace bopeval

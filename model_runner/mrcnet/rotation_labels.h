// Symmetry-aware distances between a GT rotation and every bin of the SO(3) grid: the rotation
// soft labels of MRC-Net training (spec data_specs/mrcnet_inference.md §8, shared/specs
// mrcnet.md §8), also what a perfect classifier would output (the nearest bin).
//
// For GT rotation R_gt and bin k: the object symmetry s (bop_toolkit's discretisation,
// identity first) that best aligns R_gt R_s with R_k, i.e. maximises tr(Σ (R_gt R_s)^T R_k)
// with Σ the vertices' second-moment matrix (the least-squares alignment of the vertices),
// then d_k = mean over the vertices of |R_gt (R_s v + t_s) - R_k v|, and the soft label
// exp(-d_k / (0.03 diameter)).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "dataset/model.h"
#include "model_runner/mrcnet/so3_grid.h"

namespace bopeval {

struct RotationLabelModel {
  Eigen::Matrix<double, 3, Eigen::Dynamic> vertices;  // (a deterministic subsample of) the mesh
  Eigen::Matrix3d second_moment = Eigen::Matrix3d::Identity();  // Σ = sum v v^T / n
  std::vector<Pose> symmetries;                                 // model_from_model_sym
  double diameter = 0.0;
};

// Every step-th vertex so that at most max_vertices remain (all when max_vertices <= 0); the
// symmetries of SymmetryTransformations(info) (symmetry/symmetry.h).
RotationLabelModel MakeRotationLabelModel(const ObjectModel& mesh, const ModelInfo& info,
                                          int max_vertices = 1000);

struct BinDistances {
  std::vector<double> distance;  // d_k (mm), one per bin
  std::vector<int> symmetry;     // the s chosen for bin k (index into model.symmetries)
  int nearest = 0;               // argmin d_k (first on ties)
};

BinDistances SymmetryAwareBinDistances(const So3Grid& grid,
                                       const std::vector<Eigen::Matrix3d>& bin_rotations,
                                       const Eigen::Matrix3d& R_gt,
                                       const RotationLabelModel& model);

// grid.Rotation(k) for every bin.
std::vector<Eigen::Matrix3d> BinRotations(const So3Grid& grid);

// exp(-d / (sigma_fraction diameter)), sigma_fraction = 0.03 (the paper's σ).
std::vector<float> SoftRotationLabels(const BinDistances& d, double diameter,
                                      double sigma_fraction = 0.03);

}  // namespace bopeval

// Symmetry-aware distances between a GT rotation and the bins of the SO(3) grid (spec
// shared/specs/mrcnet.md §8): the rotation soft labels of MRC-Net training
// (training_samples.h) and the bin a perfect classifier would output (the clf-ceiling
// runner).
//
// For GT rotation R_gt and bin k: the object symmetry s (bop_toolkit's discretisation,
// max_sym_disc_step 0.01, identity first) that maximises tr(Σ R_k^T R_gt R_s), Σ the second
// moment of the mesh vertices (the official utils.top_matched_pose), then
// d_k = mean over the vertices of |R_gt (R_s v + t_s) - R_k v| and label_k = exp(-d_k / (0.03
// diameter)).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "dataset/model.h"
#include "model_runner/mrcnet/so3_grid.h"

namespace bopeval {

// d_k averages over every ceil(N / 1000)-th vertex (at most 1000); Σ uses all vertices.
inline constexpr int kRotationLabelMaxVertices = 1000;

// The symmetry-aware rotation quantiser of spec §8 for one object on one grid.
class SymmetricBinQuantizer {
 public:
  struct Match {
    int bin = 0;
    double distance = 0;  // d_k, mm
    int symmetry = 0;     // index into symmetries()
  };

  SymmetricBinQuantizer(const So3Grid& grid, const ObjectModel& model, const ModelInfo& info,
                        int max_vertices = kRotationLabelMaxVertices);

  // The bin with the smallest d_k (first on ties). Exact, but d_k is computed only for the bins
  // whose lower bound mean|e|^2 / max|e| (closed form) does not exceed the best d_k found.
  Match Nearest(const Eigen::Matrix3d& R_gt) const;
  // Every bin's d_k and chosen symmetry (the soft labels need all of them).
  std::vector<Match> AllBins(const Eigen::Matrix3d& R_gt) const;
  // AllBins, but d_k = +inf for the bins whose closed-form lower bound (as Nearest's) shows
  // d_k > cutoff; every other d_k exact (AllBins's value), every symmetry AllBins's. When fewer
  // than min_exact bins come out with d_k <= cutoff, AllBins itself: so the min_exact nearest
  // bins (and their order, ties by index) are always exact.
  std::vector<Match> AllBinsWithin(const Eigen::Matrix3d& R_gt, double cutoff, int min_exact) const;

  const std::vector<Pose>& symmetries() const { return symmetries_; }
  const Points3& vertices() const { return vertices_; }  // the subsample d_k averages over
  const Eigen::Matrix3d& sigma() const { return sigma_; }

 private:
  // Symmetry choice for bin k given M_s = R_gt R_s (3x3 blocks of m, one per symmetry).
  int BestSymmetry(int k, const std::vector<Eigen::Matrix3d>& m) const;
  double Distance(const Eigen::Matrix3d& delta, const Eigen::Vector3d& c) const;
  // Per bin: the symmetry, the closed-form mean squared vertex error and the lower bound of
  // d_k; m[s] = R_gt R_s, c[s] = R_gt t_s.
  struct Bounds {
    std::vector<Eigen::Matrix3d> m;
    std::vector<Eigen::Vector3d> c;
    std::vector<int> sym;
    std::vector<double> lower, mean_sq;
  };
  Bounds ComputeBounds(const Eigen::Matrix3d& R_gt) const;

  std::vector<Eigen::Matrix3d> bins_;      // R_k
  std::vector<Eigen::Matrix3d> bins_sig_;  // R_k Sigma (tr(Sigma R_k^T M) = <M, R_k Sigma>_F)
  std::vector<Pose> symmetries_;
  Eigen::Matrix3d sigma_;      // all vertices
  Points3 vertices_;           // subsample
  Eigen::Matrix3d sub_sigma_;  // subsample: sum v v^T / n
  Eigen::Vector3d sub_mean_;   // subsample mean
  double sub_radius_ = 0;      // max |v| of the subsample
};

// exp(-d_k / (sigma_fraction diameter)) per bin, sigma_fraction = 0.03 (the paper's σ).
std::vector<float> SoftRotationLabels(const std::vector<SymmetricBinQuantizer::Match>& bins,
                                      double diameter, double sigma_fraction = 0.03);

}  // namespace bopeval

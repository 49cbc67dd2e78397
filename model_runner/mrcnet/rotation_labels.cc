#include "model_runner/mrcnet/rotation_labels.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "symmetry/symmetry.h"

namespace bopeval {

SymmetricBinQuantizer::SymmetricBinQuantizer(const So3Grid& grid, const ObjectModel& model,
                                             const ModelInfo& info, int max_vertices) {
  const Points3& all = model.vertices;
  const Eigen::Index n = all.cols();
  if (n == 0) throw std::invalid_argument("SymmetricBinQuantizer: the model has no vertices");
  sigma_ = all * all.transpose() / static_cast<double>(n);
  const Eigen::Index stride = (n + max_vertices - 1) / std::max(max_vertices, 1);
  const Eigen::Index m = (n + stride - 1) / stride;
  vertices_.resize(3, m);
  for (Eigen::Index i = 0; i < m; ++i) vertices_.col(i) = all.col(i * stride);
  sub_sigma_ = vertices_ * vertices_.transpose() / static_cast<double>(m);
  sub_mean_ = vertices_.rowwise().mean();
  sub_radius_ = vertices_.colwise().norm().maxCoeff();
  symmetries_ = SymmetryTransformations(info, SymmetryOptions{0.01});
  bins_.resize(grid.num_bins());
  bins_sig_.resize(grid.num_bins());
  for (int k = 0; k < grid.num_bins(); ++k) {
    bins_[k] = grid.Rotation(k);
    bins_sig_[k] = bins_[k] * sigma_;
  }
}

int SymmetricBinQuantizer::BestSymmetry(int k, const std::vector<Eigen::Matrix3d>& m) const {
  if (m.size() == 1) return 0;
  const Eigen::Matrix3d& a = bins_sig_[k];
  int best = 0;
  double best_score = -INFINITY;
  for (size_t s = 0; s < m.size(); ++s) {
    const double score = a.cwiseProduct(m[s]).sum();  // tr(Sigma R_k^T R_gt R_s)
    if (score > best_score) {                         // first maximum on ties (torch.argmax)
      best_score = score;
      best = static_cast<int>(s);
    }
  }
  return best;
}

double SymmetricBinQuantizer::Distance(const Eigen::Matrix3d& delta,
                                       const Eigen::Vector3d& c) const {
  return ((delta * vertices_).colwise() + c).colwise().norm().mean();
}

std::vector<SymmetricBinQuantizer::Match> SymmetricBinQuantizer::AllBins(
    const Eigen::Matrix3d& R_gt) const {
  std::vector<Eigen::Matrix3d> m(symmetries_.size());
  for (size_t s = 0; s < m.size(); ++s) m[s] = R_gt * symmetries_[s].R;
  std::vector<Match> out(bins_.size());
  for (int k = 0; k < static_cast<int>(bins_.size()); ++k) {
    const int s = BestSymmetry(k, m);
    out[k] = {k, Distance(m[s] - bins_[k], R_gt * symmetries_[s].t), s};
  }
  return out;
}

SymmetricBinQuantizer::Match SymmetricBinQuantizer::Nearest(const Eigen::Matrix3d& R_gt) const {
  const int num_bins = static_cast<int>(bins_.size());
  std::vector<Eigen::Matrix3d> m(symmetries_.size());
  std::vector<Eigen::Vector3d> c(symmetries_.size());
  for (size_t s = 0; s < m.size(); ++s) {
    m[s] = R_gt * symmetries_[s].R;
    c[s] = R_gt * symmetries_[s].t;
  }
  // Per bin: the symmetry, the mean squared vertex error E (closed form over the subsample)
  // and the lower bound E / U <= mean |e| with U = |delta|_F max|v| + |c| >= max |e|.
  std::vector<int> sym(num_bins);
  std::vector<double> lower(num_bins), mean_sq(num_bins);
  int first = 0;
  for (int k = 0; k < num_bins; ++k) {
    const int s = BestSymmetry(k, m);
    const Eigen::Matrix3d delta = m[s] - bins_[k];
    const double e = std::max(0.0, (delta * sub_sigma_ * delta.transpose()).trace() +
                                       2.0 * c[s].dot(delta * sub_mean_) + c[s].squaredNorm());
    const double u = delta.norm() * sub_radius_ + c[s].norm();
    sym[k] = s;
    mean_sq[k] = e;
    lower[k] = u > 0 ? e / u : 0.0;
    if (e < mean_sq[first]) first = k;
  }
  Match best{first, Distance(m[sym[first]] - bins_[first], c[sym[first]]), sym[first]};
  for (int k = 0; k < num_bins; ++k) {
    if (k == first) continue;
    // Slack for the rounding of the closed form: pruning stays exact.
    if (lower[k] > best.distance * (1.0 + 1e-9) + 1e-12) continue;
    const double d = Distance(m[sym[k]] - bins_[k], c[sym[k]]);
    if (d < best.distance || (d == best.distance && k < best.bin)) best = {k, d, sym[k]};
  }
  return best;
}

std::vector<float> SoftRotationLabels(const std::vector<SymmetricBinQuantizer::Match>& bins,
                                      double diameter, double sigma_fraction) {
  std::vector<float> labels(bins.size());
  const double sigma = sigma_fraction * diameter;
  for (size_t k = 0; k < bins.size(); ++k)
    labels[k] = static_cast<float>(std::exp(-bins[k].distance / sigma));
  return labels;
}

}  // namespace bopeval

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

SymmetricBinQuantizer::Bounds SymmetricBinQuantizer::ComputeBounds(
    const Eigen::Matrix3d& R_gt) const {
  const int num_bins = static_cast<int>(bins_.size());
  Bounds b;
  b.m.resize(symmetries_.size());
  b.c.resize(symmetries_.size());
  for (size_t s = 0; s < b.m.size(); ++s) {
    b.m[s] = R_gt * symmetries_[s].R;
    b.c[s] = R_gt * symmetries_[s].t;
  }
  // Per bin: the symmetry, the mean squared vertex error E (closed form over the subsample)
  // and the lower bound E / U <= mean |e| with U = |delta|_F max|v| + |c| >= max |e|.
  b.sym.resize(num_bins);
  b.lower.resize(num_bins);
  b.mean_sq.resize(num_bins);
  for (int k = 0; k < num_bins; ++k) {
    const int s = BestSymmetry(k, b.m);
    const Eigen::Matrix3d delta = b.m[s] - bins_[k];
    const double e = std::max(0.0, (delta * sub_sigma_ * delta.transpose()).trace() +
                                       2.0 * b.c[s].dot(delta * sub_mean_) + b.c[s].squaredNorm());
    const double u = delta.norm() * sub_radius_ + b.c[s].norm();
    b.sym[k] = s;
    b.mean_sq[k] = e;
    b.lower[k] = u > 0 ? e / u : 0.0;
  }
  return b;
}

// Slack for the rounding of the closed form: pruning stays exact.
static bool SurelyAbove(double lower, double bound) { return lower > bound * (1.0 + 1e-9) + 1e-12; }

SymmetricBinQuantizer::Match SymmetricBinQuantizer::Nearest(const Eigen::Matrix3d& R_gt) const {
  const int num_bins = static_cast<int>(bins_.size());
  const Bounds b = ComputeBounds(R_gt);
  int first = 0;
  for (int k = 0; k < num_bins; ++k)
    if (b.mean_sq[k] < b.mean_sq[first]) first = k;
  Match best{first, Distance(b.m[b.sym[first]] - bins_[first], b.c[b.sym[first]]), b.sym[first]};
  for (int k = 0; k < num_bins; ++k) {
    if (k == first || SurelyAbove(b.lower[k], best.distance)) continue;
    const double d = Distance(b.m[b.sym[k]] - bins_[k], b.c[b.sym[k]]);
    if (d < best.distance || (d == best.distance && k < best.bin)) best = {k, d, b.sym[k]};
  }
  return best;
}

std::vector<SymmetricBinQuantizer::Match> SymmetricBinQuantizer::AllBinsWithin(
    const Eigen::Matrix3d& R_gt, double cutoff, int min_exact) const {
  const int num_bins = static_cast<int>(bins_.size());
  const Bounds b = ComputeBounds(R_gt);
  std::vector<Match> out(num_bins);
  int within = 0;
  for (int k = 0; k < num_bins; ++k) {
    const int s = b.sym[k];
    if (SurelyAbove(b.lower[k], cutoff)) {
      out[k] = {k, INFINITY, s};
      continue;
    }
    out[k] = {k, Distance(b.m[s] - bins_[k], b.c[s]), s};
    within += out[k].distance <= cutoff;
  }
  if (within < min_exact) return AllBins(R_gt);
  return out;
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

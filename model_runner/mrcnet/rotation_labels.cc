#include "model_runner/mrcnet/rotation_labels.h"

#include <cmath>

#include "symmetry/symmetry.h"

namespace bopeval {

RotationLabelModel MakeRotationLabelModel(const ObjectModel& mesh, const ModelInfo& info,
                                          int max_vertices) {
  RotationLabelModel m;
  const long n = mesh.vertices.cols();
  const long step =
      max_vertices > 0 && n > max_vertices ? (n + max_vertices - 1) / max_vertices : 1;
  const long kept = (n + step - 1) / step;
  m.vertices.resize(3, kept);
  for (long i = 0, j = 0; i < n; i += step, ++j) m.vertices.col(j) = mesh.vertices.col(i);
  m.second_moment = m.vertices * m.vertices.transpose() / static_cast<double>(std::max(1L, kept));
  m.symmetries = SymmetryTransformations(info);
  m.diameter = info.diameter;
  return m;
}

std::vector<Eigen::Matrix3d> BinRotations(const So3Grid& grid) {
  std::vector<Eigen::Matrix3d> r(grid.num_bins());
  for (int k = 0; k < grid.num_bins(); ++k) r[k] = grid.Rotation(k);
  return r;
}

BinDistances SymmetryAwareBinDistances(const So3Grid& grid,
                                       const std::vector<Eigen::Matrix3d>& bins,
                                       const Eigen::Matrix3d& R_gt,
                                       const RotationLabelModel& model) {
  const int K = grid.num_bins();
  const size_t S = model.symmetries.size();
  // tr(Σ (R_gt R_s)^T R_k) = <R_k, R_gt R_s Σ> (Frobenius): one 3x3 per symmetry.
  std::vector<Eigen::Matrix3d> align(S);
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> sym_points(S);
  for (size_t s = 0; s < S; ++s) {
    const Pose& sym = model.symmetries[s];
    align[s] = R_gt * sym.R * model.second_moment;
    sym_points[s] = R_gt * ((sym.R * model.vertices).colwise() + sym.t);
  }
  BinDistances out;
  out.distance.resize(K);
  out.symmetry.resize(K);
  const double n = static_cast<double>(std::max<long>(1, model.vertices.cols()));
  for (int k = 0; k < K; ++k) {
    int best = 0;
    double best_score = -1e300;
    for (size_t s = 0; s < S; ++s) {
      const double score = (bins[k].array() * align[s].array()).sum();
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(s);
      }
    }
    out.symmetry[k] = best;
    out.distance[k] = (sym_points[best] - bins[k] * model.vertices).colwise().norm().sum() / n;
    if (out.distance[k] < out.distance[out.nearest]) out.nearest = k;
  }
  return out;
}

std::vector<float> SoftRotationLabels(const BinDistances& d, double diameter,
                                      double sigma_fraction) {
  std::vector<float> labels(d.distance.size());
  const double sigma = sigma_fraction * diameter;
  for (size_t k = 0; k < labels.size(); ++k)
    labels[k] = static_cast<float>(std::exp(-d.distance[k] / sigma));
  return labels;
}

}  // namespace bopeval

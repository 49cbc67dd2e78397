#include "metrics/pose_error.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/numeric.h"

namespace bopeval {

Eigen::Matrix<double, 2, Eigen::Dynamic> ProjectPoints(const Eigen::Matrix3d& K,
                                                       const Pose& cam_from_model,
                                                       const Points3& pts) {
  Eigen::Matrix<double, 3, 4> P;
  P.leftCols<3>() = K * cam_from_model.R;
  P.col(3) = K * cam_from_model.t;
  Eigen::Matrix<double, 2, Eigen::Dynamic> out(2, pts.cols());
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    const Eigen::Vector3d h = P.leftCols<3>() * pts.col(i) + P.col(3);
    out(0, i) = h[0] / h[2];
    out(1, i) = h[1] / h[2];
  }
  return out;
}

double Mssd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts,
            const std::vector<Pose>& model_from_model_syms) {
  const Points3 pts_est = cam_from_model_est * pts;
  // min over symmetries of max over vertices; a symmetry whose running max
  // already exceeds the best min cannot win, so it stops early (same result).
  double best_sq = std::numeric_limits<double>::infinity();
  for (const Pose& model_from_model_sym : model_from_model_syms) {
    const Pose cam_from_model_sym = ApplySymmetry(cam_from_model_gt, model_from_model_sym);
    double max_sq = 0.0;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      const Eigen::Vector3d d =
          pts_est.col(i) - (cam_from_model_sym.R * pts.col(i) + cam_from_model_sym.t);
      max_sq = std::max(max_sq, d.squaredNorm());
      if (max_sq > best_sq) break;
    }
    best_sq = std::min(best_sq, max_sq);
  }
  return std::sqrt(best_sq);
}

namespace {

// MSPD's reduction: Python's min() over the symmetries of numpy's max over the points of the
// squared distance between proj_est and the symmetric GT pose's projection
// (`projector_of(cam_from_model_sym)(i)`, point i). NaN: numpy's max propagates it, and min()
// keeps it only when it is the first value (the identity); later NaNs never compare smaller.
template <typename Projected, typename ProjectorOf>
double MinOverSymmetriesOfMaxDistance(const Projected& proj_est, const Pose& cam_from_model_gt,
                                      const std::vector<Pose>& model_from_model_syms,
                                      Eigen::Index num_points, ProjectorOf projector_of) {
  double best_sq = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < model_from_model_syms.size(); ++k) {
    const auto project = projector_of(ApplySymmetry(cam_from_model_gt, model_from_model_syms[k]));
    double max_sq = 0.0;
    for (Eigen::Index i = 0; i < num_points; ++i) {
      const Eigen::Vector2d w = project(i);
      const double du = proj_est(0, i) - w[0];
      const double dv = proj_est(1, i) - w[1];
      const double sq = du * du + dv * dv;
      if (std::isnan(sq)) {  // numpy's max propagates NaN
        max_sq = sq;
        break;
      }
      max_sq = std::max(max_sq, sq);
      if (max_sq > best_sq) break;  // cannot become the minimum
    }
    if (k == 0) {
      if (std::isnan(max_sq)) return max_sq;
      best_sq = max_sq;
    } else if (max_sq < best_sq) {
      best_sq = max_sq;
    }
  }
  return std::sqrt(best_sq);
}

}  // namespace

double Mspd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Eigen::Matrix3d& K,
            const Points3& pts, const std::vector<Pose>& model_from_model_syms) {
  const auto proj_est = ProjectPoints(K, cam_from_model_est, pts);
  return MinOverSymmetriesOfMaxDistance(proj_est, cam_from_model_gt, model_from_model_syms,
                                        pts.cols(), [&](const Pose& cam_from_model_sym) {
                                          Eigen::Matrix<double, 3, 4> P;
                                          P.leftCols<3>() = K * cam_from_model_sym.R;
                                          P.col(3) = K * cam_from_model_sym.t;
                                          return [&pts, P](Eigen::Index i) {
                                            const Eigen::Vector3d h =
                                                P.leftCols<3>() * pts.col(i) + P.col(3);
                                            return Eigen::Vector2d(h[0] / h[2], h[1] / h[2]);
                                          };
                                        });
}

double Add(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts) {
  const Points3 pe = cam_from_model_est * pts;
  const Points3 pg = cam_from_model_gt * pts;
  std::vector<double> d(pts.cols());
  for (Eigen::Index i = 0; i < pts.cols(); ++i) d[i] = (pe.col(i) - pg.col(i)).norm();
  return NumpyMean(d);
}

double Adi(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts) {
  const Points3 pe = cam_from_model_est * pts;
  const Points3 pg = cam_from_model_gt * pts;
  const ModelNnIndex index(pe);  // the same k-d tree as the per-model one, over pe
  std::vector<double> d(pts.cols());
  for (Eigen::Index i = 0; i < pg.cols(); ++i) {
    const Eigen::Index nearest = index.Nearest(pg.col(i));
    // Distance recomputed from the coordinates, as cKDTree reports it.
    d[i] = (pg.col(i) - pe.col(nearest)).norm();
  }
  return NumpyMean(d);
}

double Adi(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts,
           const ModelNnIndex& index) {
  const Eigen::Matrix3d& R_e = cam_from_model_est.R;
  const double orth = (R_e.transpose() * R_e - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orth <= 1e-9)) return Adi(cam_from_model_est, cam_from_model_gt, pts);
  const Points3 pe = cam_from_model_est * pts;
  const Points3 pg = cam_from_model_gt * pts;
  const Eigen::Matrix3d Rt = R_e.transpose();
  std::vector<double> d(pts.cols());
  for (Eigen::Index i = 0; i < pg.cols(); ++i) {
    const Eigen::Index nn = index.Nearest(Rt * (pg.col(i) - cam_from_model_est.t));
    d[i] = (pg.col(i) - pe.col(nn)).norm();
  }
  return NumpyMean(d);
}

double Re(const Pose& cam_from_model_est, const Pose& cam_from_model_gt) {
  const double c = 0.5 * ((cam_from_model_est.R * cam_from_model_gt.R.inverse()).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

double Te(const Pose& cam_from_model_est, const Pose& cam_from_model_gt) {
  return (cam_from_model_gt.t - cam_from_model_est.t).norm();
}

double Mspd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
            const CameraModel& camera, const Points3& pts,
            const std::vector<Pose>& model_from_model_syms) {
  if (camera.IsPinholeK())
    return Mspd(cam_from_model_est, cam_from_model_gt, camera.K, pts, model_from_model_syms);
  const auto proj_est = ProjectPoints(camera, cam_from_model_est, pts);
  return MinOverSymmetriesOfMaxDistance(
      proj_est, cam_from_model_gt, model_from_model_syms, pts.cols(),
      [&](const Pose& cam_from_model_sym) {
        return [&pts, &camera, cam_from_model_sym](Eigen::Index i) {
          return camera.EyeToWindow(cam_from_model_sym.R * pts.col(i) + cam_from_model_sym.t);
        };
      });
}

double Proj(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Eigen::Matrix3d& K,
            const Points3& pts) {
  const auto pe = ProjectPoints(K, cam_from_model_est, pts);
  const auto pg = ProjectPoints(K, cam_from_model_gt, pts);
  std::vector<double> d(pts.cols());
  for (Eigen::Index i = 0; i < pts.cols(); ++i) d[i] = (pe.col(i) - pg.col(i)).norm();
  return NumpyMean(d);
}

double Proj(const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
            const CameraModel& camera, const Points3& pts) {
  if (camera.IsPinholeK()) return Proj(cam_from_model_est, cam_from_model_gt, camera.K, pts);
  const auto pe = ProjectPoints(camera, cam_from_model_est, pts);
  const auto pg = ProjectPoints(camera, cam_from_model_gt, pts);
  std::vector<double> d(pts.cols());
  for (Eigen::Index i = 0; i < pts.cols(); ++i) d[i] = (pe.col(i) - pg.col(i)).norm();
  return NumpyMean(d);
}

bool CentersFarApart(const Eigen::Vector3d& t_e, const Eigen::Vector3d& t_g, double diameter) {
  return !((t_e - t_g).norm() < diameter);
}

}  // namespace bopeval

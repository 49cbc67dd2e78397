#include "eval/vsd_errors.h"

#include "metrics/vsd.h"

namespace bopeval {

std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Eigen::Matrix3d& R_e, const Eigen::Vector3d& t_e,
                                     const Eigen::Matrix3d& R_g, const Eigen::Vector3d& t_g,
                                     const Eigen::Matrix3d& K, const DepthImage& depth,
                                     double delta, const std::vector<double>& taus,
                                     bool normalized_by_diameter) {
  VsdParams p;
  p.delta = delta;
  p.taus = taus;
  p.normalized_by_diameter = normalized_by_diameter;
  RenderOptions ro;
  ro.parallel = false;  // the errors stage runs estimates in parallel
  return Vsd(renderer, obj_id, R_e, t_e, R_g, t_g, depth, K, diameter, p, ro);
}

}  // namespace bopeval

#include "model_runner/mrcnet/rotation6d.h"

#include <Eigen/Geometry>

namespace bopeval {

Eigen::Matrix3d Rotation6dToMatrix(const std::array<double, 6>& v) {
  const Eigen::Vector3d a(v[0], v[1], v[2]), b(v[3], v[4], v[5]);
  const Eigen::Vector3d x = a.normalized();
  const Eigen::Vector3d z = x.cross(b).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

Eigen::Matrix3d ComposeResidualRotation(const Eigen::Matrix3d& delta_R, const Eigen::Matrix3d& R0) {
  return delta_R * R0;
}

Pose UndoInplaneRotation(const Eigen::Matrix3d& rotated_cam_from_cam,
                         const Pose& rotated_cam_from_model) {
  return {rotated_cam_from_cam.transpose() * rotated_cam_from_model.R,
          rotated_cam_from_cam.transpose() * rotated_cam_from_model.t};
}

}  // namespace bopeval

// MRC-Net's stage-2 rotation residual (spec §6): a 6D (two-column) representation composed
// onto the stage-1 bin rotation from the left, and the TTA undo.
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/pose.h"

namespace bopeval {

// a = v[0:3], b = v[3:6]; x = a / |a|; z = (x cross b) / |x cross b|; y = z cross x;
// the result has columns (x, y, z).
Eigen::Matrix3d Rotation6dToMatrix(const std::array<double, 6>& v);

// R = dR R0: the residual rotates the bin rotation in the (rotated) camera frame about the
// object origin; the translation is unaffected.
Eigen::Matrix3d ComposeResidualRotation(const Eigen::Matrix3d& delta_R, const Eigen::Matrix3d& R0);

// Pose in the rotated virtual camera of TTA crop k -> pose in the real camera (cam_from_model):
// Rz^T R, Rz^T t with Rz = rotated_cam_from_cam.
Pose UndoInplaneRotation(const Eigen::Matrix3d& rotated_cam_from_cam,
                         const Pose& rotated_cam_from_model);

}  // namespace bopeval

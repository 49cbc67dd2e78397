// Pose error functions of bop_toolkit's pose_error.py (spec §3), float64.
// Poses are cam_from_model (core/pose.h): x_cam = R * x_model + t, t in mm.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "metrics/nn_index.h"
#include "symmetry/symmetry.h"

namespace bopeval {

// Maximum Symmetry-aware Surface Distance (mm): min over symmetries of the
// max vertex distance. No precheck here (see CentersFarApart).
double Mssd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts,
            const std::vector<Pose>& model_from_model_syms);

// Maximum Symmetry-aware Projection Distance (px), full K (skew included),
// no clipping of points behind the camera.
double Mspd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Eigen::Matrix3d& K,
            const Points3& pts, const std::vector<Pose>& model_from_model_syms);

// MSPD through a camera model: for cam_K exactly the K overload above; for a BOP-H3
// `cam_model` bop_toolkit's pose_error_htt.mspd (hand_tracking_toolkit's eye_to_window).
double Mspd(const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
            const CameraModel& camera, const Points3& pts,
            const std::vector<Pose>& model_from_model_syms);

// Average Distance of model points (ADD), mm.
double Add(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts);

// ADD-S / ADI: mean over GT-posed vertices of the distance to the nearest
// est-posed vertex (exact nearest neighbour, k-d tree), mm.
double Adi(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts);

// ADI with a k-d tree built once over the model's vertices: the GT-posed
// vertices are mapped into the estimate's model frame, R_e^T (x - t_e), where
// the nearest vertex is the same as in the camera frame when R_e is a
// rotation. Falls back to the per-call tree above when R_e deviates from
// orthonormal by more than 1e-9 (distances are not preserved then).
double Adi(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Points3& pts,
           const ModelNnIndex& index);

// Rotation error in degrees, acos(clamp((trace(R_e R_g^-1) - 1) / 2)).
double Re(const Pose& cam_from_model_est, const Pose& cam_from_model_gt);
// Translation error ||t_g - t_e||, mm.
double Te(const Pose& cam_from_model_est, const Pose& cam_from_model_gt);
// Mean 2D distance of the projected vertices, px.
double Proj(const Pose& cam_from_model_est, const Pose& cam_from_model_gt, const Eigen::Matrix3d& K,
            const Points3& pts);

// Proj through a camera model: for cam_K exactly the K overload above; for a `cam_model`
// the mean distance of the eye_to_window projections (bop_toolkit refuses proj there).
double Proj(const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
            const CameraModel& camera, const Points3& pts);

// bop_toolkit's precheck for mssd/ad/add/adi: ||t_e - t_g|| >= diameter gives
// +inf without computing the error.
bool CentersFarApart(const Eigen::Vector3d& t_e, const Eigen::Vector3d& t_g, double diameter);

// Pixel coordinates (2 x N) of K * [R | t] * pts.
Eigen::Matrix<double, 2, Eigen::Dynamic> ProjectPoints(const Eigen::Matrix3d& K,
                                                       const Pose& cam_from_model,
                                                       const Points3& pts);

}  // namespace bopeval

// MRC-Net's crop-normalised (SITE-style) translation parameterisation (spec §5):
//   tau_x = (u - 128) / 256, tau_y = (v - 128) / 256 with (u, v) the projection of the model
//   origin into the 256 x 256 crop, tau_z = t_z / fx_roi;
// plus the classification grids: 64 x 64 xy cells over tau in [-0.5, 0.5) and 1000 depth bins
// over the dataset's tau_z range.
#pragma once

#include <Eigen/Core>
#include <string>

namespace bopeval {

inline constexpr int kMrcCropSize = 256;
inline constexpr int kMrcXyCells = 64;  // per side; 4096 cells
inline constexpr int kMrcDepthBins = 1000;

// The tau_z range [near, far] of the depth bins.
struct DepthRange {
  double near = 0.0;
  double far = 0.0;
};

// The official per-dataset ranges: tless [0.05, 1.70], itodd [0.01, 1.85], ycbv [0.03, 2.00],
// lmo [0.01, 2.15]; and bopeval's synthetic dataset `synth` [0.05, 1.25] (the range of
// export/reference.py). Throws std::invalid_argument for other names.
DepthRange DepthRangeForDataset(const std::string& dataset);

// Centre of depth bin i (0-based) of num_bins bins over range.
double DepthBinCentre(int i, const DepthRange& range, int num_bins = kMrcDepthBins);
// Centre (tau_x, tau_y) of xy cell i = row * 64 + col.
Eigen::Vector2d XyCellCentre(int i, int cells_per_side = kMrcXyCells);

// (tau_x, tau_y, tau_z) of translation t (mm, crop camera frame) for crop intrinsics K_roi.
Eigen::Vector3d EncodeSite(const Eigen::Vector3d& t, const Eigen::Matrix3d& K_roi,
                           int crop_size = kMrcCropSize);
// Inverse of EncodeSite.
Eigen::Vector3d DecodeSite(const Eigen::Vector3d& tau, const Eigen::Matrix3d& K_roi,
                           int crop_size = kMrcCropSize);

}  // namespace bopeval

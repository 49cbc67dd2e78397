#include "model_runner/mrcnet/site.h"

#include <stdexcept>

namespace bopeval {

DepthRange DepthRangeForDataset(const std::string& dataset) {
  if (dataset == "tless") return {0.05, 1.70};
  if (dataset == "itodd") return {0.01, 1.85};
  if (dataset == "ycbv") return {0.03, 2.00};
  if (dataset == "lmo") return {0.01, 2.15};
  if (dataset == "synth") return {0.05, 1.25};  // export/reference.py DEPTH_RANGES
  throw std::invalid_argument("MRC-Net has no depth range for dataset '" + dataset +
                              "' (known: tless, itodd, ycbv, lmo, synth; give depth_range in "
                              "the model JSON)");
}

double DepthBinCentre(int i, const DepthRange& range, int num_bins) {
  const double spacing = (range.far - range.near) / num_bins;
  return range.near + (i + 0.5) * spacing;
}

Eigen::Vector2d XyCellCentre(int i, int cells_per_side) {
  const int row = i / cells_per_side, col = i % cells_per_side;
  return {(col + 0.5) / cells_per_side - 0.5, (row + 0.5) / cells_per_side - 0.5};
}

Eigen::Vector3d EncodeSite(const Eigen::Vector3d& t, const Eigen::Matrix3d& K_roi, int crop_size) {
  const double u = K_roi(0, 0) * t.x() / t.z() + K_roi(0, 2);
  const double v = K_roi(1, 1) * t.y() / t.z() + K_roi(1, 2);
  const double half = crop_size / 2.0;
  return {(u - half) / crop_size, (v - half) / crop_size, t.z() / K_roi(0, 0)};
}

Eigen::Vector3d DecodeSite(const Eigen::Vector3d& tau, const Eigen::Matrix3d& K_roi,
                           int crop_size) {
  const double tz = tau.z() * K_roi(0, 0);
  const double half = crop_size / 2.0;
  const double tx = tz / K_roi(0, 0) * (crop_size * tau.x() + half - K_roi(0, 2));
  const double ty = tz / K_roi(1, 1) * (crop_size * tau.y() + half - K_roi(1, 2));
  return {tx, ty, tz};
}

}  // namespace bopeval

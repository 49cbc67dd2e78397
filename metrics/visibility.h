// Distance images and visibility masks of bop_toolkit's misc.depth_im_to_dist_im_fast and
// visibility.py (spec §3.2 steps B and C).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "dataset/image.h"

namespace bopeval {

enum class VisibMode {
  kBop18,  // missing test depth = not visible
  kBop19,  // missing test depth = visible (BOP'19 and later)
};

// Row-major float64 image of distances from the camera centre (mm), 0 = no depth.
struct DistanceImage {
  int width = 0;
  int height = 0;
  std::vector<double> data;
  double at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
};

// Normalised pixel coordinates of depth_im_to_dist_im_fast: (x - cx) / fx for the integer
// column x (no +0.5), (y - cy) / fy for the integer row y, float64, from the full K.
struct DistanceGrid {
  std::vector<double> xs;  // per column
  std::vector<double> ys;  // per row
  DistanceGrid(const Eigen::Matrix3d& K, int width, int height);
};

// sqrt((px * D)^2 + (py * D)^2 + D^2) in float64 (the reference's order of operations).
inline double DepthToDistance(float depth, double px, double py) {
  const double d = depth;
  const double a = px * d;
  const double b = py * d;
  return std::sqrt(a * a + b * b + d * d);
}

DistanceImage DepthToDistanceImage(const DepthImage& depth, const Eigen::Matrix3d& K);

// delta as the reference compares it with a float32 difference (numpy < 2 casting).
inline float VisibilityDelta(double delta) { return static_cast<float>(delta); }

// The per-pixel test of _estimate_visib_mask: diff = float32(model) - float32(test);
// bop19: model > 0 and (diff <= delta or test == 0); bop18: test > 0, model > 0, diff <= delta.
inline bool IsVisible(double test_dist, double model_dist, float delta, VisibMode mode) {
  const float diff = static_cast<float>(model_dist) - static_cast<float>(test_dist);
  if (mode == VisibMode::kBop18) return test_dist > 0.0 && model_dist > 0.0 && diff <= delta;
  return model_dist > 0.0 && (diff <= delta || test_dist == 0.0);
}

// estimate_visib_mask_gt: visible(model). Masks hold 0/1. Throws std::invalid_argument on a
// size mismatch.
Mask EstimateVisibMaskGt(const DistanceImage& test, const DistanceImage& model_gt, double delta,
                         VisibMode mode = VisibMode::kBop19);
// estimate_visib_mask_est: visible(est) OR (visib_gt AND est > 0).
Mask EstimateVisibMaskEst(const DistanceImage& test, const DistanceImage& model_est,
                          const Mask& visib_gt, double delta, VisibMode mode = VisibMode::kBop19);

}  // namespace bopeval

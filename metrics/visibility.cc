#include "metrics/visibility.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bopeval {
namespace {

void CheckSameSize(int w1, int h1, int w2, int h2, const char* what) {
  if (w1 != w2 || h1 != h2) {
    throw std::invalid_argument(std::string(what) + ": image sizes differ (" + std::to_string(w1) +
                                "x" + std::to_string(h1) + " vs " + std::to_string(w2) + "x" +
                                std::to_string(h2) + ")");
  }
}

}  // namespace

DistanceGrid::DistanceGrid(const Eigen::Matrix3d& K, int width, int height)
    : xs(static_cast<size_t>(std::max(width, 0))), ys(static_cast<size_t>(std::max(height, 0))) {
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  for (int x = 0; x < width; ++x) xs[static_cast<size_t>(x)] = (x - cx) / fx;
  for (int y = 0; y < height; ++y) ys[static_cast<size_t>(y)] = (y - cy) / fy;
}

DistanceImage DepthToDistanceImage(const DepthImage& depth, const Eigen::Matrix3d& K) {
  const DistanceGrid grid(K, depth.width, depth.height);
  DistanceImage out;
  out.width = depth.width;
  out.height = depth.height;
  out.data.resize(depth.data.size());
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const size_t i = static_cast<size_t>(y) * depth.width + x;
      out.data[i] = DepthToDistance(depth.data[i], grid.xs[static_cast<size_t>(x)],
                                    grid.ys[static_cast<size_t>(y)]);
    }
  }
  return out;
}

Mask EstimateVisibMaskGt(const DistanceImage& test, const DistanceImage& model_gt, double delta,
                         VisibMode mode) {
  CheckSameSize(test.width, test.height, model_gt.width, model_gt.height, "EstimateVisibMaskGt");
  const float delta_f = VisibilityDelta(delta);
  Mask out;
  out.width = test.width;
  out.height = test.height;
  out.data.resize(test.data.size());
  for (size_t i = 0; i < test.data.size(); ++i) {
    out.data[i] = IsVisible(test.data[i], model_gt.data[i], delta_f, mode) ? 1 : 0;
  }
  return out;
}

Mask EstimateVisibMaskEst(const DistanceImage& test, const DistanceImage& model_est,
                          const Mask& visib_gt, double delta, VisibMode mode) {
  CheckSameSize(test.width, test.height, model_est.width, model_est.height, "EstimateVisibMaskEst");
  CheckSameSize(test.width, test.height, visib_gt.width, visib_gt.height, "EstimateVisibMaskEst");
  const float delta_f = VisibilityDelta(delta);
  Mask out;
  out.width = test.width;
  out.height = test.height;
  out.data.resize(test.data.size());
  for (size_t i = 0; i < test.data.size(); ++i) {
    const bool v = IsVisible(test.data[i], model_est.data[i], delta_f, mode) ||
                   (visib_gt.data[i] != 0 && model_est.data[i] > 0.0);
    out.data[i] = v ? 1 : 0;
  }
  return out;
}

}  // namespace bopeval

#include "metrics/vsd.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bopeval {
namespace {

void CheckSize(const DepthImage& a, const DepthImage& b, const char* what) {
  if (a.width != b.width || a.height != b.height || a.data.size() != b.data.size()) {
    throw std::invalid_argument(std::string("VSD: ") + what + " is " + std::to_string(b.width) +
                                "x" + std::to_string(b.height) + ", test depth is " +
                                std::to_string(a.width) + "x" + std::to_string(a.height));
  }
}

// Tight box of the non-zero pixels.
PixelBox NonZeroBox(const DepthImage& d) {
  PixelBox box;
  for (int y = 0; y < d.height; ++y) {
    const float* row = d.data.data() + static_cast<size_t>(y) * d.width;
    int x_min = -1, x_max = -1;
    for (int x = 0; x < d.width; ++x) {
      if (row[x] != 0.0f) {
        if (x_min < 0) x_min = x;
        x_max = x;
      }
    }
    if (x_min >= 0) box = box.Union(PixelBox{x_min, y, x_max + 1, y + 1});
  }
  return box;
}

// Row y, columns [x0, x1), of a render into out (0 = background).
struct FullImage {
  const DepthImage& d;
  void Row(int y, int x0, int x1, float* out) const {
    std::copy_n(d.data.data() + static_cast<size_t>(y) * d.width + x0, x1 - x0, out);
  }
};
struct Patch {
  const DepthPatch& d;
  void Row(int y, int x0, int x1, float* out) const {
    std::fill(out, out + (x1 - x0), 0.0f);
    if (y < d.box.y0 || y >= d.box.y1) return;
    const int a = std::max(x0, d.box.x0), b = std::min(x1, d.box.x1);
    if (a >= b) return;
    std::copy_n(
        d.depth.data.data() + static_cast<size_t>(y - d.box.y0) * d.depth.width + (a - d.box.x0),
        b - a, out + (a - x0));
  }
};

// Steps B-D of §3.2 over the pixels of box (pixels outside must have no render in either).
template <typename EstImage, typename GtImage>
VsdStats VsdInBox(const DepthImage& test, const EstImage& est, const GtImage& gt,
                  const Eigen::Matrix3d& K, const PixelBox& box, double diameter,
                  const VsdParams& p) {
  const float delta = VisibilityDelta(p.delta);
  const size_t num_taus = p.taus.size();
  std::vector<double> cost_sums(num_taus, 0.0);
  std::vector<long> step_counts(num_taus, 0);
  VsdStats stats;
  if (!box.empty()) {
    const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
    const size_t w = static_cast<size_t>(box.x1 - box.x0);
    thread_local std::vector<double> xs;
    thread_local std::vector<float> est_row, gt_row;
    xs.resize(w);
    est_row.resize(w);
    gt_row.resize(w);
    for (int x = box.x0; x < box.x1; ++x) xs[static_cast<size_t>(x - box.x0)] = (x - cx) / fx;
    const bool step = p.cost == VsdCost::kStep;
    for (int y = box.y0; y < box.y1; ++y) {
      const double py = (y - cy) / fy;
      const float* test_row = test.data.data() + static_cast<size_t>(y) * test.width + box.x0;
      est.Row(y, box.x0, box.x1, est_row.data());
      gt.Row(y, box.x0, box.x1, gt_row.data());
      for (size_t xi = 0; xi < w; ++xi) {
        const float de = est_row[xi];
        const float dg = gt_row[xi];
        if (de == 0.0f && dg == 0.0f) continue;  // neither mask can contain the pixel
        const double px = xs[xi];
        const double dist_test = DepthToDistance(test_row[xi], px, py);
        const double dist_est = DepthToDistance(de, px, py);
        const double dist_gt = DepthToDistance(dg, px, py);
        const bool v_gt = IsVisible(dist_test, dist_gt, delta, p.visib_mode);
        const bool v_est =
            IsVisible(dist_test, dist_est, delta, p.visib_mode) || (v_gt && dist_est > 0.0);
        if (!v_gt && !v_est) continue;
        ++stats.union_count;
        if (!(v_gt && v_est)) continue;
        ++stats.inter_count;
        double e = std::abs(dist_gt - dist_est);
        if (p.normalized_by_diameter) e /= diameter;
        if (step) {
          for (size_t k = 0; k < num_taus; ++k) step_counts[k] += e >= p.taus[k] ? 1 : 0;
        } else {
          for (size_t k = 0; k < num_taus; ++k) cost_sums[k] += std::min(e / p.taus[k], 1.0);
        }
      }
    }
  }
  stats.errors.assign(num_taus, 1.0);
  if (stats.union_count == 0) return stats;
  const long comp = stats.union_count - stats.inter_count;
  for (size_t k = 0; k < num_taus; ++k) {
    const double costs = p.cost == VsdCost::kStep ? static_cast<double>(step_counts[k] + comp)
                                                  : cost_sums[k] + static_cast<double>(comp);
    stats.errors[k] = costs / static_cast<double>(stats.union_count);
  }
  return stats;
}

}  // namespace

std::vector<double> BopVsdTaus() {
  std::vector<double> taus;
  for (int i = 0; i < 10; ++i) taus.push_back(0.05 + i * 0.05);
  return taus;
}

std::vector<double> Vsd(const DepthImage& test_depth_mm, const DepthImage& depth_est,
                        const DepthImage& depth_gt, const Eigen::Matrix3d& K, double delta,
                        const std::vector<double>& taus, bool normalized_by_diameter,
                        double diameter) {
  CheckSize(test_depth_mm, depth_est, "estimate render");
  CheckSize(test_depth_mm, depth_gt, "GT render");
  VsdParams p;
  p.delta = delta;
  p.taus = taus;
  p.normalized_by_diameter = normalized_by_diameter;
  const PixelBox box = NonZeroBox(depth_est).Union(NonZeroBox(depth_gt));
  return VsdInBox(test_depth_mm, FullImage{depth_est}, FullImage{depth_gt}, K, box, diameter, p)
      .errors;
}

VsdStats VsdFromRenders(const DepthImage& test_depth_mm, const DepthPatch& est,
                        const DepthPatch& gt, const Eigen::Matrix3d& K, double diameter,
                        const VsdParams& params) {
  const PixelBox image{0, 0, test_depth_mm.width, test_depth_mm.height};
  if (est.hit_box.Intersection(image).area() != est.hit_box.area() ||
      gt.hit_box.Intersection(image).area() != gt.hit_box.area()) {
    throw std::invalid_argument("VSD: a render has hits outside the test depth image");
  }
  const PixelBox box = est.hit_box.Union(gt.hit_box);
  return VsdInBox(test_depth_mm, Patch{est}, Patch{gt}, K, box, diameter, params);
}

bool SphereProjectionsOverlap(double radius, const Eigen::Vector3d& t_e,
                              const Eigen::Vector3d& t_g) {
  if (t_e.z() == 0.0 || t_g.z() == 0.0) return false;
  const double dx = t_e.x() / t_e.z() - t_g.x() / t_g.z();
  const double dy = t_e.y() / t_e.z() - t_g.y() / t_g.z();
  const double proj_dist = std::sqrt(dx * dx + dy * dy);
  const double thresh = radius * (1.0 / t_e.z() + 1.0 / t_g.z());
  return proj_dist < thresh;  // false for NaN
}

DepthPatch RenderForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model,
                        const Eigen::Matrix3d& K, int width, int height,
                        const RenderOptions& render_options) {
  return renderer.RenderPatch(obj_id, cam_from_model, PinholeCamera::FromK(K, width, height),
                              render_options);
}

std::vector<double> VsdWithGtRender(const Renderer& renderer, int obj_id,
                                    const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                    const DepthPatch& gt_render, const DepthImage& test_depth_mm,
                                    const Eigen::Matrix3d& K, double diameter,
                                    const VsdParams& params, const RenderOptions& render_options) {
  if (!SphereProjectionsOverlap(0.5 * diameter, cam_from_model_est.t, cam_from_model_gt.t)) {
    return std::vector<double>(params.taus.size(), 1.0);
  }
  const DepthPatch est = RenderForVsd(renderer, obj_id, cam_from_model_est, K, test_depth_mm.width,
                                      test_depth_mm.height, render_options);
  return VsdFromRenders(test_depth_mm, est, gt_render, K, diameter, params).errors;
}

std::vector<double> Vsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_est,
                        const Pose& cam_from_model_gt, const DepthImage& test_depth_mm,
                        const Eigen::Matrix3d& K, double diameter, const VsdParams& params,
                        const RenderOptions& render_options) {
  if (!SphereProjectionsOverlap(0.5 * diameter, cam_from_model_est.t, cam_from_model_gt.t)) {
    return std::vector<double>(params.taus.size(), 1.0);
  }
  const DepthPatch gt = RenderForVsd(renderer, obj_id, cam_from_model_gt, K, test_depth_mm.width,
                                     test_depth_mm.height, render_options);
  const DepthPatch est = RenderForVsd(renderer, obj_id, cam_from_model_est, K, test_depth_mm.width,
                                      test_depth_mm.height, render_options);
  return VsdFromRenders(test_depth_mm, est, gt, K, diameter, params).errors;
}

}  // namespace bopeval

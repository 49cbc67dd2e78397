#include "annotate/gt_info.h"

#include <algorithm>
#include <array>
#include <limits>

namespace bopeval {
namespace {

// Accumulates calc_2d_bbox over pixel coordinates.
struct BoxAccumulator {
  int x_min = std::numeric_limits<int>::max(), y_min = std::numeric_limits<int>::max();
  int x_max = std::numeric_limits<int>::min(), y_max = std::numeric_limits<int>::min();
  void Add(int x, int y) {
    x_min = std::min(x_min, x);
    x_max = std::max(x_max, x);
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  }
  std::array<int, 4> Box() const { return {x_min, y_min, x_max - x_min, y_max - y_min}; }
};

Mask EmptyMask(int width, int height) {
  Mask m;
  m.width = width;
  m.height = height;
  m.data.assign(static_cast<size_t>(width) * height, 0);
  return m;
}

}  // namespace

GtInstanceInfo CalcGtInstanceInfo(const Renderer& renderer, const GtInstance& gt,
                                  const Eigen::Matrix3d& K, const DepthImage& depth_mm,
                                  const GtInfoOptions& options) {
  const int w = depth_mm.width, h = depth_mm.height;
  // The 3x canvas of calc_gt_info.py: principal point shifted by (w, h).
  const PinholeCamera camera = PinholeCamera::FromK(K, w, h).Canvas(w, h, 3 * w, 3 * h);
  const DepthPatch large =
      renderer.RenderPatch(gt.obj_id, gt.cam_from_model, camera, options.render);

  GtInstanceInfo out;
  if (options.compute_masks) {
    out.mask = EmptyMask(w, h);
    out.mask_visib = EmptyMask(w, h);
  }
  const float delta = VisibilityDelta(options.delta);
  const PixelBox hb = large.hit_box;

  long px_all = 0;
  BoxAccumulator box_obj;
  for (int y = hb.y0; y < hb.y1; ++y) {
    for (int x = hb.x0; x < hb.x1; ++x) {
      if (large.at(x, y) > 0.0f) {
        ++px_all;
        box_obj.Add(x - w, y - h);
      }
    }
  }

  // In-image part of the render: canvas pixel (x + w, y + h) is image pixel (x, y).
  const PixelBox in_image = hb.Intersection(PixelBox{w, h, 2 * w, 2 * h});
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  long px_valid = 0, px_visib = 0;
  BoxAccumulator box_visib;
  for (int cy_px = in_image.y0; cy_px < in_image.y1; ++cy_px) {
    const int y = cy_px - h;
    const double py = (y - cy) / fy;
    for (int cx_px = in_image.x0; cx_px < in_image.x1; ++cx_px) {
      const float d_gt = large.at(cx_px, cy_px);
      if (!(d_gt > 0.0f)) continue;
      const int x = cx_px - w;
      const double px = (x - cx) / fx;
      const double dist_gt = DepthToDistance(d_gt, px, py);
      const double dist_im = DepthToDistance(depth_mm.at(x, y), px, py);
      if (!(dist_gt > 0.0)) continue;
      const size_t idx = static_cast<size_t>(y) * w + x;
      if (options.compute_masks) out.mask.data[idx] = 1;
      if (dist_im > 0.0) ++px_valid;
      if (IsVisible(dist_im, dist_gt, delta, options.visib_mode)) {
        ++px_visib;
        box_visib.Add(x, y);
        if (options.compute_masks) out.mask_visib.data[idx] = 1;
      }
    }
  }

  GtInfo& info = out.info;
  info.px_count_all = px_all;
  info.px_count_valid = px_valid;
  info.px_count_visib = px_visib;
  info.visib_fract = px_all > 0 ? static_cast<double>(px_visib) / static_cast<double>(px_all) : 0.0;
  if (px_visib > 0) {
    info.bbox_obj = box_obj.Box();
    info.bbox_visib = box_visib.Box();
  }
  return out;
}

std::vector<GtInstanceInfo> CalcImageGtInfo(const Renderer& renderer,
                                            const std::vector<GtInstance>& gts,
                                            const Eigen::Matrix3d& K, const DepthImage& depth_mm,
                                            const GtInfoOptions& options) {
  std::vector<GtInstanceInfo> out;
  out.reserve(gts.size());
  for (const GtInstance& gt : gts) {
    out.push_back(CalcGtInstanceInfo(renderer, gt, K, depth_mm, options));
  }
  return out;
}

}  // namespace bopeval

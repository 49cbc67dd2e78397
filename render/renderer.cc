#include "render/renderer.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bopeval {
namespace {

// The camera seen from the model: rays are cast in model coordinates so that the scene is
// built once.
struct ModelFromCam {
  Pose model_from_cam;            // R^-1, -R^-1 t: t is the camera centre in the model frame
  Eigen::Matrix3d normal_to_cam;  // R^-T, maps model-frame normals to the camera frame
};

ModelFromCam Invert(const Pose& cam_from_model) {
  ModelFromCam m;
  m.model_from_cam = cam_from_model.Inverse();
  m.normal_to_cam = m.model_from_cam.R.transpose();
  return m;
}

int ClampToInt(double v, int lo, int hi) {
  if (!(v >= lo)) return lo;  // also NaN
  if (v > hi) return hi;
  return static_cast<int>(v);
}

struct RowHits {
  int min_x = std::numeric_limits<int>::max();
  int max_x = std::numeric_limits<int>::min();
};

// Casts the rays of every pixel of box and calls on_hit(x, y, hit) for each hit with a
// positive float depth (each pixel is written once, by one task; rays are independent, so the
// output does not depend on the schedule or the packet grouping). Returns the tight box of the
// hits.
template <typename OnHit>
PixelBox CastRays(const ModelScene& scene, const ModelFromCam& m, const PinholeCamera& camera,
                  const PixelBox& box, const RenderOptions& options, const OnHit& on_hit) {
  std::vector<RowHits> row_hits(static_cast<size_t>(box.y1 - box.y0));
  auto emit = [&](int x, int y, const RayHit& hit) {
    if (!(static_cast<float>(hit.s) > 0.0f)) return;
    on_hit(x, y, hit);
    RowHits& rh = row_hits[static_cast<size_t>(y - box.y0)];
    rh.min_x = std::min(rh.min_x, x);
    rh.max_x = std::max(rh.max_x, x);
  };
  auto direction = [&](int x, int y) {
    return Eigen::Vector3d(m.model_from_cam.R * Eigen::Vector3d((x + 0.5 - camera.cx) / camera.fx,
                                                                (y + 0.5 - camera.cy) / camera.fy,
                                                                1.0));
  };
  // Packets are 4 x 4 pixel tiles (about 1.4x faster than 16 x 1 rows); a band is 4 rows and
  // is rendered by exactly one task.
  constexpr int kTileW = 4, kTileH = ModelScene::kPacketSize / kTileW;
  const int band_rows = options.packets ? kTileH : 1;
  auto render_band = [&](int y_begin, int y_end) {
    Eigen::Vector3d dirs[ModelScene::kPacketSize];
    RayHit hits[ModelScene::kPacketSize];
    int xs[ModelScene::kPacketSize], ys[ModelScene::kPacketSize];
    if (options.packets) {
      for (int x = box.x0; x < box.x1; x += kTileW) {
        int count = 0;
        for (int y = y_begin; y < y_end; ++y) {
          for (int xi = x; xi < std::min(x + kTileW, box.x1); ++xi) {
            xs[count] = xi;
            ys[count] = y;
            dirs[count++] = direction(xi, y);
          }
        }
        scene.IntersectPacket(m.model_from_cam.t, dirs, count, hits);
        for (int i = 0; i < count; ++i) {
          if (hits[i].face >= 0) emit(xs[i], ys[i], hits[i]);
        }
      }
      return;
    }
    for (int y = y_begin; y < y_end; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        RayHit hit;
        if (scene.Intersect(m.model_from_cam.t, direction(x, y), &hit)) emit(x, y, hit);
      }
    }
  };
  const int num_bands = (box.y1 - box.y0 + band_rows - 1) / band_rows;
  auto render_bands = [&](int b_begin, int b_end) {
    for (int b = b_begin; b < b_end; ++b) {
      const int y0 = box.y0 + b * band_rows;
      render_band(y0, std::min(y0 + band_rows, box.y1));
    }
  };
  if (options.parallel) {
    tbb::parallel_for(tbb::blocked_range<int>(0, num_bands, 2),
                      [&](const tbb::blocked_range<int>& r) { render_bands(r.begin(), r.end()); });
  } else {
    render_bands(0, num_bands);
  }
  PixelBox hit_box;
  for (int y = box.y0; y < box.y1; ++y) {
    const RowHits& rh = row_hits[static_cast<size_t>(y - box.y0)];
    if (rh.min_x > rh.max_x) continue;
    hit_box = hit_box.Union(PixelBox{rh.min_x, y, rh.max_x + 1, y + 1});
  }
  return hit_box;
}

void CheckCamera(const PinholeCamera& camera) {
  if (camera.width < 0 || camera.height < 0) {
    throw std::invalid_argument(
        fmt::format("invalid render size {}x{}", camera.width, camera.height));
  }
}

}  // namespace

PixelBox PixelBox::Union(const PixelBox& o) const {
  if (empty()) return o;
  if (o.empty()) return *this;
  return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
}

PixelBox PixelBox::Intersection(const PixelBox& o) const {
  PixelBox b{std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  if (b.empty()) return {};
  return b;
}

PinholeCamera PinholeCamera::FromK(const Eigen::Matrix3d& K, int width, int height) {
  PinholeCamera c;
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  c.width = width;
  c.height = height;
  return c;
}

PinholeCamera PinholeCamera::Canvas(int offset_x, int offset_y, int canvas_width,
                                    int canvas_height) const {
  PinholeCamera c = *this;
  c.cx = cx + offset_x;
  c.cy = cy + offset_y;
  c.width = canvas_width;
  c.height = canvas_height;
  return c;
}

void Renderer::AddModel(const ObjectModel& model) {
  scenes_[model.obj_id] = std::make_unique<ModelScene>(model);
}

const ModelScene& Renderer::Scene(int obj_id) const {
  const auto it = scenes_.find(obj_id);
  if (it == scenes_.end()) {
    throw std::out_of_range(fmt::format("renderer has no model of object {}", obj_id));
  }
  return *it->second;
}

PixelBox Renderer::CastBox(int obj_id, const Pose& cam_from_model,
                           const PinholeCamera& camera) const {
  const PixelBox full{0, 0, camera.width, camera.height};
  const ModelScene& scene = Scene(obj_id);
  if (!cam_from_model.R.allFinite() || !cam_from_model.t.allFinite()) return {};
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  double v_min = u_min, v_max = -u_min;
  for (const Eigen::Vector3d& corner : scene.BoxCorners()) {
    const Eigen::Vector3d p = cam_from_model * corner;
    if (!(p.z() > 0.0)) return full;
    const double u = camera.fx * p.x() / p.z() + camera.cx;
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
  }
  // Pixel c is sampled at c + 0.5; keep one pixel of margin on each side against rounding.
  PixelBox b;
  b.x0 = ClampToInt(std::floor(u_min - 0.5) - 1.0, 0, camera.width);
  b.y0 = ClampToInt(std::floor(v_min - 0.5) - 1.0, 0, camera.height);
  b.x1 = ClampToInt(std::floor(u_max - 0.5) + 2.0, 0, camera.width);
  b.y1 = ClampToInt(std::floor(v_max - 0.5) + 2.0, 0, camera.height);
  if (b.empty()) return {};
  return b;
}

RenderResult Renderer::Render(int obj_id, const Pose& cam_from_model, const PinholeCamera& camera,
                              const RenderOptions& options) const {
  CheckCamera(camera);
  const ModelScene& scene = Scene(obj_id);
  const size_t num_px = static_cast<size_t>(camera.width) * camera.height;
  RenderResult out;
  out.depth.width = camera.width;
  out.depth.height = camera.height;
  out.depth.data.assign(num_px, 0.0f);
  if (options.output_mask) {
    out.mask.width = camera.width;
    out.mask.height = camera.height;
    out.mask.data.assign(num_px, 0);
  }
  if (options.output_normals) out.normals.assign(num_px, Eigen::Vector3f::Zero());

  if (!cam_from_model.R.allFinite() || !cam_from_model.t.allFinite()) return out;
  out.cast_box = options.restrict_to_box ? CastBox(obj_id, cam_from_model, camera)
                                         : PixelBox{0, 0, camera.width, camera.height};
  if (out.cast_box.empty()) return out;
  const ModelFromCam m = Invert(cam_from_model);
  if (!m.model_from_cam.R.allFinite()) return out;  // singular R

  out.hit_box =
      CastRays(scene, m, camera, out.cast_box, options, [&](int x, int y, const RayHit& hit) {
        const size_t idx = static_cast<size_t>(y) * camera.width + x;
        out.depth.data[idx] = static_cast<float>(hit.s);
        if (options.output_mask) out.mask.data[idx] = 1;
        if (options.output_normals) {
          const Eigen::Vector3d n = m.normal_to_cam * scene.FaceNormal(hit.face);
          const double len = n.norm();
          if (len > 0.0) out.normals[idx] = (n / len).cast<float>();
        }
      });
  return out;
}

DepthPatch Renderer::RenderPatch(int obj_id, const Pose& cam_from_model,
                                 const PinholeCamera& camera, const RenderOptions& options) const {
  CheckCamera(camera);
  const ModelScene& scene = Scene(obj_id);
  DepthPatch out;
  if (!cam_from_model.R.allFinite() || !cam_from_model.t.allFinite()) return out;
  const PixelBox box = options.restrict_to_box ? CastBox(obj_id, cam_from_model, camera)
                                               : PixelBox{0, 0, camera.width, camera.height};
  if (box.empty()) return out;
  const ModelFromCam m = Invert(cam_from_model);
  if (!m.model_from_cam.R.allFinite()) return out;
  out.box = box;
  out.depth.width = box.x1 - box.x0;
  out.depth.height = box.y1 - box.y0;
  out.depth.data.assign(static_cast<size_t>(box.area()), 0.0f);
  out.hit_box = CastRays(scene, m, camera, box, options, [&](int x, int y, const RayHit& hit) {
    out.depth.at(x - box.x0, y - box.y0) = static_cast<float>(hit.s);
  });
  return out;
}

DepthImage Renderer::RenderDepth(int obj_id, const Pose& cam_from_model, const Eigen::Matrix3d& K,
                                 int width, int height, const RenderOptions& options) const {
  RenderOptions o = options;
  o.output_mask = false;
  o.output_normals = false;
  return Render(obj_id, cam_from_model, PinholeCamera::FromK(K, width, height), o).depth;
}

DepthImage Renderer::RenderDepth(int obj_id, const Pose& cam_from_model, const Eigen::Matrix3d& K,
                                 int offset_x, int offset_y, int canvas_width, int canvas_height,
                                 const RenderOptions& options) const {
  RenderOptions o = options;
  o.output_mask = false;
  o.output_normals = false;
  const PinholeCamera cam =
      PinholeCamera::FromK(K, 0, 0).Canvas(offset_x, offset_y, canvas_width, canvas_height);
  return Render(obj_id, cam_from_model, cam, o).depth;
}

}  // namespace bopeval

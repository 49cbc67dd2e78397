// Depth rendering of object models by ray casting (Embree), matching bop_toolkit's vispy
// renderer convention (spec §3.2 step A):
//  * pixel (column c, row r) holds the camera-frame Z of the nearest surface hit by the ray
//    through image point (u, v) = (c + 0.5, r + 0.5), u = fx X/Z + cx, v = fy Y/Z + cy;
//  * both triangle faces count, nearest hit wins, background = 0;
//  * the skew of K is ignored.
// Poses are cam_from_model (core/pose.h): x_cam = R * x_model + t (t in mm).
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <vector>

#include "core/pose.h"
#include "dataset/image.h"
#include "dataset/model.h"
#include "render/model_scene.h"

namespace bopeval {

// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  long area() const { return empty() ? 0 : static_cast<long>(x1 - x0) * (y1 - y0); }
  // Smallest box containing both (an empty box contributes nothing).
  PixelBox Union(const PixelBox& other) const;
  PixelBox Intersection(const PixelBox& other) const;
};

// The renderer's camera: fx, fy, cx, cy of a 3x3 K (skew dropped) and the canvas size.
struct PinholeCamera {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;
  int width = 0, height = 0;

  static PinholeCamera FromK(const Eigen::Matrix3d& K, int width, int height);
  // A larger canvas holding this image at (offset_x, offset_y): canvas pixel (c, r) samples
  // image point (c - offset_x + 0.5, r - offset_y + 0.5). The 3x canvas of calc_gt_info.py
  // is Canvas(width, height, 3 * width, 3 * height).
  PinholeCamera Canvas(int offset_x, int offset_y, int canvas_width, int canvas_height) const;
};

struct RenderOptions {
  // Cast rays only inside the projection of the model's 3D box (clamped to the canvas); the
  // whole canvas when a box corner has Z <= 0. Gives the same image as false.
  bool restrict_to_box = true;
  // Split bands of 4 rows over TBB tasks. The output does not depend on it; leave it off
  // when the caller already runs renders in parallel.
  bool parallel = false;
  // Trace 4x4 pixel tiles as 16-ray Embree packets (about 2.5x faster than single rays; the
  // images were identical to single-ray ones on every pose of the test data).
  bool packets = true;
  bool output_mask = false;     // fill RenderResult::mask
  bool output_normals = false;  // fill RenderResult::normals
};

struct RenderResult {
  DepthImage depth;  // canvas-sized; camera Z in mm (float), 0 = background
  // Filled on request: 1 where the object was hit (Mask layout, values 0/1).
  Mask mask;
  // Filled on request: unit normal in the camera frame at every pixel (row-major, zero for
  // background), oriented by the face winding (counter-clockwise = front, as in BOP models).
  std::vector<Eigen::Vector3f> normals;
  PixelBox cast_box;  // where rays were cast
  PixelBox hit_box;   // tight box around the hit pixels; empty when nothing was hit
};

// Depth of the rays cast in one render, without a canvas-sized buffer: canvas pixel (x, y)
// inside box is depth.at(x - box.x0, y - box.y0); everything outside box is background.
struct DepthPatch {
  PixelBox box;      // the cast box
  DepthImage depth;  // box-sized
  PixelBox hit_box;  // canvas coordinates; empty when nothing was hit
  float at(int x, int y) const {
    return x >= box.x0 && x < box.x1 && y >= box.y0 && y < box.y1 ? depth.at(x - box.x0, y - box.y0)
                                                                  : 0.0f;
  }
};

// Holds one ModelScene per obj_id. Add all models first; afterwards every const member may
// be called concurrently from many threads.
class Renderer {
 public:
  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  Renderer(Renderer&&) = default;
  Renderer& operator=(Renderer&&) = default;

  // Builds the scene of model.obj_id (replacing an existing one). Not thread-safe.
  void AddModel(const ObjectModel& model);
  bool HasModel(int obj_id) const { return scenes_.count(obj_id) > 0; }
  // Throws std::out_of_range for an unknown obj_id.
  const ModelScene& Scene(int obj_id) const;

  // Full render of the model at cam_from_model. A non-finite R or t gives an empty (all
  // background) image. R must be invertible; rays are mapped into the model frame with
  // cam_from_model.Inverse() (R^-1, = R^T for a rotation).
  RenderResult Render(int obj_id, const Pose& cam_from_model, const PinholeCamera& camera,
                      const RenderOptions& options = {}) const;

  // Same depth values as Render, stored for the cast box only (cheap for small objects on
  // large canvases). output_mask / output_normals are ignored.
  DepthPatch RenderPatch(int obj_id, const Pose& cam_from_model, const PinholeCamera& camera,
                         const RenderOptions& options = {}) const;

  // Depth only, W x H image with fx, fy, cx, cy from K.
  DepthImage RenderDepth(int obj_id, const Pose& cam_from_model, const Eigen::Matrix3d& K,
                         int width, int height, const RenderOptions& options = {}) const;
  // Depth on a canvas_width x canvas_height canvas that holds the image at
  // (offset_x, offset_y) (see PinholeCamera::Canvas).
  DepthImage RenderDepth(int obj_id, const Pose& cam_from_model, const Eigen::Matrix3d& K,
                         int offset_x, int offset_y, int canvas_width, int canvas_height,
                         const RenderOptions& options = {}) const;

  // Pixels where rays are cast for this pose (see RenderOptions::restrict_to_box).
  PixelBox CastBox(int obj_id, const Pose& cam_from_model, const PinholeCamera& camera) const;

 private:
  std::map<int, std::unique_ptr<ModelScene>> scenes_;
};

}  // namespace bopeval

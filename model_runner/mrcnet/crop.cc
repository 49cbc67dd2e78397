#include "model_runner/mrcnet/crop.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/image.h"

namespace bopeval {

CropBox MakeCropBox(const std::array<double, 4>& bbox_xywh, int image_width, int image_height,
                    double pad_scale) {
  const double x = bbox_xywh[0], y = bbox_xywh[1], w = bbox_xywh[2], h = bbox_xywh[3];
  // Python int(): truncation toward zero.
  const double x1 = std::trunc(x), y1 = std::trunc(y);
  const double x2 = std::trunc(x + w), y2 = std::trunc(y + h);
  CropBox box;
  box.centre = {std::min((x1 + x2) / 2.0, static_cast<double>(image_width)),
                std::min((y1 + y2) / 2.0, static_cast<double>(image_height))};
  const double bw = std::trunc(std::max(0.0, std::min(x2 - x1, static_cast<double>(image_width))));
  const double bh = std::trunc(std::max(0.0, std::min(y2 - y1, static_cast<double>(image_height))));
  box.side = pad_scale * std::max(bw, bh);
  if (!(box.side > 0.0)) throw std::invalid_argument("detection box has zero size");
  const double wr = (x2 - x1) / box.side, hr = (y2 - y1) / box.side;
  box.box_loc = {0.5 - wr / 2, 0.5 - hr / 2, 0.5 + wr / 2, 0.5 + hr / 2};
  return box;
}

Eigen::Matrix3d InplaneRotation(int k) {
  const float theta = static_cast<float>(k) * static_cast<float>(M_PI / 2.0);
  const float c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3f Rz;
  Rz << c, -s, 0.f, s, c, 0.f, 0.f, 0.f, 1.f;
  return Rz.cast<double>();
}

CropGeometry MakeCropGeometry(const CropBox& box, const Eigen::Matrix3d& K, int k, int crop_size) {
  CropGeometry g;
  g.rotation = k;
  g.side = box.side;
  g.rotated_cam_from_cam = InplaneRotation(k);
  g.rotated_image_from_image = K * g.rotated_cam_from_cam * K.inverse();
  const Eigen::Vector3d c =
      g.rotated_image_from_image * Eigen::Vector3d(box.centre.x(), box.centre.y(), 1.0);
  g.rotated_centre = c.head<2>() / c.z();
  const double r = crop_size / box.side;
  g.crop_from_rotated_image << r, 0, -r * (g.rotated_centre.x() - box.side / 2), 0, r,
      -r * (g.rotated_centre.y() - box.side / 2), 0, 0, 1;
  g.crop_from_image = (g.crop_from_rotated_image * g.rotated_image_from_image).topRows<2>();
  g.K_roi = g.crop_from_rotated_image * K;
  return g;
}

std::vector<float> WarpCropChw(const FloatImage& image,
                               const Eigen::Matrix<double, 2, 3>& crop_from_image, int crop_size) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M.topRows<2>() = crop_from_image;
  const Eigen::Matrix3d Minv = M.inverse();
  const int C = image.channels, W = image.width, H = image.height;
  const size_t plane = static_cast<size_t>(crop_size) * crop_size;
  std::vector<float> out(plane * C, 0.0f);
  for (int row = 0; row < crop_size; ++row) {
    for (int col = 0; col < crop_size; ++col) {
      const double sx = Minv(0, 0) * col + Minv(0, 1) * row + Minv(0, 2);
      const double sy = Minv(1, 0) * col + Minv(1, 1) * row + Minv(1, 2);
      if (!std::isfinite(sx) || !std::isfinite(sy)) continue;
      const double fx0 = std::floor(sx), fy0 = std::floor(sy);
      if (fx0 < -1 || fy0 < -1 || fx0 >= W || fy0 >= H) continue;
      const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
      const double ax = sx - fx0, ay = sy - fy0;
      const double wts[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
      const int xs[4] = {x0, x0 + 1, x0, x0 + 1};
      const int ys[4] = {y0, y0, y0 + 1, y0 + 1};
      const size_t o = static_cast<size_t>(row) * crop_size + col;
      for (int n = 0; n < 4; ++n) {
        if (xs[n] < 0 || ys[n] < 0 || xs[n] >= W || ys[n] >= H) continue;
        const float* px = &image.data[(static_cast<size_t>(ys[n]) * W + xs[n]) * C];
        for (int ch = 0; ch < C; ++ch) out[ch * plane + o] += static_cast<float>(wts[n] * px[ch]);
      }
    }
  }
  return out;
}

std::array<double, 4> RotateBoxLoc(const std::array<double, 4>& b, const Eigen::Matrix3d& Rz) {
  Eigen::Matrix3d Tc = Eigen::Matrix3d::Identity();
  Tc(0, 2) = -0.5;
  Tc(1, 2) = -0.5;
  const Eigen::Matrix3d T = Tc.inverse() * Rz * Tc;
  double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;
  for (const auto& [x, y] : {std::pair{b[0], b[1]}, std::pair{b[0], b[3]}, std::pair{b[2], b[1]},
                             std::pair{b[2], b[3]}}) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(x, y, 1.0);
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  return {xmin, ymin, xmax, ymax};
}

BoxMapRect BoxMapFromNormalisedBox(const std::array<double, 4>& box, double delta, int crop_size) {
  if (box[0] < 0 && box[1] < 0 && box[2] < 0 && box[3] < 0) return {};
  const double w = box[2] - box[0], h = box[3] - box[1];
  const double xmin = box[0] - delta * w, xmax = box[2] + delta * w;
  const double ymin = box[1] - delta * h, ymax = box[3] + delta * h;
  BoxMapRect r;
  r.x0 = std::max(static_cast<int>(std::nearbyint(crop_size * xmin)), 0);
  r.y0 = std::max(static_cast<int>(std::nearbyint(crop_size * ymin)), 0);
  r.x1 = std::min(static_cast<int>(std::nearbyint(crop_size * xmax)), crop_size);
  r.y1 = std::min(static_cast<int>(std::nearbyint(crop_size * ymax)), crop_size);
  return r;
}

BoxMapRect BoxMapFromSilhouette(const std::vector<std::uint8_t>& mask, int crop_size,
                                double delta) {
  int cmin = crop_size, rmin = crop_size, cmax = -1, rmax = -1;
  for (int row = 0; row < crop_size; ++row) {
    for (int col = 0; col < crop_size; ++col) {
      if (!mask[static_cast<size_t>(row) * crop_size + col]) continue;
      cmin = std::min(cmin, col);
      cmax = std::max(cmax, col);
      rmin = std::min(rmin, row);
      rmax = std::max(rmax, row);
    }
  }
  if (cmax < 0) return {};
  const double s = crop_size;
  return BoxMapFromNormalisedBox({cmin / s, rmin / s, cmax / s, rmax / s}, delta, crop_size);
}

std::vector<float> RasterizeBoxMap(const BoxMapRect& rect, int crop_size) {
  std::vector<float> map(static_cast<size_t>(crop_size) * crop_size, 0.0f);
  for (int row = std::max(rect.y0, 0); row < std::min(rect.y1, crop_size); ++row)
    for (int col = std::max(rect.x0, 0); col < std::min(rect.x1, crop_size); ++col)
      map[static_cast<size_t>(row) * crop_size + col] = 1.0f;
  return map;
}

Eigen::Vector3d FovVector(const CropGeometry& g, const CropBox& box, const Eigen::Matrix3d& K,
                          FovMode mode) {
  const double fx = K(0, 0), fy = K(1, 1);
  const Eigen::Vector2d ref =
      mode == FovMode::kOfficial ? box.centre : Eigen::Vector2d(K(0, 2), K(1, 2));
  return {(g.rotated_centre.x() - ref.x()) / fx, (g.rotated_centre.y() - ref.y()) / fy,
          g.side / fx};
}

BoxMapRect InputBoxRect(const CropBox& box, const CropGeometry& g, int crop_size) {
  return BoxMapFromNormalisedBox(RotateBoxLoc(box.box_loc, g.rotated_cam_from_cam), 0.125,
                                 crop_size);
}

Eigen::Vector3d Fov2Vector(const Eigen::Vector3d& t0, const CropBox& box,
                           const Eigen::Matrix3d& K) {
  return {t0.x() / t0.z(), t0.y() / t0.z(), box.side / K(0, 0)};
}

FloatImage LoadBgrImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string(), 0, "", "image file missing");
  const RgbImage m = LoadRgbImage(path);  // InputError for anything but a PNG, JPEG or TIFF
  FloatImage img;
  img.width = m.width;
  img.height = m.height;
  img.channels = 3;
  img.data.resize(m.data.size());
  for (size_t i = 0; i < m.data.size(); i += 3) {  // RGB -> BGR, as OpenCV's imread gave it
    img.data[i] = static_cast<float>(m.data[i + 2]);
    img.data[i + 1] = static_cast<float>(m.data[i + 1]);
    img.data[i + 2] = static_cast<float>(m.data[i]);
  }
  return img;
}

}  // namespace bopeval

// MRC-Net's per-detection crop geometry (spec §2): the square crop around a detection box,
// the in-plane TTA rotation K Rz K^-1 about the principal point, the crop warp and crop
// intrinsics, the 4th "bounding-box" input channel and the perspective ("fov") vector.
// Integer pixel coordinates are pixel centres (OpenCV convention).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "model_runner/mrcnet/site.h"

namespace bopeval {

// The square crop of one detection (spec §2.1).
struct CropBox {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // c, image pixels
  double side = 0.0;                                 // s = 1.5 max(bw, bh), not clamped
  // Box inside the crop, normalised crop coordinates [x0, y0, x1, y1].
  std::array<double, 4> box_loc{0, 0, 0, 0};
};

// bbox = [x, y, w, h] (BOP detections, floats). Image size W x H.
CropBox MakeCropBox(const std::array<double, 4>& bbox_xywh, int image_width, int image_height,
                    double pad_scale = 1.5);

// Rz of TTA rotation k (theta = k pi / 2), with float32 entries as in the official code.
Eigen::Matrix3d InplaneRotation(int k);

// Everything one (rotated) crop needs. Transforms are named b_from_a (maps frame a to frame b,
// core/pose.h); the image ones act on homogeneous pixel coordinates (x, y, 1).
struct CropGeometry {
  int rotation = 0;  // TTA index k
  // Rz: the virtual camera of crop k is the real one turned about its optical axis.
  Eigen::Matrix3d rotated_cam_from_cam = Eigen::Matrix3d::Identity();
  // T_rot = K Rz K^-1.
  Eigen::Matrix3d rotated_image_from_image = Eigen::Matrix3d::Identity();
  // c' = rotated_image_from_image (c, 1).
  Eigen::Vector2d rotated_centre = Eigen::Vector2d::Zero();
  // T_img2roi: scale and shift of the rotated image into the crop (pixels).
  Eigen::Matrix3d crop_from_rotated_image = Eigen::Matrix3d::Identity();
  // M = (crop_from_rotated_image rotated_image_from_image), top rows.
  Eigen::Matrix<double, 2, 3> crop_from_image;
  // crop_from_rotated_image K: the intrinsics of the crop (of the rotated camera).
  Eigen::Matrix3d K_roi = Eigen::Matrix3d::Identity();
  double side = 0.0;
};

CropGeometry MakeCropGeometry(const CropBox& box, const Eigen::Matrix3d& K, int k,
                              int crop_size = kMrcCropSize);

// An interleaved float image (row-major, channels innermost).
struct FloatImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> data;
  float at(int x, int y, int c) const {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

// Reads a PNG, JPEG or TIFF image as 3-channel BGR float (0..255), as OpenCV's imread gave it.
// Throws InputError naming the file when it is missing or unreadable.
FloatImage LoadBgrImage(const std::filesystem::path& path);

// crop(p) = image(M^-1 p): bilinear, each of the 4 neighbours outside the image counts as 0
// (kornia warp_affine / grid_sample with zeros padding, align_corners=True). Returns a
// crop_size x crop_size planar (CHW) float buffer of the image's channels, values unchanged.
std::vector<float> WarpCropChw(const FloatImage& image,
                               const Eigen::Matrix<double, 2, 3>& crop_from_image,
                               int crop_size = kMrcCropSize);

// A half-open pixel rectangle [x0, x1) x [y0, y1) of the box map; empty = all-zero map.
struct BoxMapRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

// box_loc rotated about the crop centre by Rz (spec §2.4 step 1): the axis-aligned box of the
// 4 transformed corners.
std::array<double, 4> RotateBoxLoc(const std::array<double, 4>& box_loc, const Eigen::Matrix3d& Rz);
// Steps 2-4: dilation by delta times the size, to pixels (round half to even, clamped), all
// zeros when all four values are < 0.
BoxMapRect BoxMapFromNormalisedBox(const std::array<double, 4>& box, double delta = 0.125,
                                   int crop_size = kMrcCropSize);
// Box of a render silhouette (spec §7): (min col, min row, max col, max row) / size, then the
// same dilation. mask is crop_size^2, row-major, nonzero = object. Empty mask -> empty rect.
BoxMapRect BoxMapFromSilhouette(const std::vector<std::uint8_t>& mask, int crop_size = kMrcCropSize,
                                double delta = 0.125);
// 1 inside rect, 0 elsewhere; crop_size^2 row-major.
std::vector<float> RasterizeBoxMap(const BoxMapRect& rect, int crop_size = kMrcCropSize);

// Which centre the first two entries of the stage-1 fov vector subtract (spec §2.5).
enum class FovMode {
  kOfficial,  // the released inference script: the box centre -> (T_rot c - c) / f
  kTraining,  // bop_dataset.py: the principal point -> (c' - pp) / f
};
// (., ., s / fx) as fed to the stage-1 heads.
Eigen::Vector3d FovVector(const CropGeometry& geometry, const CropBox& box,
                          const Eigen::Matrix3d& K, FovMode mode);

// The 4th input channel's rectangle of crop `geometry` (spec §2.4): the detection's box_loc
// turned with the crop, dilated, in crop pixels. Shared by the runner and the training samples.
BoxMapRect InputBoxRect(const CropBox& box, const CropGeometry& geometry,
                        int crop_size = kMrcCropSize);
// The stage-2 perspective vector of the classified translation t0 (spec §6):
// (t0x / t0z, t0y / t0z, s / fx).
Eigen::Vector3d Fov2Vector(const Eigen::Vector3d& t0, const CropBox& box, const Eigen::Matrix3d& K);

}  // namespace bopeval

// Depth images (16-bit PNG/TIFF), binary masks and 8-bit RGB images.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bopeval {

// Row-major float image; depth in mm, 0 = no measurement.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> data;
  float at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
  float& at(int x, int y) { return data[static_cast<size_t>(y) * width + x]; }
};

// Reads a 16-bit single-channel depth image and converts it to mm as
// bop_toolkit does: float32(raw) * float32(depth_scale). Throws InputError for a
// missing file, a non-16-bit image or a header size (checked before any pixel buffer is
// allocated) over the readers' caps or (when expected_* > 0) not the expected one: field
// "width" or "height".
DepthImage LoadDepthImage(const std::filesystem::path& path, double depth_scale,
                          int expected_width = 0, int expected_height = 0);

// Rows [row_begin, row_end) of the depth image at path into *out (resized to width x height;
// its buffer is reused from call to call), with the values LoadDepthImage gives there; rows
// outside the range are left unspecified. Same checks of the file and its header. A
// non-interlaced PNG is decoded only up to row_end (row_end <= row_begin: the header only),
// so damage after those rows goes unnoticed.
void LoadDepthImageRows(const std::filesystem::path& path, double depth_scale, int expected_width,
                        int expected_height, int row_begin, int row_end, DepthImage* out);

// Binary mask (0/255 in files). Row-major, 1 byte per pixel.
struct Mask {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;
};
// InputError (field "width" or "height") when the PNG header's size is over the readers' caps
// (16384 a side, 32 Mpx) or, with expected_* > 0, not the image size: checked before any pixel
// buffer is allocated.
Mask LoadMask(const std::filesystem::path& path, int expected_width = 0, int expected_height = 0);
// The tight box of the mask's non-zero pixels as [x, y, width, height] (COCO's and BOP's bbox
// layout, whole pixels); false, and box untouched, when the mask has none.
bool MaskBbox(const Mask& m, double box[4]);
// 8-bit PNG with 0/255 values; written atomically.
void SaveMaskPng(const std::filesystem::path& path, const Mask& mask);
// 16-bit PNG depth: round(depth_mm / depth_scale); written atomically.
void SaveDepthPng(const std::filesystem::path& path, const DepthImage& depth_mm,
                  double depth_scale);

// 8-bit RGB image, row-major, 3 bytes per pixel (R, G, B).
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;  // 3 * width * height
  std::uint8_t* at(int x, int y) { return &data[3 * (static_cast<size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const {
    return &data[3 * (static_cast<size_t>(y) * width + x)];
  }
};
// PNG (zlib level 1: fast, the images are mostly smooth), written atomically.
void SaveRgbPng(const std::filesystem::path& path, const RgbImage& image);
// The PNG bytes OpenCV's imencode(".png") gives with its default settings (Sub filter, zlib
// level 1): the report's overlay images.
std::string EncodeRgbPng(const RgbImage& image);
// A PNG, JPEG or TIFF image as 8-bit RGB (gray as three equal channels, 16-bit PNG and TIFF
// samples cut to their high byte). InputError, with nothing printed, for anything else, and
// (field "width" or "height", before any pixel buffer is allocated) for a header size over the
// readers' caps (16384 a side, 32 Mpx) or, with expected_* > 0, not the expected one.
RgbImage LoadRgbImage(const std::filesystem::path& path, int expected_width = 0,
                      int expected_height = 0);

}  // namespace bopeval

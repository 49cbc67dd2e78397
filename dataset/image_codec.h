// The codecs behind dataset/image.h (PNG writing, JPEG and TIFF reading); image.cc's own
// PNG readers use libspng and libdeflate. Used inside the dataset library only.
#pragma once

#include <string>
#include <vector>

#include "dataset/image.h"

namespace bopeval {

// PNG bytes as OpenCV 4.6's imencode(".png") writes them: compression_level -1 is OpenCV's
// default (Sub filter, zlib level 1, RLE), 0-9 is IMWRITE_PNG_COMPRESSION. Rows top-down,
// 16-bit samples host-endian; channels 1 (gray) or 3 (R, G, B).
std::string EncodePng(const void* pixels, int width, int height, int channels, int bit_depth,
                      int compression_level);

bool HasPngSignature(const std::string& bytes);
bool HasJpegSignature(const std::string& bytes);
bool HasTiffSignature(const std::string& bytes);
// Gray JPEGs and TIFFs come back as three equal channels. InputError for a broken file.
RgbImage DecodeJpegRgb(const std::string& bytes, const std::string& file);
RgbImage DecodeTiffRgb(const std::string& bytes, const std::string& file);

// A TIFF depth image: values filled only for one channel of 16-bit unsigned or 32-bit float
// samples (the caller reports any other format from the fields).
struct TiffDepth {
  int width = 0, height = 0, channels = 0;
  bool sixteen_bit_uint = false, float32 = false, eight_bit = false;
  std::vector<float> values;  // raw sample values, row-major
};
TiffDepth DecodeTiffDepth(const std::string& bytes, const std::string& file);

}  // namespace bopeval

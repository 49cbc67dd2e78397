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

// The most any image read takes from its header, whatever the caller expects: a header can
// never ask for gigabytes (BOP's largest images are a few megapixels).
constexpr long long kMaxImageSide = 16384;
constexpr long long kMaxImagePixels = 1LL << 25;  // 32 Mpx
// The size a header gives, checked before any pixel buffer is allocated: InputError (field
// "width" or "height", naming the file) when it is 0, over the caps above, or (expected_* > 0)
// not the size the caller expects (the dataset's or camera's image size).
void CheckImageHeaderSize(const std::string& file, const char* what, long long width,
                          long long height, int expected_width, int expected_height);

bool HasPngSignature(const std::string& bytes);
bool HasJpegSignature(const std::string& bytes);
bool HasTiffSignature(const std::string& bytes);
// Gray JPEGs and TIFFs come back as three equal channels. InputError for a broken file.
// The header's size goes through CheckImageHeaderSize first.
RgbImage DecodeJpegRgb(const std::string& bytes, const std::string& file, int expected_width = 0,
                       int expected_height = 0);
RgbImage DecodeTiffRgb(const std::string& bytes, const std::string& file, int expected_width = 0,
                       int expected_height = 0);

// A TIFF depth image: values filled only for one channel of 16-bit unsigned or 32-bit float
// samples (the caller reports any other format from the fields). The header's size goes
// through CheckImageHeaderSize before the values are allocated.
struct TiffDepth {
  int width = 0, height = 0, channels = 0;
  bool sixteen_bit_uint = false, float32 = false, eight_bit = false;
  std::vector<float> values;  // raw sample values, row-major
};
TiffDepth DecodeTiffDepth(const std::string& bytes, const std::string& file, int expected_width = 0,
                          int expected_height = 0);

}  // namespace bopeval

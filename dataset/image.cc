#include "dataset/image.h"

#include <fmt/format.h>
#include <libdeflate.h>
#include <spng.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/image_codec.h"
#include "dataset/json_io.h"

namespace bopeval {

namespace {

void CheckDepthSize(const std::string& file, int width, int height, int expected_width,
                    int expected_height) {
  CheckImageHeaderSize(file, "depth image", width, height, expected_width, expected_height);
}

// libspng's own size limit is lifted: CheckImageHeaderSize judges the header (its message
// names the field), before any pixel buffer is allocated.
void SetSpngLimits(spng_ctx* ctx) { spng_set_image_limits(ctx, 0x7fffffff, 0x7fffffff); }

// BOP depth is one 16-bit channel (a float32 TIFF is read too). An RGB image or an 8-bit one
// is no depth map: reading it would score against made-up distances.
void CheckDepthFormat(const std::string& file, int channels, bool depth_ok, bool eight_bit) {
  if (channels != 1)
    throw InputError(
        file, 0, "",
        fmt::format("depth image has {} channels, expected one 16-bit channel", channels));
  if (!depth_ok)
    throw InputError(file, 0, "",
                     eight_bit ? std::string("depth image is 8-bit, expected one 16-bit channel")
                               : std::string("depth image must be 16-bit unsigned"));
}

[[noreturn]] void FailSpng(const std::string& file, int err, const char* what = "depth image") {
  throw InputError(file, 0, "", fmt::format("cannot decode {}: {}", what, spng_strerror(err)));
}

// A whole PNG through libspng in `fmt` (SPNG_FMT_G8, RGB8 or RGBA16): libspng prints nothing,
// where OpenCV's libpng prints "libpng error: ..." on stderr for every broken file.
struct DecodedPng {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bytes;
};
// The header's size is checked first (CheckImageHeaderSize with expected_*).
DecodedPng DecodePngAs(const std::string& bytes, const std::string& file, const char* what,
                       int fmt_for_gray, int fmt_other, int expected_width, int expected_height) {
  std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)> ctx(spng_ctx_new(0), &spng_ctx_free);
  if (!ctx) throw std::bad_alloc();
  SetSpngLimits(ctx.get());
  const auto fail = [&](int err) { FailSpng(file, err, what); };
  if (int e = spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size())) fail(e);
  spng_ihdr ihdr{};
  if (int e = spng_get_ihdr(ctx.get(), &ihdr)) fail(e);
  CheckImageHeaderSize(file, what, ihdr.width, ihdr.height, expected_width, expected_height);
  const int fmt = ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE && ihdr.bit_depth <= 8 ? fmt_for_gray
                                                                                      : fmt_other;
  DecodedPng out;
  out.width = static_cast<int>(ihdr.width);
  out.height = static_cast<int>(ihdr.height);
  size_t size = 0;
  if (int e = spng_decoded_image_size(ctx.get(), fmt, &size)) fail(e);
  out.bytes.resize(size);
  if (int e = spng_decode_image(ctx.get(), out.bytes.data(), size, fmt, 0)) fail(e);
  if (fmt == SPNG_FMT_RGBA16) {  // to one byte per pixel: non-zero where R, G or B is
    std::vector<std::uint8_t> any(static_cast<size_t>(out.width) * out.height);
    const auto* px = reinterpret_cast<const std::uint16_t*>(out.bytes.data());
    for (size_t i = 0; i < any.size(); ++i)
      any[i] = (px[4 * i] | px[4 * i + 1] | px[4 * i + 2]) != 0;
    out.bytes = std::move(any);
  }
  return out;
}

// A libspng decoder over `bytes` with the header read and checked: 16-bit single channel
// (CheckDepthFormat), the expected size (CheckDepthSize).
struct SpngDepth {
  std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)> ctx{nullptr, &spng_ctx_free};
  spng_ihdr ihdr{};
};
SpngDepth OpenSpngDepth(const std::string& bytes, const std::string& file, int expected_width,
                        int expected_height) {
  SpngDepth png;
  png.ctx.reset(spng_ctx_new(0));
  if (!png.ctx) throw std::bad_alloc();
  // BOP images are at most a few thousand pixels a side; CheckDepthSize stops a hostile
  // header from asking for gigabytes before the data is read.
  SetSpngLimits(png.ctx.get());
  if (int e = spng_set_png_buffer(png.ctx.get(), bytes.data(), bytes.size())) FailSpng(file, e);
  if (int e = spng_get_ihdr(png.ctx.get(), &png.ihdr)) FailSpng(file, e);
  const spng_ihdr& ihdr = png.ihdr;
  const int channels = ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE         ? 1
                       : ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE_ALPHA ? 2
                       : ihdr.color_type == SPNG_COLOR_TYPE_TRUECOLOR_ALPHA ? 4
                                                                            : 3;
  CheckDepthFormat(file, channels, ihdr.bit_depth == 16, ihdr.bit_depth == 8);
  CheckDepthSize(file, static_cast<int>(ihdr.width), static_cast<int>(ihdr.height), expected_width,
                 expected_height);
  return png;
}

// PNG depth through libspng: no message of its own on stderr (a broken file is one
// InputError), and it decodes straight into 16-bit host-endian rows.
DepthImage DecodePngDepth(const std::string& bytes, const std::string& file, float scale,
                          int expected_width, int expected_height) {
  const SpngDepth png = OpenSpngDepth(bytes, file, expected_width, expected_height);
  spng_ctx* ctx = png.ctx.get();
  const auto fail = [&](int err) { FailSpng(file, err); };
  const spng_ihdr& ihdr = png.ihdr;
  const int width = static_cast<int>(ihdr.width), height = static_cast<int>(ihdr.height);
  size_t size = 0;
  if (int e = spng_decoded_image_size(ctx, SPNG_FMT_PNG, &size)) fail(e);
  std::vector<std::uint16_t> raw(size / 2);
  if (int e = spng_decode_image(ctx, raw.data(), size, SPNG_FMT_PNG, 0)) fail(e);
  DepthImage d;
  d.width = width;
  d.height = height;
  d.data.resize(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) d.data[i] = static_cast<float>(raw[i]) * scale;
  return d;
}

// Reads a whole file into buf (reused between calls).
void ReadFileInto(const std::filesystem::path& path, std::string* buf) {
  std::unique_ptr<FILE, decltype(&std::fclose)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path.string(), 0, "", "cannot open file (missing or unreadable)");
  buf->clear();
  char chunk[1 << 16];
  size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, f.get())) > 0) buf->append(chunk, n);
  if (std::ferror(f.get()))
    throw InputError(path.string(), 0, "", "cannot open file (missing or unreadable)");
}

// LoadDepthImageRows for a PNG; false for an interlaced one (rows do not come in order).
bool DecodePngDepthRows(const std::string& bytes, const std::string& file, float scale,
                        int expected_width, int expected_height, int row_begin, int row_end,
                        DepthImage* out) {
  const SpngDepth png = OpenSpngDepth(bytes, file, expected_width, expected_height);
  spng_ctx* ctx = png.ctx.get();
  const auto fail = [&](int err) { FailSpng(file, err); };
  const spng_ihdr& ihdr = png.ihdr;
  const int width = static_cast<int>(ihdr.width), height = static_cast<int>(ihdr.height);
  if (ihdr.interlace_method != SPNG_INTERLACE_NONE) return false;
  out->width = width;
  out->height = height;
  out->data.resize(static_cast<size_t>(width) * height);
  row_begin = std::max(row_begin, 0);
  row_end = std::min(row_end, height);
  if (row_end <= row_begin) return true;
  size_t size = 0;
  if (int e = spng_decoded_image_size(ctx, SPNG_FMT_PNG, &size)) fail(e);
  if (int e = spng_decode_image(ctx, nullptr, 0, SPNG_FMT_PNG, SPNG_DECODE_PROGRESSIVE)) fail(e);
  thread_local std::vector<std::uint16_t> row;
  row.resize(static_cast<size_t>(width));
  for (int y = 0; y < row_end; ++y) {
    const int e = spng_decode_row(ctx, row.data(), row.size() * 2);
    if (e != 0 && !(e == SPNG_EOI && y == height - 1)) fail(e);
    if (y < row_begin) continue;
    float* dst = out->data.data() + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x)
      dst[x] = static_cast<float>(row[static_cast<size_t>(x)]) * scale;
  }
  return true;
}

// The common BOP depth PNG (IHDR, IDAT..., IEND; 16-bit grayscale, not interlaced) decoded
// with libdeflate, about twice as fast as zlib's inflate, and unfiltered here: rows
// [row_begin, row_end) into *out as LoadDepthImage would give them. Every chunk's CRC is
// checked, and the zlib stream's Adler-32. Returns false for anything else (other chunks or
// formats, a damaged file): the caller then decodes with libspng, which gives the verdict.
bool DecodeSimplePngDepthRows(const std::string& bytes, float scale, int expected_width,
                              int expected_height, int row_begin, int row_end, DepthImage* out) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  auto be32 = [&](size_t at) {
    return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
           (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
  };
  thread_local std::vector<unsigned char> idat;
  idat.clear();
  size_t at = 8;
  int width = 0, height = 0;
  bool seen_ihdr = false, seen_iend = false;
  while (at + 12 <= n && !seen_iend) {
    const std::uint32_t len = be32(at);
    if (len > n - at - 12) return false;
    const unsigned char* type = b + at + 4;
    const unsigned char* data = b + at + 8;
    if (libdeflate_crc32(0, type, len + 4) != be32(at + 8 + len)) return false;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (seen_ihdr || at != 8 || len != 13) return false;
      const std::uint32_t w = be32(at + 8), h = be32(at + 12);
      // 16-bit, grayscale, deflate, adaptive filtering, no interlace; libspng's size limit.
      if (w == 0 || h == 0 || w > kMaxImageSide || h > kMaxImageSide ||
          static_cast<long long>(w) * h > kMaxImagePixels || data[8] != 16 || data[9] != 0 ||
          data[10] != 0 || data[11] != 0 || data[12] != 0)
        return false;
      width = static_cast<int>(w);
      height = static_cast<int>(h);
      seen_ihdr = true;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      if (!seen_ihdr) return false;
      idat.insert(idat.end(), data, data + len);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      if (len != 0 || idat.empty()) return false;
      seen_iend = true;
    } else {
      return false;
    }
    at += 12 + static_cast<size_t>(len);
  }
  if (!seen_iend || at != n) return false;
  if ((expected_width > 0 && width != expected_width) ||
      (expected_height > 0 && height != expected_height))
    return false;
  row_begin = std::max(row_begin, 0);
  row_end = std::min(row_end, height);
  out->width = width;
  out->height = height;
  out->data.resize(static_cast<size_t>(width) * height);
  if (row_end <= row_begin) return true;  // the header only
  const size_t stride = 1 + 2 * static_cast<size_t>(width);
  thread_local std::vector<unsigned char> raw;
  raw.resize(stride * static_cast<size_t>(height));
  thread_local std::unique_ptr<libdeflate_decompressor, decltype(&libdeflate_free_decompressor)>
      dec(libdeflate_alloc_decompressor(), &libdeflate_free_decompressor);
  if (!dec) throw std::bad_alloc();
  // The stream must fill the image exactly (libdeflate checks the Adler-32).
  if (libdeflate_zlib_decompress(dec.get(), idat.data(), idat.size(), raw.data(), raw.size(),
                                 nullptr) != LIBDEFLATE_SUCCESS)
    return false;
  // Unfilter rows [0, row_end) in place (2 bytes per pixel: the left neighbour is 2 back).
  const size_t row_bytes = stride - 1;
  for (int y = 0; y < row_end; ++y) {
    unsigned char* cur = raw.data() + static_cast<size_t>(y) * stride;
    const unsigned char filter = cur[0];
    unsigned char* x = cur + 1;
    const unsigned char* up = y > 0 ? x - stride : nullptr;
    switch (filter) {
      case 0:
        break;
      case 1:
        for (size_t i = 2; i < row_bytes; ++i) x[i] = static_cast<unsigned char>(x[i] + x[i - 2]);
        break;
      case 2:
        if (up)
          for (size_t i = 0; i < row_bytes; ++i) x[i] = static_cast<unsigned char>(x[i] + up[i]);
        break;
      case 3:
        for (size_t i = 0; i < row_bytes; ++i) {
          const unsigned a = i >= 2 ? x[i - 2] : 0, u = up ? up[i] : 0;
          x[i] = static_cast<unsigned char>(x[i] + ((a + u) >> 1));
        }
        break;
      case 4:
        for (size_t i = 0; i < row_bytes; ++i) {
          const int a = i >= 2 ? x[i - 2] : 0, u = up ? up[i] : 0,
                    c = (up && i >= 2) ? up[i - 2] : 0;
          const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
          const int pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? u : c);
          x[i] = static_cast<unsigned char>(x[i] + pred);
        }
        break;
      default:
        return false;
    }
  }
  for (int y = row_begin; y < row_end; ++y) {
    const unsigned char* x = raw.data() + static_cast<size_t>(y) * stride + 1;
    float* dst = out->data.data() + static_cast<size_t>(y) * width;
    for (int i = 0; i < width; ++i)
      dst[i] = static_cast<float>((unsigned{x[2 * i]} << 8) | x[2 * i + 1]) * scale;
  }
  return true;
}

}  // namespace

void LoadDepthImageRows(const std::filesystem::path& path, double depth_scale, int expected_width,
                        int expected_height, int row_begin, int row_end, DepthImage* out) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "depth image not found");
  thread_local std::string bytes;
  ReadFileInto(path, &bytes);
  const float scale = static_cast<float>(depth_scale);
  if (HasPngSignature(bytes) && DecodeSimplePngDepthRows(bytes, scale, expected_width,
                                                         expected_height, row_begin, row_end, out))
    return;
  if (HasPngSignature(bytes) &&
      DecodePngDepthRows(bytes, file, static_cast<float>(depth_scale), expected_width,
                         expected_height, row_begin, row_end, out))
    return;
  *out = LoadDepthImage(path, depth_scale, expected_width, expected_height);
}

DepthImage LoadDepthImage(const std::filesystem::path& path, double depth_scale, int expected_width,
                          int expected_height) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "depth image not found");
  const float scale = static_cast<float>(depth_scale);
  const std::string bytes = ReadFileText(path);
  if (HasPngSignature(bytes))
    return DecodePngDepth(bytes, file, scale, expected_width, expected_height);
  // A TIFF (float32 depth, say) through libtiff; nothing else.
  if (bytes.empty()) throw InputError(file, 0, "", "depth image file is empty");
  if (!HasTiffSignature(bytes))
    throw InputError(file, 0, "", "depth image is not a PNG or TIFF file");
  TiffDepth raw = DecodeTiffDepth(bytes, file, expected_width, expected_height);
  CheckDepthFormat(file, raw.channels, raw.sixteen_bit_uint || raw.float32, raw.eight_bit);
  CheckDepthSize(file, raw.width, raw.height, expected_width, expected_height);
  DepthImage d;
  d.width = raw.width;
  d.height = raw.height;
  d.data = std::move(raw.values);
  for (float& v : d.data) v *= scale;
  return d;
}

bool MaskBbox(const Mask& m, double box[4]) {
  int x0 = m.width, x1 = -1, y0 = m.height, y1 = -1;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      if (m.data[static_cast<size_t>(y) * m.width + x]) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) return false;
  box[0] = x0;
  box[1] = y0;
  box[2] = x1 - x0 + 1;
  box[3] = y1 - y0 + 1;
  return true;
}

Mask LoadMask(const std::filesystem::path& path, int expected_width, int expected_height) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "mask image not found");
  const std::string bytes = ReadFileText(path);
  if (!HasPngSignature(bytes)) throw InputError(file, 0, "", "mask image is not a PNG file");
  // 8-bit gray (what BOP writes) as is; any other PNG: non-zero where a colour channel is.
  DecodedPng png = DecodePngAs(bytes, file, "mask image", SPNG_FMT_G8, SPNG_FMT_RGBA16,
                               expected_width, expected_height);
  Mask out;
  out.width = png.width;
  out.height = png.height;
  out.data = std::move(png.bytes);
  for (std::uint8_t& v : out.data) v = v > 0;
  return out;
}

void SaveMaskPng(const std::filesystem::path& path, const Mask& mask) {
  std::vector<std::uint8_t> m(mask.data.size());
  for (size_t i = 0; i < m.size(); ++i) m[i] = mask.data[i] ? 255 : 0;
  WriteFileAtomic(path, EncodePng(m.data(), mask.width, mask.height, 1, 8, 3));
}

void SaveDepthPng(const std::filesystem::path& path, const DepthImage& d, double depth_scale) {
  std::vector<std::uint16_t> m(d.data.size());
  for (size_t i = 0; i < m.size(); ++i) {
    const double v = std::round(d.data[i] / depth_scale);
    m[i] = static_cast<std::uint16_t>(std::clamp(v, 0.0, 65535.0));
  }
  WriteFileAtomic(path, EncodePng(m.data(), d.width, d.height, 1, 16, 3));
}

namespace {
std::string EncodeRgb(const RgbImage& image, int compression_level, const char* caller) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * 3)
    throw std::invalid_argument(std::string(caller) +
                                ": data size does not match width x height x 3");
  return EncodePng(image.data.data(), image.width, image.height, 3, 8, compression_level);
}
}  // namespace

void SaveRgbPng(const std::filesystem::path& path, const RgbImage& image) {
  WriteFileAtomic(path, EncodeRgb(image, 1, "SaveRgbPng"));
}

std::string EncodeRgbPng(const RgbImage& image) { return EncodeRgb(image, -1, "EncodeRgbPng"); }

RgbImage LoadRgbImage(const std::filesystem::path& path, int expected_width, int expected_height) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "image not found");
  const std::string bytes = ReadFileText(path);
  if (HasPngSignature(bytes)) {
    DecodedPng png = DecodePngAs(bytes, file, "image", SPNG_FMT_RGB8, SPNG_FMT_RGB8, expected_width,
                                 expected_height);
    RgbImage out;
    out.width = png.width;
    out.height = png.height;
    out.data = std::move(png.bytes);
    return out;
  }
  if (HasJpegSignature(bytes)) return DecodeJpegRgb(bytes, file, expected_width, expected_height);
  if (HasTiffSignature(bytes)) return DecodeTiffRgb(bytes, file, expected_width, expected_height);
  throw InputError(file, 0, "", "image is not a PNG, JPEG or TIFF file");
}

}  // namespace bopeval

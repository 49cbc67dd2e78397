// Image encoding and the non-PNG decoders, without OpenCV's imgcodecs (its 120 shared
// libraries, GDAL and GDCM among them, cost every bopeval process about 150 ms to load):
//  * PNG writing through libpng with OpenCV 4.6's imencode(".png") settings, so the files are
//    the bytes OpenCV wrote (same libpng, same zlib);
//  * JPEG through libjpeg(-turbo), TIFF through libtiff; neither prints on stderr.
#include <fmt/format.h>
#include <png.h>
#include <tiffio.h>
#include <zlib.h>

#include <algorithm>
#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

// jpeglib.h uses size_t and FILE without including their headers.
#include <jpeglib.h>

#include "core/input_error.h"
#include "dataset/image.h"
#include "dataset/image_codec.h"

namespace bopeval {

// ---- PNG writing

namespace {

void AppendToString(png_structp png, png_bytep data, png_size_t size) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), size);
}
void NoFlush(png_structp) {}
[[noreturn]] void PngWriteError(png_structp png, png_const_charp msg) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = msg;
  png_longjmp(png, 1);
}
void PngWriteWarning(png_structp, png_const_charp) {}

}  // namespace

std::string EncodePng(const void* pixels, int width, int height, int channels, int bit_depth,
                      int compression_level) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) ||
      (bit_depth != 8 && bit_depth != 16) || compression_level < -1 || compression_level > 9)
    throw std::invalid_argument(fmt::format("EncodePng: cannot write {}x{}, {} channels, {} bit",
                                            width, height, channels, bit_depth));
  std::string error;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, PngWriteError, PngWriteWarning);
  if (!png) throw std::bad_alloc();
  png_infop info = png_create_info_struct(png);
  struct Cleanup {
    png_structp* png;
    png_infop* info;
    ~Cleanup() { png_destroy_write_struct(png, info); }
  } cleanup{&png, &info};
  if (!info) throw std::bad_alloc();
  std::string out;
  const size_t row_bytes = static_cast<size_t>(width) * channels * (bit_depth / 8);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[static_cast<size_t>(y)] =
        const_cast<png_bytep>(static_cast<const png_byte*>(pixels) + row_bytes * y);
  if (setjmp(png_jmpbuf(png))) throw std::runtime_error("EncodePng: libpng: " + error);
  png_set_write_fn(png, &out, AppendToString, NoFlush);
  // OpenCV 4.6: without a level, the Sub filter, zlib level 1 and the RLE strategy; with a
  // level, libpng's adaptive filters and zlib's default strategy.
  if (compression_level >= 0) {
    png_set_compression_level(png, compression_level);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  } else {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  }
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) {
    const std::uint16_t one = 1;
    std::uint8_t first_byte;
    std::memcpy(&first_byte, &one, 1);
    if (first_byte == 1) png_set_swap(png);  // host little-endian; PNG is big-endian
  }
  png_write_image(png, rows.data());
  png_write_end(png, info);
  return out;
}

// ---- JPEG

namespace {

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};
[[noreturn]] void JpegErrorExit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}
// A warning (msg_level -1: corrupt data, a truncated file) is an error too: libjpeg would fill
// the missing part with gray and OpenCV took the image, printing the warning on stderr.
void JpegMessage(j_common_ptr cinfo, int msg_level) {
  if (msg_level < 0) JpegErrorExit(cinfo);
}

}  // namespace

void CheckImageHeaderSize(const std::string& file, const char* what, long long width,
                          long long height, int expected_width, int expected_height) {
  const auto fail = [&](const char* field, const std::string& why) {
    throw InputError(file, 0, field,
                     fmt::format("{} header says {}x{}: {}", what, width, height, why));
  };
  const std::string expected = fmt::format("{}x{}", expected_width, expected_height);
  if (expected_width > 0 && width != expected_width)
    fail("width", fmt::format("width is not the dataset's image size {}", expected));
  if (expected_height > 0 && height != expected_height)
    fail("height", fmt::format("height is not the dataset's image size {}", expected));
  if (width <= 0 || width > kMaxImageSide)
    fail("width", fmt::format("width is not 1 to {} pixels", kMaxImageSide));
  if (height <= 0 || height > kMaxImageSide)
    fail("height", fmt::format("height is not 1 to {} pixels", kMaxImageSide));
  if (width * height > kMaxImagePixels)
    fail("height", fmt::format("more than {} pixels", kMaxImagePixels));
}

bool HasPngSignature(const std::string& bytes) {
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0;
}

bool HasJpegSignature(const std::string& bytes) {
  return bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
         static_cast<unsigned char>(bytes[1]) == 0xD8 &&
         static_cast<unsigned char>(bytes[2]) == 0xFF;
}

RgbImage DecodeJpegRgb(const std::string& bytes, const std::string& file, int expected_width,
                       int expected_height) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegErrorExit;
  err.mgr.emit_message = JpegMessage;
  // Locals that must survive the longjmp are set before setjmp and not changed after.
  RgbImage out;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    throw InputError(file, 0, "", fmt::format("cannot decode image: {}", err.message));
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
               static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
    jpeg_destroy_decompress(&cinfo);
    throw InputError(file, 0, "", "cannot decode image: CMYK JPEG is not an RGB image");
  }
  try {  // before jpeg_start_decompress allocates its row buffers
    CheckImageHeaderSize(file, "image", cinfo.image_width, cinfo.image_height, expected_width,
                         expected_height);
  } catch (...) {
    jpeg_destroy_decompress(&cinfo);
    throw;
  }
  cinfo.out_color_space = JCS_RGB;  // gray and YCbCr alike, as OpenCV's IMREAD_COLOR
  jpeg_start_decompress(&cinfo);
  out.width = static_cast<int>(cinfo.output_width);
  out.height = static_cast<int>(cinfo.output_height);
  out.data.resize(static_cast<size_t>(out.width) * out.height * 3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW p = out.data.data() + static_cast<size_t>(cinfo.output_scanline) * out.width * 3;
    jpeg_read_scanlines(&cinfo, &p, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return out;
}

// ---- TIFF

namespace {

// libtiff reports through process-wide handlers; bopeval's errors carry the message instead.
void SilenceLibtiff() {
  static std::once_flag once;
  std::call_once(once, [] {
    TIFFSetErrorHandler(nullptr);
    TIFFSetWarningHandler(nullptr);
  });
}

// A TIFF read from memory (libtiff's client I/O over the file's bytes).
struct MemoryTiff {
  const std::string* bytes;
  toff_t pos = 0;
  static tsize_t Read(thandle_t h, tdata_t buf, tsize_t size) {
    auto* m = static_cast<MemoryTiff*>(h);
    if (m->pos >= m->bytes->size()) return 0;
    const size_t n = std::min<size_t>(static_cast<size_t>(size), m->bytes->size() - m->pos);
    std::memcpy(buf, m->bytes->data() + m->pos, n);
    m->pos += n;
    return static_cast<tsize_t>(n);
  }
  static tsize_t Write(thandle_t, tdata_t, tsize_t) { return 0; }
  static toff_t Seek(thandle_t h, toff_t off, int whence) {
    auto* m = static_cast<MemoryTiff*>(h);
    const toff_t base = whence == SEEK_CUR ? m->pos : whence == SEEK_END ? m->bytes->size() : 0;
    m->pos = base + off;
    return m->pos;
  }
  static int Close(thandle_t) { return 0; }
  static toff_t Size(thandle_t h) { return static_cast<MemoryTiff*>(h)->bytes->size(); }
  static int Map(thandle_t, tdata_t*, toff_t*) { return 0; }
  static void Unmap(thandle_t, tdata_t, toff_t) {}
};

// An open TIFF and its image size, checked (CheckImageHeaderSize).
struct OpenedTiff {
  std::unique_ptr<TIFF, decltype(&TIFFClose)> tif{nullptr, &TIFFClose};
  std::uint32_t w = 0, h = 0;
};

OpenedTiff OpenTiff(MemoryTiff* m, const std::string& file, const char* what, int expected_width,
                    int expected_height) {
  SilenceLibtiff();
  OpenedTiff t;
  t.tif.reset(TIFFClientOpen(file.c_str(), "rm", m, MemoryTiff::Read, MemoryTiff::Write,
                             MemoryTiff::Seek, MemoryTiff::Close, MemoryTiff::Size, MemoryTiff::Map,
                             MemoryTiff::Unmap));
  if (!t.tif)
    throw InputError(file, 0, "", fmt::format("cannot decode {}: not a readable TIFF", what));
  TIFFGetField(t.tif.get(), TIFFTAG_IMAGEWIDTH, &t.w);
  TIFFGetField(t.tif.get(), TIFFTAG_IMAGELENGTH, &t.h);
  CheckImageHeaderSize(file, what, t.w, t.h, expected_width, expected_height);
  return t;
}

}  // namespace

bool HasTiffSignature(const std::string& bytes) {
  if (bytes.size() < 4) return false;
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  return (b[0] == 'I' && b[1] == 'I' && (b[2] == 42 || b[2] == 43) && b[3] == 0) ||
         (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && (b[3] == 42 || b[3] == 43));
}

RgbImage DecodeTiffRgb(const std::string& bytes, const std::string& file, int expected_width,
                       int expected_height) {
  MemoryTiff m{&bytes};
  const OpenedTiff t = OpenTiff(&m, file, "image", expected_width, expected_height);
  TIFF* const tif = t.tif.get();
  const std::uint32_t w = t.w, h = t.h;
  // libtiff's RGBA interface reads any photometric, bit depth and layout it supports.
  std::vector<std::uint32_t> raster(static_cast<size_t>(w) * h);
  if (!TIFFReadRGBAImageOriented(tif, w, h, raster.data(), ORIENTATION_TOPLEFT, 0))
    throw InputError(file, 0, "", "cannot decode image: unsupported or damaged TIFF");
  RgbImage out;
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.data.resize(raster.size() * 3);
  for (size_t i = 0; i < raster.size(); ++i) {
    out.data[3 * i] = static_cast<std::uint8_t>(TIFFGetR(raster[i]));
    out.data[3 * i + 1] = static_cast<std::uint8_t>(TIFFGetG(raster[i]));
    out.data[3 * i + 2] = static_cast<std::uint8_t>(TIFFGetB(raster[i]));
  }
  return out;
}

TiffDepth DecodeTiffDepth(const std::string& bytes, const std::string& file, int expected_width,
                          int expected_height) {
  MemoryTiff m{&bytes};
  const OpenedTiff t = OpenTiff(&m, file, "depth image", expected_width, expected_height);
  TIFF* const tif = t.tif.get();
  const std::uint32_t w = t.w, h = t.h;
  std::uint16_t spp = 1, bits = 0, format = SAMPLEFORMAT_UINT;
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TiffDepth d;
  d.width = static_cast<int>(w);
  d.height = static_cast<int>(h);
  d.channels = spp;
  d.sixteen_bit_uint = bits == 16 && format == SAMPLEFORMAT_UINT;
  d.float32 = bits == 32 && format == SAMPLEFORMAT_IEEEFP;
  d.eight_bit = bits == 8;
  if (spp != 1 || !(d.sixteen_bit_uint || d.float32)) return d;  // the caller names the problem
  if (TIFFIsTiled(tif))
    throw InputError(file, 0, "", "cannot decode depth image: tiled TIFF is not supported");
  d.values.resize(static_cast<size_t>(w) * h);
  const tmsize_t line = TIFFScanlineSize(tif);
  if (line != static_cast<tmsize_t>(w) * (bits / 8))
    throw InputError(file, 0, "", "cannot decode depth image: unexpected TIFF row size");
  std::vector<std::uint8_t> buf(static_cast<size_t>(line));
  for (std::uint32_t y = 0; y < h; ++y) {
    if (TIFFReadScanline(tif, buf.data(), y, 0) < 0)
      throw InputError(file, 0, "", fmt::format("cannot decode depth image: TIFF row {}", y));
    float* dst = d.values.data() + static_cast<size_t>(y) * w;
    for (std::uint32_t x = 0; x < w; ++x) {
      if (d.float32) {
        std::memcpy(&dst[x], buf.data() + 4 * x, 4);
      } else {
        std::uint16_t v;
        std::memcpy(&v, buf.data() + 2 * x, 2);
        dst[x] = static_cast<float>(v);
      }
    }
  }
  return d;
}

}  // namespace bopeval

// Depth images (dataset/image.h): what is read as depth and what is refused.
#include "dataset/image.h"

#include <gtest/gtest.h>
#include <spng.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

TEST(DepthImage, ReadsSixteenBitAndScales) {
  const test_support::TempDir dir("depth");
  DepthImage d{3, 2, {0, 100, 200, 300, 400, 65535 * 0.1f}};
  SaveDepthPng(dir / "d.png", d, 0.1);  // raw = round(mm / 0.1)
  const DepthImage back = LoadDepthImage(dir / "d.png", 0.1);
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  // float32(raw) * float32(0.1), as bop_toolkit: raw 1000 -> 100.0f exactly in float.
  EXPECT_EQ(back.at(1, 0), 1000.0f * 0.1f);
  EXPECT_EQ(back.at(0, 0), 0.0f);
}

TEST(DepthImage, RefusesRgbAndEightBitImages) {
  const test_support::TempDir dir("depth_bad");
  RgbImage rgb{4, 4, std::vector<std::uint8_t>(48, 7)};
  SaveRgbPng(dir / "rgb.png", rgb);
  Mask mask{4, 4, std::vector<std::uint8_t>(16, 1)};
  SaveMaskPng(dir / "mask.png", mask);
  for (const auto& [name, what] :
       {std::pair<std::string, std::string>{"rgb.png", "depth image has 3 channels"},
        {"mask.png", "depth image is 8-bit"}}) {
    SCOPED_TRACE(name);
    try {
      LoadDepthImage(dir / name, 1.0);
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / name).string());
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

// Both bytes of each 16-bit sample reach the value (the PNG is big-endian, the decode is to
// host order), over the whole range.
TEST(DepthImage, ReadsEveryBitOfTheSixteen) {
  const test_support::TempDir dir("depth_bits");
  DepthImage d{4, 2, {0, 1, 258, 513, 4097, 32768, 65279, 65535}};
  SaveDepthPng(dir / "d.png", d, 1.0);
  const DepthImage back = LoadDepthImage(dir / "d.png", 1.0);
  ASSERT_EQ(back.data.size(), d.data.size());
  for (size_t i = 0; i < d.data.size(); ++i) EXPECT_EQ(back.data[i], d.data[i]) << i;
}

// A truncated or corrupt PNG is one InputError naming the file; the decoder prints nothing of
// its own (libpng's "libpng error: ..." line came before bopeval's message).
TEST(DepthImage, BrokenPngIsOneErrorAndNoDecoderMessage) {
  const test_support::TempDir dir("depth_broken");
  DepthImage d{64, 48, std::vector<float>(64 * 48, 1234.0f)};
  SaveDepthPng(dir / "d.png", d, 1.0);
  const std::string bytes = ReadFileText(dir / "d.png");
  WriteFileAtomic(dir / "truncated.png", bytes.substr(0, bytes.size() - 30));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;  // inside the image data: its CRC no longer holds
  WriteFileAtomic(dir / "flipped.png", flipped);
  WriteFileAtomic(dir / "header_only.png", bytes.substr(0, 20));
  WriteFileAtomic(dir / "empty.png", "");  // OpenCV's imdecode threw on it (found by fuzzing)
  for (const char* name : {"truncated.png", "flipped.png", "header_only.png", "empty.png"}) {
    SCOPED_TRACE(name);
    testing::internal::CaptureStderr();
    try {
      LoadDepthImage(dir / name, 1.0);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / name).string());
      const std::string what = e.what();
      EXPECT_TRUE(what.find("cannot decode depth image") != std::string::npos ||
                  what.find("depth image file is empty") != std::string::npos)
          << what;
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
}

// OpenCV would decode any format the bytes claim (JPEG 2000 here, which prints OpenJPEG's
// messages on stderr; found by fuzzing): a depth image is a PNG or a TIFF, a mask or an RGB
// image a PNG, whatever else the bytes are is one error and no message.
TEST(Images, OtherFormatsAreOneErrorAndNoDecoderMessage) {
  const test_support::TempDir dir("image_format");
  const std::string jp2(
      "\0\0\0\x0cjP  \r\n\x87\n\0\0\0\x14"
      "ftypjp2 garbage",
      31);
  WriteFileAtomic(dir / "x.png", jp2);
  const std::pair<std::function<void()>, std::string> cases[] = {
      {[&] { LoadDepthImage(dir / "x.png", 1.0); }, "depth image is not a PNG or TIFF file"},
      {[&] { LoadMask(dir / "x.png"); }, "mask image is not a PNG file"},
      {[&] { LoadRgbImage(dir / "x.png"); }, "image is not a PNG, JPEG or TIFF file"}};
  for (const auto& [load, what] : cases) {
    SCOPED_TRACE(what);
    testing::internal::CaptureStderr();
    try {
      load();
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / "x.png").string());
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
}

// A broken mask or RGB PNG: one error and no "libpng error: ..." line (OpenCV's libpng printed
// one for every such file; found by fuzzing). A 16-bit mask is read too.
TEST(Images, BrokenMaskAndRgbPngAreOneErrorAndNoDecoderMessage) {
  const test_support::TempDir dir("mask_broken");
  Mask mask{6, 4, std::vector<std::uint8_t>(24, 0)};
  mask.data[7] = mask.data[8] = 1;
  SaveMaskPng(dir / "m.png", mask);
  EXPECT_EQ(LoadMask(dir / "m.png").data, mask.data);
  SaveRgbPng(dir / "rgb.png", RgbImage{2, 2, std::vector<std::uint8_t>(12, 9)});
  EXPECT_EQ(LoadRgbImage(dir / "rgb.png").data, std::vector<std::uint8_t>(12, 9));
  for (const char* name : {"m.png", "rgb.png"}) {
    std::string bytes = ReadFileText(dir / name);
    bytes[bytes.size() - 20] ^= 0x5a;  // the last data chunk's CRC no longer holds
    WriteFileAtomic(dir / name, bytes);
  }
  testing::internal::CaptureStderr();
  EXPECT_THROW(LoadMask(dir / "m.png"), InputError);
  EXPECT_THROW(LoadRgbImage(dir / "rgb.png"), InputError);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// bopeval reads images without OpenCV's imgcodecs (it loaded ~120 shared libraries at every
// start). What it reads must be what cv::imread(IMREAD_COLOR) read, as RGB: PNG (RGB, gray,
// 16-bit, palette-free), JPEG (colour, gray) and TIFF (RGB, gray), written here by OpenCV.
TEST(Images, RgbImagesReadAsOpenCvReadThem) {
  const test_support::TempDir dir("rgb_formats");
  cv::Mat colour(37, 53, CV_8UC3), gray(37, 53, CV_8UC1), gray16(37, 53, CV_16UC1),
      colour16(37, 53, CV_16UC3);
  cv::RNG rng(7);
  rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
  rng.fill(gray, cv::RNG::UNIFORM, 0, 256);
  rng.fill(gray16, cv::RNG::UNIFORM, 0, 65536);
  rng.fill(colour16, cv::RNG::UNIFORM, 0, 65536);
  const std::vector<std::pair<std::string, const cv::Mat*>> files = {
      {"c.png", &colour}, {"g.png", &gray}, {"g16.png", &gray16}, {"c16.png", &colour16},
      {"c.jpg", &colour}, {"g.jpg", &gray}, {"c.tif", &colour},   {"g.tif", &gray}};
  for (const auto& [name, mat] : files) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), *mat));
    const cv::Mat ref = cv::imread((dir / name).string(), cv::IMREAD_COLOR);  // BGR
    const RgbImage img = LoadRgbImage(dir / name);
    ASSERT_EQ(img.width, ref.cols);
    ASSERT_EQ(img.height, ref.rows);
    long differing = 0;
    for (int y = 0; y < ref.rows; ++y)
      for (int x = 0; x < ref.cols; ++x)
        for (int c = 0; c < 3; ++c) differing += img.at(x, y)[c] != ref.at<cv::Vec3b>(y, x)[2 - c];
    EXPECT_EQ(differing, 0);
  }
  // And a broken JPEG or TIFF is one error, with nothing on stderr.
  for (const char* name : {"c.jpg", "c.tif"}) {
    SCOPED_TRACE(name);
    const std::string bytes = ReadFileText(dir / name);
    WriteFileAtomic(dir / name, bytes.substr(0, bytes.size() / 3));
    testing::internal::CaptureStderr();
    EXPECT_THROW(LoadRgbImage(dir / name), InputError);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
}

// The PNG files bopeval writes are the bytes OpenCV's imencode wrote (the synthetic datasets'
// and the reports' files did not change when imgcodecs went).
TEST(Images, PngBytesAreOpenCvs) {
  const test_support::TempDir dir("png_bytes");
  cv::Mat colour(31, 45, CV_8UC3), mask(31, 45, CV_8UC1, cv::Scalar(0)), depth(31, 45, CV_16UC1);
  cv::RNG rng(3);
  rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
  cv::circle(mask, {20, 15}, 9, cv::Scalar(255), cv::FILLED);
  rng.fill(depth, cv::RNG::UNIFORM, 400, 2000);
  const auto encode = [](const cv::Mat& m, std::vector<int> params) {
    std::vector<uchar> buf;
    EXPECT_TRUE(cv::imencode(".png", m, buf, params));
    return std::string(buf.begin(), buf.end());
  };
  RgbImage rgb{colour.cols, colour.rows, {}};
  for (int y = 0; y < colour.rows; ++y)
    for (int x = 0; x < colour.cols; ++x)
      for (int c = 0; c < 3; ++c) rgb.data.push_back(colour.at<cv::Vec3b>(y, x)[2 - c]);
  EXPECT_EQ(EncodeRgbPng(rgb), encode(colour, {}));
  SaveRgbPng(dir / "rgb.png", rgb);
  EXPECT_EQ(ReadFileText(dir / "rgb.png"), encode(colour, {cv::IMWRITE_PNG_COMPRESSION, 1}));
  Mask m{mask.cols, mask.rows, {}};
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) m.data.push_back(mask.at<uchar>(y, x) ? 1 : 0);
  SaveMaskPng(dir / "mask.png", m);
  EXPECT_EQ(ReadFileText(dir / "mask.png"), encode(mask, {cv::IMWRITE_PNG_COMPRESSION, 3}));
  DepthImage d{depth.cols, depth.rows, {}};
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) d.data.push_back(depth.at<std::uint16_t>(y, x));
  SaveDepthPng(dir / "depth.png", d, 1.0);
  EXPECT_EQ(ReadFileText(dir / "depth.png"), encode(depth, {cv::IMWRITE_PNG_COMPRESSION, 3}));
}

// A TIFF depth image goes through libtiff: 2x1, 16-bit, uncompressed, written by hand.
TEST(DepthImage, ReadsSixteenBitTiff) {
  const test_support::TempDir dir("depth_tiff");
  std::string t("II*\0\x08\0\0\0", 8);
  auto u16 = [&](unsigned v) { t += static_cast<char>(v & 255), t += static_cast<char>(v >> 8); };
  auto u32 = [&](unsigned v) { u16(v & 0xffff), u16(v >> 16); };
  const unsigned data_at = 8 + 2 + 8 * 12 + 4;
  u16(8);
  for (const auto& [tag, type, value] :
       std::vector<std::tuple<unsigned, unsigned, unsigned>>{{256, 3, 2},
                                                             {257, 3, 1},
                                                             {258, 3, 16},
                                                             {259, 3, 1},
                                                             {262, 3, 1},
                                                             {273, 4, data_at},
                                                             {278, 3, 1},
                                                             {279, 4, 4}}) {
    u16(tag), u16(type), u32(1);
    if (type == 3)
      u16(value), u16(0);
    else
      u32(value);
  }
  u32(0);
  u16(1000), u16(65535);
  WriteFileAtomic(dir / "d.tif", t);
  const DepthImage d = LoadDepthImage(dir / "d.tif", 0.1);
  ASSERT_EQ(d.width, 2);
  ASSERT_EQ(d.height, 1);
  EXPECT_EQ(d.at(0, 0), 1000.0f * 0.1f);
  EXPECT_EQ(d.at(1, 0), 65535.0f * 0.1f);
}

// 16-bit grayscale PNG written by libspng with one filter for every row (or its adaptive
// choice), interlaced or not.
void WriteSpngDepth(const std::filesystem::path& path, int w, int h,
                    const std::vector<std::uint16_t>& raw, int filter_choice, bool interlaced) {
  std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)> ctx(spng_ctx_new(SPNG_CTX_ENCODER),
                                                          &spng_ctx_free);
  spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, filter_choice);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(w);
  ihdr.height = static_cast<std::uint32_t>(h);
  ihdr.bit_depth = 16;
  ihdr.color_type = SPNG_COLOR_TYPE_GRAYSCALE;
  ihdr.interlace_method = interlaced ? SPNG_INTERLACE_ADAM7 : SPNG_INTERLACE_NONE;
  ASSERT_EQ(spng_set_ihdr(ctx.get(), &ihdr), 0);
  ASSERT_EQ(
      spng_encode_image(ctx.get(), raw.data(), raw.size() * 2, SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE),
      0);
  size_t size = 0;
  int err = 0;
  void* buf = spng_get_png_buffer(ctx.get(), &size, &err);
  ASSERT_EQ(err, 0);
  WriteFileAtomic(path, std::string(static_cast<const char*>(buf), size));
  std::free(buf);
}

// The rows VSD reads (libdeflate + own unfiltering for plain 16-bit PNGs, libspng for the
// rest) hold exactly LoadDepthImage's values, for every PNG filter, a partial range, an empty
// range and an interlaced file; damage inside the rows read is still an error.
TEST(DepthImage, RowsMatchTheWholeImageForEveryFilter) {
  const test_support::TempDir dir("depth_rows");
  const int w = 37, h = 23;
  std::vector<std::uint16_t> raw(static_cast<size_t>(w) * h);
  std::uint32_t state = 12345;
  for (size_t i = 0; i < raw.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    // Smooth areas, noise, zeros and extremes, so that every filter has work to do.
    raw[i] = (i % 11 == 0) ? 0
             : (i % 13 == 0)
                 ? 65535
                 : static_cast<std::uint16_t>((i % 7 < 3) ? 1000 + 3 * (i % static_cast<size_t>(w))
                                                          : (state >> 16));
  }
  const std::pair<const char*, int> filters[] = {
      {"none", SPNG_FILTER_CHOICE_NONE},   {"sub", SPNG_FILTER_CHOICE_SUB},
      {"up", SPNG_FILTER_CHOICE_UP},       {"avg", SPNG_FILTER_CHOICE_AVG},
      {"paeth", SPNG_FILTER_CHOICE_PAETH}, {"all", SPNG_FILTER_CHOICE_ALL}};
  DepthImage rows;  // reused across calls, as the errors stage does
  for (bool interlaced : {false, true}) {
    for (const auto& [name, choice] : filters) {
      SCOPED_TRACE(std::string(name) + (interlaced ? " interlaced" : ""));
      const std::filesystem::path f = dir / (std::string(name) + (interlaced ? "_i" : "") + ".png");
      WriteSpngDepth(f, w, h, raw, choice, interlaced);
      const DepthImage full = LoadDepthImage(f, 0.1);
      ASSERT_EQ(full.data.size(), raw.size());
      EXPECT_EQ(full.at(3, 1), static_cast<float>(raw[static_cast<size_t>(w) + 3]) * 0.1f);
      for (const auto& [r0, r1] : {std::pair{0, h}, std::pair{5, 17}, std::pair{-3, 99},
                                   std::pair{22, 23}, std::pair{9, 9}}) {
        LoadDepthImageRows(f, 0.1, w, h, r0, r1, &rows);
        ASSERT_EQ(rows.width, w);
        ASSERT_EQ(rows.height, h);
        for (int y = std::max(r0, 0); y < std::min(r1, h); ++y)
          for (int x = 0; x < w; ++x) ASSERT_EQ(rows.at(x, y), full.at(x, y)) << x << "," << y;
      }
    }
  }
  // A size mismatch and damage in the rows read are errors naming the file.
  EXPECT_THROW(LoadDepthImageRows(dir / "paeth.png", 0.1, w + 1, h, 0, h, &rows), InputError);
  const std::string bytes = ReadFileText(dir / "paeth.png");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  WriteFileAtomic(dir / "flipped.png", flipped);
  WriteFileAtomic(dir / "truncated.png", bytes.substr(0, bytes.size() - 30));
  for (const char* bad : {"flipped.png", "truncated.png"}) {
    SCOPED_TRACE(bad);
    testing::internal::CaptureStderr();
    try {
      LoadDepthImageRows(dir / bad, 0.1, w, h, 0, h, &rows);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / bad).string());
      EXPECT_NE(std::string(e.what()).find("cannot decode depth image"), std::string::npos);
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
  EXPECT_THROW(LoadDepthImageRows(dir / "missing.png", 0.1, w, h, 0, h, &rows), InputError);
}

// ---- Image sizes from the header (QA: a 69-byte PNG, a 675-byte JPEG or a 210-byte TIFF
// saying 32768 x 32768 made the readers allocate gigabytes before failing).

std::uint32_t Crc32(const std::string& s) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string Be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}
// A PNG of signature, IHDR and IEND only (no pixel data): what a header alone asks for.
std::string PngHeaderOnly(std::uint32_t w, std::uint32_t h, int bit_depth, int color_type) {
  auto chunk = [](const std::string& type, const std::string& data) {
    return Be32(static_cast<std::uint32_t>(data.size())) + type + data + Be32(Crc32(type + data));
  };
  const std::string ihdr = Be32(w) + Be32(h) + static_cast<char>(bit_depth) +
                           static_cast<char>(color_type) + std::string(3, '\0');
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IEND", "");
}
// A small JPEG by OpenCV with its SOF0 frame saying w x h.
std::string JpegSaying(std::uint16_t w, std::uint16_t h) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), buf));
  std::string b(buf.begin(), buf.end());
  for (size_t i = 2; i + 9 < b.size(); ++i)
    if (static_cast<unsigned char>(b[i]) == 0xFF && static_cast<unsigned char>(b[i + 1]) == 0xC0) {
      b[i + 5] = static_cast<char>(h >> 8), b[i + 6] = static_cast<char>(h);
      b[i + 7] = static_cast<char>(w >> 8), b[i + 8] = static_cast<char>(w);
      return b;
    }
  ADD_FAILURE() << "no SOF0";
  return b;
}
// A small little-endian TIFF by OpenCV (float32 depth or 8-bit RGB) with its ImageWidth and
// ImageLength saying w x h.
std::string TiffSaying(const std::filesystem::path& dir, const cv::Mat& m, std::uint16_t w,
                       std::uint16_t h) {
  const std::filesystem::path f = dir / "small.tif";
  EXPECT_TRUE(cv::imwrite(f.string(), m));
  std::string b = ReadFileText(f);
  std::filesystem::remove(f);
  EXPECT_EQ(b.substr(0, 2), "II");
  auto u16 = [&](size_t at) {
    return static_cast<unsigned>(static_cast<unsigned char>(b[at])) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[at + 1])) << 8);
  };
  const size_t ifd = u16(4) | (static_cast<size_t>(u16(6)) << 16);
  int patched = 0;
  for (unsigned e = 0; e < u16(ifd); ++e) {
    const size_t at = ifd + 2 + 12 * e;
    const unsigned tag = u16(at), type = u16(at + 2);
    if (tag != 256 && tag != 257) continue;
    const std::uint16_t v = tag == 256 ? w : h;
    std::memset(&b[at + 8], 0, 4);
    b[at + 8] = static_cast<char>(v & 0xFF);
    b[at + 9] = static_cast<char>(v >> 8);
    EXPECT_TRUE(type == 3 || type == 4);
    ++patched;
  }
  EXPECT_EQ(patched, 2);
  return b;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kLimitAddressSpace = false;  // ASan reserves terabytes of shadow memory
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
constexpr bool kLimitAddressSpace = false;
#else
constexpr bool kLimitAddressSpace = true;
#endif
#else
constexpr bool kLimitAddressSpace = true;
#endif

// Runs load in a child whose address space may grow by at most 256 MB over the parent's:
// 0 when it threw the header's InputError (field `field`, the file named, "header says" in
// the message, one line), 3 for bad_alloc (it tried to allocate the header's size), 4 for
// anything else (accepted, another error).
int HeaderRefusalInLimitedChild(const std::function<void()>& load, const std::string& file,
                                const std::string& field) {
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const rlim_t limit = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE) + (256u << 20);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (kLimitAddressSpace) {
      const rlimit rl{limit, limit};
      ::setrlimit(RLIMIT_AS, &rl);
    }
    int code = 4;
    try {
      load();
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (e.field() == field && e.file() == file && what.find("header says") != std::string::npos &&
          what.find('\n') == std::string::npos)
        code = 0;
    } catch (const std::bad_alloc&) {
      code = 3;
    } catch (...) {
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST(ImageHeaders, HugeHeadersAreRefusedBeforeAllocating) {
  const test_support::TempDir dir("image_headers");
  auto put = [&](const std::string& name, const std::string& bytes) {
    WriteFileAtomic(dir / name, bytes);
    return (dir / name).string();
  };
  const std::string depth_png = put("depth.png", PngHeaderOnly(32768, 32768, 16, 0));
  const std::string depth_tif = put(
      "depth.tif", TiffSaying(dir.path(), cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.5)), 32768, 32768));
  const std::string rgb_png = put("rgb.png", PngHeaderOnly(32768, 32768, 8, 2));
  const std::string rgb_jpg = put("rgb.jpg", JpegSaying(30000, 30000));
  const std::string rgb_tif = put(
      "rgb.tif", TiffSaying(dir.path(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)), 32768, 32768));
  const std::string mask_rgb = put("mask.png", PngHeaderOnly(32768, 32768, 8, 2));
  const std::string mask_gray = put("mask_g.png", PngHeaderOnly(32768, 32768, 8, 0));
  EXPECT_LT(ReadFileText(depth_tif).size(), 1000u);
  EXPECT_LT(ReadFileText(rgb_jpg).size(), 1000u);
  DepthImage rows;
  struct Case {
    std::string name;
    std::function<void()> load;
    std::string file;
  };
  const std::vector<Case> cases = {
      // With the dataset's size (the callers that have one) ...
      {"depth png 640x480", [&] { LoadDepthImage(depth_png, 1.0, 640, 480); }, depth_png},
      {"depth tif 640x480", [&] { LoadDepthImage(depth_tif, 1.0, 640, 480); }, depth_tif},
      {"depth tif rows", [&] { LoadDepthImageRows(depth_tif, 1.0, 640, 480, 0, 480, &rows); },
       depth_tif},
      {"depth png rows", [&] { LoadDepthImageRows(depth_png, 1.0, 640, 480, 0, 480, &rows); },
       depth_png},
      {"rgb png 640x480", [&] { LoadRgbImage(rgb_png, 640, 480); }, rgb_png},
      {"rgb jpg 640x480", [&] { LoadRgbImage(rgb_jpg, 640, 480); }, rgb_jpg},
      {"rgb tif 640x480", [&] { LoadRgbImage(rgb_tif, 640, 480); }, rgb_tif},
      {"mask rgb 640x480", [&] { LoadMask(mask_rgb, 640, 480); }, mask_rgb},
      // ... and without one: the caps (16384 a side, 32 Mpx).
      {"depth png", [&] { LoadDepthImage(depth_png, 1.0); }, depth_png},
      {"depth tif", [&] { LoadDepthImage(depth_tif, 1.0); }, depth_tif},
      {"depth tif rows any size", [&] { LoadDepthImageRows(depth_tif, 1.0, 0, 0, 0, 1, &rows); },
       depth_tif},
      {"rgb png", [&] { LoadRgbImage(rgb_png); }, rgb_png},
      {"rgb jpg", [&] { LoadRgbImage(rgb_jpg); }, rgb_jpg},
      {"rgb tif", [&] { LoadRgbImage(rgb_tif); }, rgb_tif},
      {"mask rgb", [&] { LoadMask(mask_rgb); }, mask_rgb},
      {"mask gray", [&] { LoadMask(mask_gray); }, mask_gray},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(HeaderRefusalInLimitedChild(c.load, c.file, "width"), 0);
  }
}

// The size the caller expects (the dataset's image size): another one is refused from the
// header, naming the field; the right one is read. The caps hold for a header within 16384 a
// side too (16384 x 16384 is more than 32 Mpx).
TEST(ImageHeaders, SizeOtherThanExpectedIsRefused) {
  const test_support::TempDir dir("image_sizes");
  Mask mask{320, 240, std::vector<std::uint8_t>(320 * 240, 0)};
  mask.data[1000] = 1;
  SaveMaskPng(dir / "m.png", mask);
  SaveRgbPng(dir / "rgb.png", RgbImage{320, 240, std::vector<std::uint8_t>(320 * 240 * 3, 9)});
  SaveDepthPng(dir / "d.png", DepthImage{320, 240, std::vector<float>(320 * 240, 1.0f)}, 1.0);
  EXPECT_EQ(LoadMask(dir / "m.png", 320, 240).data, mask.data);
  EXPECT_EQ(LoadRgbImage(dir / "rgb.png", 320, 240).width, 320);
  EXPECT_EQ(LoadDepthImage(dir / "d.png", 1.0, 320, 240).height, 240);
  const std::pair<std::function<void()>, std::string> cases[] = {
      {[&] { LoadMask(dir / "m.png", 640, 480); }, "width"},
      {[&] { LoadMask(dir / "m.png", 320, 480); }, "height"},
      {[&] { LoadRgbImage(dir / "rgb.png", 640, 480); }, "width"},
      {[&] { LoadDepthImage(dir / "d.png", 1.0, 320, 480); }, "height"}};
  for (const auto& [load, field] : cases) {
    try {
      load();
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field);
      EXPECT_NE(std::string(e.what()).find("header says 320x240"), std::string::npos) << e.what();
    }
  }
  WriteFileAtomic(dir / "big.png", PngHeaderOnly(16384, 16384, 8, 0));
  try {
    LoadMask(dir / "big.png");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "height");
    EXPECT_NE(std::string(e.what()).find("more than 33554432 pixels"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bopeval

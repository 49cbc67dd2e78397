#include "dataset/image.h"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {

DepthImage LoadDepthImage(const std::filesystem::path& path, double depth_scale, int expected_width,
                          int expected_height) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "depth image not found");
  const cv::Mat raw = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw InputError(file, 0, "", "cannot decode depth image");
  // BOP depth is one 16-bit channel (float32 TIFF is read too). An RGB image or an 8-bit
  // one is no depth map: reading it would score against made-up distances.
  if (raw.channels() != 1)
    throw InputError(
        file, 0, "",
        fmt::format("depth image has {} channels, expected one 16-bit channel", raw.channels()));
  if (raw.depth() != CV_16U && raw.depth() != CV_32F)
    throw InputError(file, 0, "",
                     raw.depth() == CV_8U
                         ? std::string("depth image is 8-bit, expected one 16-bit channel")
                         : std::string("depth image must be 16-bit unsigned"));
  if ((expected_width > 0 && raw.cols != expected_width) ||
      (expected_height > 0 && raw.rows != expected_height)) {
    throw InputError(file, 0, "size",
                     fmt::format("depth image is {}x{}, the dataset's image size is {}x{}",
                                 raw.cols, raw.rows, expected_width, expected_height));
  }
  DepthImage d;
  d.width = raw.cols;
  d.height = raw.rows;
  d.data.resize(static_cast<size_t>(d.width) * d.height);
  const float scale = static_cast<float>(depth_scale);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      float v = 0;
      if (raw.depth() == CV_16U)
        v = static_cast<float>(raw.at<uint16_t>(y, x));
      else
        v = raw.at<float>(y, x);
      d.at(x, y) = v * scale;
    }
  }
  return d;
}

Mask LoadMask(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "mask image not found");
  const cv::Mat m = cv::imread(file, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw InputError(file, 0, "", "cannot decode mask image");
  Mask out;
  out.width = m.cols;
  out.height = m.rows;
  out.data.resize(static_cast<size_t>(m.cols) * m.rows);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      out.data[static_cast<size_t>(y) * m.cols + x] = m.at<uint8_t>(y, x) > 0;
  return out;
}

namespace {
void WriteEncoded(const std::filesystem::path& path, const cv::Mat& m) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw std::runtime_error("cannot encode " + path.string());
  WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}
}  // namespace

void SaveMaskPng(const std::filesystem::path& path, const Mask& mask) {
  cv::Mat m(mask.height, mask.width, CV_8U);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      m.at<uint8_t>(y, x) = mask.data[static_cast<size_t>(y) * mask.width + x] ? 255 : 0;
  WriteEncoded(path, m);
}

void SaveDepthPng(const std::filesystem::path& path, const DepthImage& d, double depth_scale) {
  cv::Mat m(d.height, d.width, CV_16U);
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      const double v = std::round(d.at(x, y) / depth_scale);
      m.at<uint16_t>(y, x) = static_cast<uint16_t>(std::clamp(v, 0.0, 65535.0));
    }
  WriteEncoded(path, m);
}

void SaveRgbPng(const std::filesystem::path& path, const RgbImage& image) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("SaveRgbPng: data size does not match width x height x 3");
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = &image.data[(static_cast<size_t>(y) * image.width + x) * 3];
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(p[2], p[1], p[0]);  // OpenCV stores BGR
    }
  }
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error("cannot encode " + path.string());
  WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

RgbImage LoadRgbPng(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "image not found");
  const cv::Mat m = cv::imread(file, cv::IMREAD_COLOR);
  if (m.empty()) throw InputError(file, 0, "", "cannot decode image");
  RgbImage out;
  out.width = m.cols;
  out.height = m.rows;
  out.data.resize(static_cast<size_t>(m.cols) * m.rows * 3);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      const cv::Vec3b v = m.at<cv::Vec3b>(y, x);
      std::uint8_t* p = &out.data[(static_cast<size_t>(y) * m.cols + x) * 3];
      p[0] = v[2];
      p[1] = v[1];
      p[2] = v[0];
    }
  }
  return out;
}

}  // namespace bopeval

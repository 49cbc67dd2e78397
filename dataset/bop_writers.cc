#include "dataset/bop_writers.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "dataset/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {
namespace {

std::string Key(int id) { return std::to_string(id); }

// A number as bop_toolkit's files hold it: integers as integers, everything else as floats.
Json IntOrFloat(double v) {
  if (std::isfinite(v) && std::floor(v) == v && std::abs(v) < 1e15) {
    return Json(static_cast<long long>(v));
  }
  return Json(v);
}

}  // namespace

std::string SceneGtJsonText(const SceneGt& gt) {
  Json j = Json::object();
  for (const auto& [im_id, insts] : gt) {
    Json list = Json::array();
    for (const GtInstance& g : insts) {
      Json e = Json::object();
      Json R = Json::array(), t = Json::array();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R.push_back(g.cam_R_m2c(r, c));
      for (int r = 0; r < 3; ++r) t.push_back(g.cam_t_m2c[r]);
      e["cam_R_m2c"] = R;
      e["cam_t_m2c"] = t;
      e["obj_id"] = g.obj_id;
      list.push_back(e);
    }
    j[Key(im_id)] = list;
  }
  return BopJsonText(j);
}

std::string SceneCameraJsonText(const SceneCamera& camera) {
  Json j = Json::object();
  for (const auto& [im_id, cam] : camera) {
    Json K = Json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K.push_back(cam.K(r, c));
    Json e = Json::object();
    e["cam_K"] = K;
    e["depth_scale"] = cam.depth_scale;
    j[Key(im_id)] = e;
  }
  return BopJsonText(j);
}

std::string ModelsInfoJsonText(const std::map<int, ModelInfo>& info) {
  Json j = Json::object();
  for (const auto& [obj_id, m] : info) {
    Json e = Json::object();
    e["diameter"] = m.diameter;
    const char* mins[3] = {"min_x", "min_y", "min_z"};
    const char* sizes[3] = {"size_x", "size_y", "size_z"};
    for (int c = 0; c < 3; ++c) {
      e[mins[c]] = m.min[c];
      e[sizes[c]] = m.size[c];
    }
    if (!m.symmetries_continuous.empty()) {
      Json list = Json::array();
      for (const ContinuousSymmetry& s : m.symmetries_continuous) {
        Json axis = Json::array(), offset = Json::array();
        for (int c = 0; c < 3; ++c) {
          axis.push_back(IntOrFloat(s.axis[c]));
          offset.push_back(s.offset[c]);
        }
        Json cs = Json::object();
        cs["axis"] = axis;
        cs["offset"] = offset;
        list.push_back(cs);
      }
      e["symmetries_continuous"] = list;
    }
    if (!m.symmetries_discrete.empty()) {
      Json list = Json::array();
      for (const Eigen::Matrix4d& T : m.symmetries_discrete) {
        Json flat = Json::array();
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) flat.push_back(T(r, c) == 0.0 ? 0.0 : T(r, c));
        list.push_back(flat);
      }
      e["symmetries_discrete"] = list;
    }
    j[Key(obj_id)] = e;
  }
  return BopJsonText(j);
}

std::string CameraJsonText(const DatasetCamera& camera) {
  Json j = Json::object();
  j["cx"] = camera.cx;
  j["cy"] = camera.cy;
  j["depth_scale"] = camera.depth_scale;
  j["fx"] = camera.fx;
  j["fy"] = camera.fy;
  j["height"] = camera.height;
  j["width"] = camera.width;
  return BopJsonText(j);
}

std::string TargetsJsonText(const std::vector<Target>& targets) {
  Json j = Json::array();
  for (const Target& t : targets) {
    Json e = Json::object();
    e["im_id"] = t.im_id;
    if (t.obj_id >= 0) {
      e["inst_count"] = t.inst_count;
      e["obj_id"] = t.obj_id;
    }
    e["scene_id"] = t.scene_id;
    j.push_back(e);
  }
  return BopJsonText(j);
}

std::string ShortestFixed(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("ShortestFixed: non-finite value");
  if (v == 0.0) return "0";
  char buf[512];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed);
  if (r.ec != std::errc()) throw std::runtime_error("ShortestFixed: value too large");
  return std::string(buf, r.ptr);
}

std::string PlyText(const ObjectModel& model,
                    const Eigen::Matrix<double, 3, Eigen::Dynamic>* normals,
                    const PlyWriteOptions& options) {
  const Eigen::Index n = model.vertices.cols();
  if (normals && normals->cols() != n)
    throw std::invalid_argument("PlyText: normals and vertices differ in count");
  std::string out = "ply\nformat ascii 1.0\n";
  if (!options.comment.empty()) out += "comment " + options.comment + "\n";
  const char* type = options.double_coordinates ? "double" : "float";
  out += fmt::format("element vertex {}\n", n);
  out += fmt::format("property {} x\nproperty {} y\nproperty {} z\n", type, type, type);
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  out += fmt::format("element face {}\n", model.faces.cols());
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + static_cast<size_t>(n) * 64 + model.faces.cols() * 20);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double v = model.vertices(c, i);
      if (c) out.push_back(' ');
      out += options.double_coordinates ? ShortestFixed(v)
                                        : ShortestFixed(static_cast<double>(static_cast<float>(v)));
    }
    if (normals) {
      for (int c = 0; c < 3; ++c) {
        const double v = (*normals)(c, i);
        out += fmt::format(" {:.6f}", v == 0.0 ? 0.0 : v);
      }
    }
    out.push_back('\n');
  }
  for (Eigen::Index f = 0; f < model.faces.cols(); ++f) {
    out += fmt::format("3 {} {} {}\n", model.faces(0, f), model.faces(1, f), model.faces(2, f));
  }
  return out;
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

CocoRle MaskToCocoRle(const Mask& mask) {
  CocoRle rle;
  rle.height = mask.height;
  rle.width = mask.width;
  bool last = false;
  long run = 0;
  for (int x = 0; x < mask.width; ++x) {
    for (int y = 0; y < mask.height; ++y) {
      const bool v = mask.data[static_cast<size_t>(y) * mask.width + x] != 0;
      if (v != last) {
        rle.counts.push_back(run);
        run = 0;
        last = v;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

Mask CocoRleToMask(const CocoRle& rle) {
  Mask m;
  m.width = rle.width;
  m.height = rle.height;
  m.data.assign(static_cast<size_t>(rle.width) * rle.height, 0);
  long pos = 0;
  const long total = static_cast<long>(rle.width) * rle.height;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    const long end = pos + rle.counts[i];
    if (rle.counts[i] < 0 || end > total)
      throw std::invalid_argument("CocoRleToMask: counts exceed the mask size");
    if (i % 2 == 1) {
      for (long p = pos; p < end; ++p) {
        const long x = p / rle.height, y = p % rle.height;
        m.data[static_cast<size_t>(y) * rle.width + x] = 1;
      }
    }
    pos = end;
  }
  if (pos != total) throw std::invalid_argument("CocoRleToMask: counts do not cover the mask");
  return m;
}

std::string DetectionsJsonText(const std::vector<DetectionRecord>& detections) {
  std::string out = "[";
  for (size_t i = 0; i < detections.size(); ++i) {
    const DetectionRecord& d = detections[i];
    if (i) out += ", ";
    out += fmt::format("{{\"scene_id\": {}, \"image_id\": {}, \"category_id\": {}, \"score\": {}, ",
                       d.scene_id, d.image_id, d.category_id, PyFloatRepr(d.score));
    out += fmt::format("\"bbox\": [{}, {}, {}, {}]", PyFloatRepr(d.bbox[0]), PyFloatRepr(d.bbox[1]),
                       PyFloatRepr(d.bbox[2]), PyFloatRepr(d.bbox[3]));
    if (d.segmentation) {
      out += ", \"segmentation\": {\"counts\": [";
      const auto& c = d.segmentation->counts;
      for (size_t k = 0; k < c.size(); ++k) {
        if (k) out += ", ";
        out += std::to_string(c[k]);
      }
      out += fmt::format("], \"size\": [{}, {}]}}", d.segmentation->height, d.segmentation->width);
    }
    out += fmt::format(", \"time\": {}}}", PyFloatRepr(d.time));
  }
  out += "]";
  return out;
}

}  // namespace bopeval

#include "dataset/bop_writers.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "core/input_error.h"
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
        for (int c = 0; c < 3; ++c) R.push_back(g.cam_from_model.R(r, c));
      for (int r = 0; r < 3; ++r) t.push_back(g.cam_from_model.t[r]);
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

}  // namespace bopeval

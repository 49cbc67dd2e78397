#include "dataset/scene.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <vector>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"

namespace bopeval {
namespace {

int ImKey(const std::string& key, const std::string& file) {
  try {
    size_t pos = 0;
    const int v = std::stoi(key, &pos);
    if (pos == key.size()) return v;
  } catch (...) {
  }
  throw InputError(file, 0, key, "image key is not an integer im_id");
}

template <int N>
Eigen::Matrix<double, N, 1> ReadVec(const Json& j, const std::string& file, const std::string& f) {
  if (!j.is_array() || j.size() != N)
    throw InputError(file, 0, f, fmt::format("expected {} numbers", N));
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v[i] = JsonNumber(j[i], file, f);
    if (!std::isfinite(v[i])) throw InputError(file, 0, f, "non-finite value");
  }
  return v;
}

Eigen::Matrix3d ReadMat3(const Json& j, const std::string& file, const std::string& f) {
  const Eigen::Matrix<double, 9, 1> v = ReadVec<9>(j, file, f);
  Eigen::Matrix3d m;
  m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return m;
}

// A BOP-H3 `cam_model` entry: image_width, image_height, projection_model_type,
// projection_params, as bop_toolkit's pose_error_htt.create_camera_model reads them.
CameraModel ReadCamModel(const Json& j, const std::string& file, const std::string& ctx) {
  if (!j.is_object()) throw InputError(file, 0, ctx, "expected an object");
  CameraModel m;
  m.width = JsonInt(JsonMember(j, "image_width", file, ctx), file, ctx + ".image_width");
  m.height = JsonInt(JsonMember(j, "image_height", file, ctx), file, ctx + ".image_height");
  if (m.width <= 0 || m.height <= 0)
    throw InputError(file, 0, ctx, "image_width and image_height must be positive");
  const Json& type = JsonMember(j, "projection_model_type", file, ctx);
  if (!type.is_string())
    throw InputError(file, 0, ctx + ".projection_model_type", "expected a string");
  m.name = type.get<std::string>();
  if (!CameraModelTypeFromName(m.name, &m.type))
    throw InputError(file, 0, ctx + ".projection_model_type",
                     fmt::format("unsupported camera model '{}' (supported: PinholePlane, "
                                 "CameraModelType.FISHEYE624, OculusVisionFishEye624)",
                                 m.name));
  const Json& pj = JsonMember(j, "projection_params", file, ctx);
  const std::string pf = ctx + ".projection_params";
  if (!pj.is_array()) throw InputError(file, 0, pf, "expected a list of numbers");
  std::vector<double> p;
  for (const Json& v : pj) {
    p.push_back(JsonNumber(v, file, pf));
    if (!std::isfinite(p.back())) throw InputError(file, 0, pf, "non-finite value");
  }
  size_t first_coeff = 4;
  if (m.type == CameraModelType::kPinholePlane) {
    if (p.size() != 4)
      throw InputError(
          file, 0, pf,
          fmt::format("PinholePlane takes 4 numbers (fx, fy, cx, cy), not {}", p.size()));
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3];
  } else if (p.size() == 15 && m.name == "CameraModelType.FISHEYE624") {
    // Aria: f, cx, cy, 12 coefficients (hand_tracking_toolkit's "Aria data hack")
    m.fx = m.fy = p[0], m.cx = p[1], m.cy = p[2];
    first_coeff = 3;
  } else if (p.size() == 16) {  // fx, fy, cx, cy, 12 coefficients
    m.fx = p[0], m.fy = p[1], m.cx = p[2], m.cy = p[3];
  } else {
    throw InputError(file, 0, pf,
                     fmt::format("{} takes 16 numbers (fx, fy, cx, cy, k1-k6, p1, p2, s1-s4; "
                                 "CameraModelType.FISHEYE624 also 15: f, cx, cy, ...), not {}",
                                 m.name, p.size()));
  }
  if (!(m.fx > 0 && m.fy > 0)) throw InputError(file, 0, pf, "focal lengths must be positive");
  for (size_t i = first_coeff; m.type == CameraModelType::kFisheye624 && i < p.size(); ++i)
    m.coeffs[i - first_coeff] = p[i];
  return m;
}

}  // namespace

SceneCamera LoadSceneCamera(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_object()) throw InputError(file, 1, "", "expected a JSON object keyed by im_id");
  SceneCamera out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const int im_id = ImKey(it.key(), file);
    const std::string ctx = it.key();
    CameraInfo cam;
    if (it->contains("cam_K") && it->contains("cam_model"))
      throw InputError(file, 0, ctx, "both cam_K and cam_model are present");
    if (it->contains("cam_model")) {
      cam.model = ReadCamModel((*it)["cam_model"], file, ctx + ".cam_model");
      if (cam.model.type == CameraModelType::kPinholePlane) cam.model.PinholeMatrix(&cam.K);
    } else {
      cam.K = ReadMat3(JsonMember(*it, "cam_K", file, ctx), file, ctx + ".cam_K");
      // A pinhole K: positive focal lengths, last row 0 0 1 (an all-zero K used to be scored).
      if (!(cam.K(0, 0) > 0 && cam.K(1, 1) > 0) || cam.K(2, 0) != 0 || cam.K(2, 1) != 0 ||
          cam.K(2, 2) != 1) {
        std::vector<double> k;  // row-major, as in the file
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) k.push_back(cam.K(r, c));
        throw InputError(file, 0, ctx + ".cam_K",
                         fmt::format("not a camera matrix [fx, s, cx, 0, fy, cy, 0, 0, 1] with "
                                     "fx, fy > 0: [{}]",
                                     fmt::join(k, ", ")));
      }
      cam.model = CameraModel::FromK(cam.K);
    }
    if (it->contains("depth_scale")) {
      cam.depth_scale = JsonNumber((*it)["depth_scale"], file, ctx + ".depth_scale");
      if (!(cam.depth_scale > 0) || !std::isfinite(cam.depth_scale))
        throw InputError(file, 0, ctx + ".depth_scale", "must be a positive number");
    }
    out[im_id] = cam;
  }
  return out;
}

SceneGt LoadSceneGt(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_object()) throw InputError(file, 1, "", "expected a JSON object keyed by im_id");
  SceneGt out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const int im_id = ImKey(it.key(), file);
    if (!it->is_array()) throw InputError(file, 0, it.key(), "expected a list of GT instances");
    std::vector<GtInstance> insts;
    for (size_t g = 0; g < it->size(); ++g) {
      const std::string ctx = fmt::format("{}[{}]", it.key(), g);
      const Json& e = (*it)[g];
      GtInstance gt;
      gt.obj_id = JsonInt(JsonMember(e, "obj_id", file, ctx), file, ctx + ".obj_id");
      gt.cam_from_model.R =
          ReadMat3(JsonMember(e, "cam_R_m2c", file, ctx), file, ctx + ".cam_R_m2c");
      // Validated like an estimate's R, at the CSV reader's default tolerance.
      CheckRotation(gt.cam_from_model.R, CsvOptions{}.rotation_tolerance, file, 0,
                    ctx + ".cam_R_m2c");
      gt.cam_from_model.t =
          ReadVec<3>(JsonMember(e, "cam_t_m2c", file, ctx), file, ctx + ".cam_t_m2c");
      insts.push_back(gt);
    }
    out[im_id] = std::move(insts);
  }
  return out;
}

SceneGtInfo LoadSceneGtInfo(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_object()) throw InputError(file, 1, "", "expected a JSON object keyed by im_id");
  SceneGtInfo out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const int im_id = ImKey(it.key(), file);
    if (!it->is_array()) throw InputError(file, 0, it.key(), "expected a list");
    std::vector<GtInfo> infos;
    for (size_t g = 0; g < it->size(); ++g) {
      const std::string ctx = fmt::format("{}[{}]", it.key(), g);
      const Json& e = (*it)[g];
      GtInfo gi;
      gi.visib_fract =
          JsonNumber(JsonMember(e, "visib_fract", file, ctx), file, ctx + ".visib_fract");
      if (e.contains("px_count_all"))
        gi.px_count_all = JsonInt(e["px_count_all"], file, ctx + ".px_count_all");
      if (e.contains("px_count_valid"))
        gi.px_count_valid = JsonInt(e["px_count_valid"], file, ctx + ".px_count_valid");
      if (e.contains("px_count_visib"))
        gi.px_count_visib = JsonInt(e["px_count_visib"], file, ctx + ".px_count_visib");
      for (const char* key : {"bbox_obj", "bbox_visib"}) {
        if (!e.contains(key)) continue;
        const Json& b = e[key];
        if (!b.is_array() || b.size() != 4)
          throw InputError(file, 0, ctx + "." + key, "expected 4 integers");
        auto& dst = std::string(key) == "bbox_obj" ? gi.bbox_obj : gi.bbox_visib;
        for (int c = 0; c < 4; ++c) dst[c] = JsonInt(b[c], file, ctx + "." + key);
      }
      infos.push_back(gi);
    }
    out[im_id] = std::move(infos);
  }
  return out;
}

std::string SceneGtInfoJsonText(const SceneGtInfo& info) {
  Json root = Json::object();
  for (const auto& [im_id, list] : info) {
    Json arr = Json::array();
    for (const GtInfo& g : list) {
      Json e = Json::object();
      e["bbox_obj"] = g.bbox_obj;
      e["bbox_visib"] = g.bbox_visib;
      e["px_count_all"] = g.px_count_all;
      e["px_count_valid"] = g.px_count_valid;
      e["px_count_visib"] = g.px_count_visib;
      e["visib_fract"] = g.visib_fract;
      arr.push_back(e);
    }
    root[std::to_string(im_id)] = arr;
  }
  return BopJsonText(root);
}

}  // namespace bopeval

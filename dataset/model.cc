#include "dataset/model.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/ply_reader.h"

namespace bopeval {

ObjectModel LoadPlyModel(const std::filesystem::path& path, int obj_id, bool require_faces) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file, 0, "", "model file not found");
  PlyMesh mesh = ReadPlyMesh(path);
  if (mesh.vertices.cols() == 0) throw InputError(file, 0, "vertex", "model has no vertices");
  if (require_faces && mesh.faces.cols() == 0)
    throw InputError(file, 0, "face", "model has no triangle faces (needed for rendering)");
  ObjectModel m;
  m.obj_id = obj_id;
  m.vertices = std::move(mesh.vertices);
  m.faces = std::move(mesh.faces);
  return m;
}

std::map<int, ModelInfo> LoadModelsInfo(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_object()) throw InputError(file, 1, "", "expected a JSON object keyed by obj_id");
  std::map<int, ModelInfo> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    int obj_id;
    try {
      size_t pos = 0;
      obj_id = std::stoi(it.key(), &pos);
      if (pos != it.key().size()) throw std::invalid_argument("");
    } catch (...) {
      throw InputError(file, 0, it.key(), "object key is not an integer obj_id");
    }
    const Json& e = it.value();
    const std::string ctx = it.key();
    ModelInfo info;
    info.diameter = JsonNumber(JsonMember(e, "diameter", file, ctx), file, ctx + ".diameter");
    if (!(info.diameter > 0) || !std::isfinite(info.diameter))
      throw InputError(file, 0, ctx + ".diameter", "diameter must be a positive number (mm)");
    const char* mins[3] = {"min_x", "min_y", "min_z"};
    const char* sizes[3] = {"size_x", "size_y", "size_z"};
    for (int c = 0; c < 3; ++c) {
      if (e.contains(mins[c])) info.min[c] = JsonNumber(e[mins[c]], file, ctx + "." + mins[c]);
      if (e.contains(sizes[c])) info.size[c] = JsonNumber(e[sizes[c]], file, ctx + "." + sizes[c]);
    }
    if (e.contains("symmetries_discrete")) {
      const Json& sd = e["symmetries_discrete"];
      if (!sd.is_array())
        throw InputError(file, 0, ctx + ".symmetries_discrete", "expected a list");
      for (size_t s = 0; s < sd.size(); ++s) {
        const std::string f = fmt::format("{}.symmetries_discrete[{}]", ctx, s);
        if (!sd[s].is_array() || sd[s].size() != 16)
          throw InputError(file, 0, f, "expected 16 numbers (row-major 4x4)");
        Eigen::Matrix4d T;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) {
            T(r, c) = JsonNumber(sd[s][4 * r + c], file, f);
            if (!std::isfinite(T(r, c))) throw InputError(file, 0, f, "non-finite value");
          }
        info.symmetries_discrete.push_back(T);
      }
    }
    if (e.contains("symmetries_continuous")) {
      const Json& sc = e["symmetries_continuous"];
      if (!sc.is_array())
        throw InputError(file, 0, ctx + ".symmetries_continuous", "expected a list");
      for (size_t s = 0; s < sc.size(); ++s) {
        const std::string f = fmt::format("{}.symmetries_continuous[{}]", ctx, s);
        ContinuousSymmetry cs;
        const Json& ax = JsonMember(sc[s], "axis", file, f);
        const Json& of = JsonMember(sc[s], "offset", file, f);
        if (!ax.is_array() || ax.size() != 3)
          throw InputError(file, 0, f + ".axis", "expected 3 numbers");
        if (!of.is_array() || of.size() != 3)
          throw InputError(file, 0, f + ".offset", "expected 3 numbers");
        for (int c = 0; c < 3; ++c) {
          cs.axis[c] = JsonNumber(ax[c], file, f + ".axis");
          cs.offset[c] = JsonNumber(of[c], file, f + ".offset");
          if (!std::isfinite(cs.axis[c]))
            throw InputError(file, 0, f + ".axis", "non-finite value");
          if (!std::isfinite(cs.offset[c]))
            throw InputError(file, 0, f + ".offset", "non-finite value");
        }
        if (cs.axis.norm() == 0) throw InputError(file, 0, f + ".axis", "zero-length axis");
        info.symmetries_continuous.push_back(cs);
      }
    }
    out[obj_id] = info;
  }
  return out;
}

}  // namespace bopeval

#include "dataset/targets.h"

#include <fmt/format.h>

#include "core/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {

std::vector<Target> LoadTargets(const std::filesystem::path& path, bool require_inst_count) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_array()) throw InputError(file, 1, "", "expected a JSON list of targets");
  std::vector<Target> out;
  out.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& e = j[i];
    Target t;
    t.scene_id = JsonInt(JsonMember(e, "scene_id", file, ctx), file, ctx + ".scene_id");
    t.im_id = JsonInt(JsonMember(e, "im_id", file, ctx), file, ctx + ".im_id");
    if (require_inst_count) {
      t.obj_id = JsonInt(JsonMember(e, "obj_id", file, ctx), file, ctx + ".obj_id");
      t.inst_count = JsonInt(JsonMember(e, "inst_count", file, ctx), file, ctx + ".inst_count");
      if (t.inst_count < 0) throw InputError(file, 0, ctx + ".inst_count", "must be >= 0");
    } else {
      if (e.contains("obj_id")) t.obj_id = JsonInt(e["obj_id"], file, ctx + ".obj_id");
      if (e.contains("inst_count"))
        t.inst_count = JsonInt(e["inst_count"], file, ctx + ".inst_count");
    }
    out.push_back(t);
  }
  return out;
}

std::vector<SceneTargets> OrganizeTargets(const std::vector<Target>& targets) {
  std::vector<SceneTargets> out;
  for (const Target& t : targets) {
    SceneTargets* st = nullptr;
    for (auto& s : out)
      if (s.scene_id == t.scene_id) st = &s;
    if (!st) {
      out.push_back({t.scene_id, {}});
      st = &out.back();
    }
    ImageTargets* it = nullptr;
    for (auto& im : st->images)
      if (im.im_id == t.im_id) it = &im;
    if (!it) {
      st->images.push_back({t.im_id, {}});
      it = &st->images.back();
    }
    if (t.obj_id < 0) continue;
    bool replaced = false;
    for (auto& o : it->objects) {
      if (o.obj_id == t.obj_id) {
        o = t;
        replaced = true;
      }
    }
    if (!replaced) it->objects.push_back(t);
  }
  return out;
}

}  // namespace bopeval

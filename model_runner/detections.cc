#include "model_runner/detections.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "dataset/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {

std::vector<Detection> LoadDetections(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json j = LoadJsonFile(path);
  if (!j.is_array()) throw InputError(file, 0, "", "expected a JSON list of detections");
  std::vector<Detection> out;
  out.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string ctx = fmt::format("[{}]", i);
    const Json& rec = j[i];
    if (!rec.is_object()) throw InputError(file, 0, ctx, "expected a JSON object");
    Detection d;
    d.index = static_cast<int>(i);
    d.scene_id = JsonInt(JsonMember(rec, "scene_id", file, ctx), file, ctx + ".scene_id");
    d.im_id = JsonInt(JsonMember(rec, "image_id", file, ctx), file, ctx + ".image_id");
    d.obj_id = JsonInt(JsonMember(rec, "category_id", file, ctx), file, ctx + ".category_id");
    d.score = JsonNumber(JsonMember(rec, "score", file, ctx), file, ctx + ".score");
    if (!std::isfinite(d.score)) throw InputError(file, 0, ctx + ".score", "not finite");
    const Json& bbox = JsonMember(rec, "bbox", file, ctx);
    if (!bbox.is_array() || bbox.size() != 4)
      throw InputError(file, 0, ctx + ".bbox", "expected [x, y, w, h], got " + bbox.dump());
    for (int k = 0; k < 4; ++k) {
      d.bbox[k] = JsonNumber(bbox[k], file, fmt::format("{}.bbox[{}]", ctx, k));
      if (!std::isfinite(d.bbox[k]))
        throw InputError(file, 0, fmt::format("{}.bbox[{}]", ctx, k), "not finite");
    }
    if (!(d.bbox[2] > 0) || !(d.bbox[3] > 0))
      throw InputError(file, 0, ctx + ".bbox", "width and height must be positive");
    if (auto it = rec.find("time"); it != rec.end() && !it->is_null()) {
      d.time = JsonNumber(*it, file, ctx + ".time");
      if (!std::isfinite(d.time)) throw InputError(file, 0, ctx + ".time", "not finite");
    }
    out.push_back(d);
  }
  return out;
}

void CheckDetectionObjects(const std::vector<Detection>& detections,
                           const std::vector<int>& obj_ids, const std::string& file,
                           const std::string& known_as) {
  for (const Detection& d : detections) {
    if (std::find(obj_ids.begin(), obj_ids.end(), d.obj_id) != obj_ids.end()) continue;
    throw InputError(file, 0, fmt::format("[{}].category_id", d.index),
                     fmt::format("object {} (scene {}, image {}) is not one of {} ({})", d.obj_id,
                                 d.scene_id, d.im_id, known_as, fmt::join(obj_ids, ", ")));
  }
}

std::map<std::pair<int, int>, std::vector<Detection>> GroupDetectionsByImage(
    const std::vector<Detection>& detections) {
  std::map<std::pair<int, int>, std::vector<Detection>> groups;
  for (const Detection& d : detections) groups[{d.scene_id, d.im_id}].push_back(d);
  return groups;
}

}  // namespace bopeval

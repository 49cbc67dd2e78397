#include "dataset/detections.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/input_error.h"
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

std::string DetectionsJsonText(const std::vector<Detection>& detections) {
  std::string out = "[";
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    if (i) out += ", ";
    out += fmt::format("{{\"scene_id\": {}, \"image_id\": {}, \"category_id\": {}, \"score\": {}, ",
                       d.scene_id, d.im_id, d.obj_id, PyFloatRepr(d.score));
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

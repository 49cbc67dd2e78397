#include "dataset/coco.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/scene.h"

namespace bopeval {

std::string RleToString(const CocoRle& rle) {
  std::string s;
  const auto& c = rle.counts;
  for (size_t i = 0; i < c.size(); ++i) {
    long x = c[i];
    if (i > 2) x -= c[i - 2];
    bool more = true;
    while (more) {
      char ch = static_cast<char>(x & 0x1f);
      x >>= 5;
      more = (ch & 0x10) ? x != -1 : x != 0;
      if (more) ch |= 0x20;
      s.push_back(static_cast<char>(ch + 48));
    }
  }
  return s;
}

std::optional<CocoRle> RleFromString(const std::string& counts, int height, int width) {
  CocoRle r;
  r.height = height;
  r.width = width;
  size_t p = 0;
  while (p < counts.size()) {
    long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= counts.size()) return std::nullopt;  // cut inside a count
      const int c = static_cast<int>(static_cast<unsigned char>(counts[p])) - 48;
      if (c < 0 || c > 63) return std::nullopt;
      if (k >= 7) return std::nullopt;  // beyond 32 bits
      x |= static_cast<long>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -1L << (5 * k);
    }
    const size_t m = r.counts.size();
    if (m > 2) x += r.counts[m - 2];
    // maskApi.c stores (uint) x.
    r.counts.push_back(static_cast<long>(static_cast<std::uint32_t>(x)));
  }
  return r;
}

long RleLength(const CocoRle& rle) {
  long n = 0;
  for (long c : rle.counts) n += c;
  return n;
}

long RleArea(const CocoRle& rle) {
  long a = 0;
  for (size_t j = 1; j < rle.counts.size(); j += 2) a += rle.counts[j];
  return a;
}

std::array<double, 4> RleToBbox(const CocoRle& rle) {
  const long h = rle.height, w = rle.width;
  size_t m = rle.counts.size() & ~static_cast<size_t>(1);
  if (m == 0) return {0, 0, 0, 0};
  long xs = w, ys = h, xe = 0, ye = 0, cc = 0;
  for (size_t j = 0; j < m; ++j) {
    const long start = cc;
    cc += rle.counts[j];
    if (j % 2 == 0) continue;
    if (rle.counts[j] == 0) continue;
    const long y_start = start % h, x_start = (start - y_start) / h;
    const long y_end = (cc - 1) % h, x_end = (cc - 1 - y_end) / h;
    xs = std::min(xs, x_start);
    xe = std::max(xe, x_end);
    if (x_start < x_end) {
      ys = 0;
      ye = h - 1;
    } else {
      ys = std::min(ys, y_start);
      ye = std::max(ye, y_end);
    }
  }
  if (xs > xe) return {0, 0, 0, 0};  // no set pixel
  return {static_cast<double>(xs), static_cast<double>(ys), static_cast<double>(xe - xs + 1),
          static_cast<double>(ye - ys + 1)};
}

CocoAnnType ParseCocoAnnType(const std::string& text) {
  if (text == "bbox") return CocoAnnType::kBbox;
  if (text == "segm") return CocoAnnType::kSegm;
  throw std::invalid_argument("--ann-type: '" + text + "' is not bbox or segm");
}

const char* CocoAnnTypeName(CocoAnnType type) {
  switch (type) {
    case CocoAnnType::kBbox:
      return "bbox";
    case CocoAnnType::kSegm:
      return "segm";
    default:
      return "any";
  }
}

std::string CocoProblem::Line() const { return FormatInputError(file, line, Pointer(), message); }

std::string CocoProblem::Pointer() const {
  std::string f = element >= 0 ? fmt::format("/{}", element) : std::string();
  if (!field.empty()) f += (element >= 0 ? "/" : "") + field;
  return f;
}

namespace {

bool IsInt(const Json& j) { return j.is_number_integer(); }

// An RLE object {"counts": str | [int], "size": [h, w]}; problems go to add(field, what).
template <typename Add>
bool ReadRle(const Json& j, CocoRle* out, Add add, const std::string& prefix) {
  if (!j.is_object()) {
    add(prefix, "not in RLE format (an object with counts and size)");
    return false;
  }
  bool ok = true;
  int h = 0, w = 0;
  auto size = j.find("size");
  if (size == j.end()) {
    add(prefix + "/size", "missing");
    ok = false;
  } else if (!size->is_array() || size->size() != 2 || !IsInt((*size)[0]) || !IsInt((*size)[1]) ||
             (*size)[0].get<long long>() <= 0 || (*size)[1].get<long long>() <= 0 ||
             (*size)[0].get<long long>() > 1000000 || (*size)[1].get<long long>() > 1000000) {
    add(prefix + "/size", "not [height, width] with positive integers");
    ok = false;
  } else {
    h = (*size)[0].get<int>();
    w = (*size)[1].get<int>();
  }
  auto counts = j.find("counts");
  if (counts == j.end()) {
    add(prefix + "/counts", "missing");
    return false;
  }
  CocoRle r;
  if (counts->is_string()) {
    auto d = RleFromString(counts->get<std::string>(), h, w);
    if (!d) {
      add(prefix + "/counts", "not a valid compressed RLE string");
      return false;
    }
    r = std::move(*d);
  } else if (counts->is_array()) {
    r.height = h;
    r.width = w;
    for (const auto& c : *counts) {
      if (!IsInt(c) || c.get<long long>() < 0 || c.get<long long>() > 0xffffffffLL) {
        add(prefix + "/counts", "not a list of non-negative integers");
        return false;
      }
      r.counts.push_back(static_cast<long>(c.get<long long>()));
    }
  } else {
    add(prefix + "/counts", "not a string or a list of integers");
    return false;
  }
  if (!ok) return false;
  const long n = RleLength(r);
  if (n != static_cast<long>(h) * w) {
    add(prefix + "/counts",
        fmt::format("the runs cover {} pixels, size {}x{} has {}", n, h, w, long(h) * w));
    return false;
  }
  *out = std::move(r);
  return true;
}

std::vector<CocoProblem> ParseResults(const std::filesystem::path& path,
                                      const std::vector<int>& known_obj_ids, CocoAnnType type,
                                      std::vector<CocoResult>* results) {
  const std::string file = path.string();
  std::vector<CocoProblem> problems;
  Json root;
  try {
    root = LoadJsonFile(path);
  } catch (const InputError& e) {
    // The reader's message without its "FILE:LINE: field 'F': " prefix.
    const std::string prefix = FormatInputError(e.file(), e.line(), e.field(), "");
    CocoProblem p{e.file(), -1, e.field(), std::string(e.what()).substr(prefix.size())};
    p.line = e.line();
    problems.push_back(p);
    return problems;
  }
  if (!root.is_array()) {
    problems.push_back({file, -1, "", "not a JSON list of results"});
    return problems;
  }
  if (root.empty()) {
    problems.push_back({file, -1, "", "empty results"});
    return problems;
  }
  const std::set<int> known(known_obj_ids.begin(), known_obj_ids.end());
  std::map<std::pair<int, int>, std::pair<double, long>> times;
  for (size_t i = 0; i < root.size(); ++i) {
    const Json& e = root[i];
    const long el = static_cast<long>(i);
    auto add = [&](const std::string& field, const std::string& what) {
      problems.push_back({file, el, field, what});
    };
    if (!e.is_object()) {
      add("", "not an object");
      continue;
    }
    CocoResult r;
    r.index = i;
    bool ids_ok = true;
    auto int_field = [&](const char* key, int* v) {
      auto it = e.find(key);
      if (it == e.end()) {
        add(key, "missing");
        ids_ok = false;
      } else if (!IsInt(*it) || it->get<long long>() < std::numeric_limits<int>::min() ||
                 it->get<long long>() > std::numeric_limits<int>::max()) {
        add(key, "not an integer");
        ids_ok = false;
      } else {
        *v = it->get<int>();
      }
    };
    int_field("scene_id", &r.scene_id);
    int_field("image_id", &r.image_id);
    int_field("category_id", &r.category_id);
    if (e.contains("category_id") && IsInt(e["category_id"]) && !known.empty() &&
        !known.count(r.category_id))
      add("category_id", fmt::format("object {} is not in the dataset", r.category_id));
    auto sc = e.find("score");
    if (sc == e.end()) {
      add("score", "missing");
    } else if (!sc->is_number() || !std::isfinite(sc->get<double>())) {
      add("score", "not a finite number");
    } else {
      r.score = sc->get<double>();
    }
    auto bb = e.find("bbox");
    if (bb != e.end()) {
      r.has_bbox = true;
      bool ok = bb->is_array() && (bb->empty() || bb->size() == 4);
      if (ok)
        for (const auto& v : *bb) ok = ok && v.is_number() && std::isfinite(v.get<double>());
      if (ok && bb->size() == 4) ok = (*bb)[2].get<double>() >= 0 && (*bb)[3].get<double>() >= 0;
      if (!ok)
        add("bbox", "not [x, y, w, h] with finite numbers and w, h >= 0");
      else
        for (const auto& v : *bb) r.bbox.push_back(v.get<double>());
    } else if (type == CocoAnnType::kBbox) {
      add("bbox", "missing (needed for ann_type bbox)");
    }
    auto sg = e.find("segmentation");
    if (sg != e.end()) {
      r.has_segm = true;
      if (sg->is_object() && sg->empty()) {
        r.segm_empty = true;
        if (type == CocoAnnType::kSegm) add("segmentation", "empty");
      } else {
        ReadRle(*sg, &r.segm, add, "segmentation");
      }
    } else if (type == CocoAnnType::kSegm) {
      add("segmentation", "missing (needed for ann_type segm)");
    }
    if (type == CocoAnnType::kAny && bb == e.end() && sg == e.end())
      add("", "neither bbox nor segmentation");
    auto tm = e.find("time");
    if (tm != e.end()) {
      if (!tm->is_number() || !std::isfinite(tm->get<double>())) {
        add("time", "not a finite number");
      } else {
        r.has_time = true;
        r.time = tm->get<double>();
        if (ids_ok && r.time >= 0) {
          auto [it, fresh] =
              times.emplace(std::make_pair(r.scene_id, r.image_id), std::make_pair(r.time, el));
          if (!fresh && std::abs(it->second.first - r.time) > 0.001)
            add("time", fmt::format("{} differs from {} of element {} (scene {}, image {}): the "
                                    "time must be the same for all results of an image",
                                    PyFloatRepr(r.time), PyFloatRepr(it->second.first),
                                    it->second.second, r.scene_id, r.image_id));
        }
      }
    }
    if (results) results->push_back(std::move(r));
  }
  return problems;
}

}  // namespace

std::vector<CocoProblem> CheckCocoResults(const std::filesystem::path& path,
                                          const std::vector<int>& known_obj_ids, CocoAnnType type) {
  return ParseResults(path, known_obj_ids, type, nullptr);
}

std::vector<CocoResult> LoadCocoResults(const std::filesystem::path& path,
                                        const std::vector<int>& known_obj_ids, CocoAnnType type) {
  std::vector<CocoResult> results;
  const auto problems = ParseResults(path, known_obj_ids, type, &results);
  if (!problems.empty()) {
    const CocoProblem& p = problems.front();
    throw InputError(p.file, p.line, p.Pointer(), p.message);
  }
  return results;
}

CocoGt LoadCocoGt(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Json root = LoadJsonFile(path);
  auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(file, 0, field, what);
  };
  if (!root.is_object()) fail("", "not a JSON object");
  CocoGt gt;
  for (const char* key : {"categories", "images", "annotations"})
    if (!root.contains(key) || !root[key].is_array()) fail(key, "missing or not a list");
  auto get_int = [&](const Json& o, const char* key, const std::string& where) -> long long {
    auto it = o.find(key);
    if (it == o.end()) fail(where + "/" + key, "missing");
    if (!IsInt(*it)) fail(where + "/" + key, "not an integer");
    return it->get<long long>();
  };
  auto get_num = [&](const Json& o, const char* key, const std::string& where) -> double {
    auto it = o.find(key);
    if (it == o.end()) fail(where + "/" + key, "missing");
    if (!it->is_number() || !std::isfinite(it->get<double>()))
      fail(where + "/" + key, "not a finite number");
    return it->get<double>();
  };
  const Json& cats = root["categories"];
  for (size_t i = 0; i < cats.size(); ++i) {
    const std::string w = fmt::format("categories/{}", i);
    if (!cats[i].is_object()) fail(w, "not an object");
    CocoGtCategory c;
    c.id = static_cast<int>(get_int(cats[i], "id", w));
    if (cats[i].contains("name")) c.name = cats[i]["name"].dump();
    if (cats[i].contains("supercategory")) c.supercategory = cats[i]["supercategory"].dump();
    gt.categories.push_back(c);
  }
  std::set<long long> image_ids, ann_ids;
  const Json& ims = root["images"];
  for (size_t i = 0; i < ims.size(); ++i) {
    const std::string w = fmt::format("images/{}", i);
    if (!ims[i].is_object()) fail(w, "not an object");
    CocoGtImage im;
    im.id = get_int(ims[i], "id", w);
    im.width = static_cast<int>(get_int(ims[i], "width", w));
    im.height = static_cast<int>(get_int(ims[i], "height", w));
    if (!image_ids.insert(im.id).second) fail(w + "/id", fmt::format("image {} twice", im.id));
    gt.images.push_back(im);
  }
  const Json& anns = root["annotations"];
  for (size_t i = 0; i < anns.size(); ++i) {
    const std::string w = fmt::format("annotations/{}", i);
    const Json& a = anns[i];
    if (!a.is_object()) fail(w, "not an object");
    CocoGtAnnotation g;
    g.id = get_int(a, "id", w);
    if (!ann_ids.insert(g.id).second) fail(w + "/id", fmt::format("annotation {} twice", g.id));
    g.image_id = get_int(a, "image_id", w);
    g.category_id = static_cast<int>(get_int(a, "category_id", w));
    for (const char* key : {"iscrowd", "ignore"}) {
      auto it = a.find(key);
      if (it == a.end()) continue;  // 0, as pycocotools
      bool v = false;
      if (it->is_boolean())
        v = it->get<bool>();
      else if (IsInt(*it))
        v = it->get<long long>() != 0;
      else
        fail(w + "/" + key, "not a boolean or an integer");
      (std::string(key) == "iscrowd" ? g.iscrowd : g.ignore) = v;
    }
    g.area = get_num(a, "area", w);
    auto bb = a.find("bbox");
    if (bb == a.end()) fail(w + "/bbox", "missing");
    if (!bb->is_array() || bb->size() != 4) fail(w + "/bbox", "not [x, y, w, h]");
    for (int k = 0; k < 4; ++k) {
      if (!(*bb)[k].is_number() || !std::isfinite((*bb)[k].get<double>()))
        fail(w + "/bbox", "not [x, y, w, h] with finite numbers");
      g.bbox[k] = (*bb)[k].get<double>();
    }
    auto sg = a.find("segmentation");
    if (sg != a.end()) {
      if (sg->is_array()) {
        g.segm_is_polygon = true;
      } else {
        ReadRle(
            *sg, &g.segm,
            [&](const std::string& f, const std::string& what) { fail(w + "/" + f, what); },
            "segmentation");
        g.has_segm = true;
      }
    }
    gt.annotations.push_back(std::move(g));
  }
  return gt;
}

CocoGt ComputeSceneCocoGt(const std::filesystem::path& scene_dir, const std::vector<int>& im_ids,
                          const std::vector<int>& obj_ids, const std::string& dataset_name,
                          int width, int height, bool amodal) {
  CocoGt gt;
  // name and supercategory as LoadCocoGt keeps them (JSON text), for the merge's comparison.
  for (int id : obj_ids)
    gt.categories.push_back({id, Json(std::to_string(id)).dump(), Json(dataset_name).dump()});
  const SceneGt scene_gt = LoadSceneGt(scene_dir / "scene_gt.json");
  const SceneGtInfo info = LoadSceneGtInfo(scene_dir / "scene_gt_info.json");
  const std::set<int> wanted(im_ids.begin(), im_ids.end());
  long long ann_id = 1;
  for (const auto& [im_id, insts] : scene_gt) {
    if (!wanted.count(im_id)) continue;
    gt.images.push_back({im_id, width, height});
    if (!info.count(im_id))
      throw InputError((scene_dir / "scene_gt_info.json").string(), 0, std::to_string(im_id),
                       "image of scene_gt.json missing");
    for (size_t gt_id = 0; gt_id < insts.size(); ++gt_id) {
      const std::string name = fmt::format("{:06d}_{:06d}.png", im_id, gt_id);
      // A mask of another size than the image would give wrong areas and boxes.
      const Mask visib = LoadMask(scene_dir / "mask_visib" / name, width, height);
      long area = 0;
      for (auto v : visib.data) area += v != 0;
      if (area < 1) continue;
      const Mask box_mask = amodal ? LoadMask(scene_dir / "mask" / name, width, height) : visib;
      double bbox[4];
      if (!MaskBbox(box_mask, bbox)) continue;  // empty full mask (amodal)
      CocoGtAnnotation a;
      a.id = ann_id++;
      a.image_id = im_id;
      a.category_id = insts[gt_id].obj_id;
      a.iscrowd = false;
      a.ignore = info.at(im_id).size() > gt_id && info.at(im_id)[gt_id].visib_fract < 0.1;
      a.area = static_cast<double>(area);
      a.bbox = {bbox[0], bbox[1], bbox[2], bbox[3]};
      a.has_segm = true;
      a.segm = MaskToCocoRle(visib);
      gt.annotations.push_back(std::move(a));
    }
  }
  return gt;
}

namespace {
Json RleJson(const CocoRle& r, bool compressed) {
  Json s = Json::object();
  if (compressed) {
    s["counts"] = RleToString(r);
  } else {
    s["counts"] = Json::array();
    for (long c : r.counts) s["counts"].push_back(c);
  }
  s["size"] = Json::array({r.height, r.width});
  return s;
}
}  // namespace

std::string CocoGtJsonText(const CocoGt& gt, const std::string& dataset_name) {
  Json root = Json::object();
  root["annotations"] = Json::array();
  for (const auto& a : gt.annotations) {
    Json j = Json::object();
    j["area"] = static_cast<long long>(a.area);
    j["bbox"] = Json::array();
    for (double v : a.bbox) j["bbox"].push_back(static_cast<long long>(v));
    j["category_id"] = a.category_id;
    j["height"] = a.segm.height;
    j["id"] = a.id;
    j["ignore"] = a.ignore;
    j["image_id"] = a.image_id;
    j["iscrowd"] = a.iscrowd ? 1 : 0;
    j["segmentation"] = RleJson(a.segm, false);
    j["width"] = a.segm.width;
    root["annotations"].push_back(j);
  }
  root["categories"] = Json::array();
  for (const auto& c : gt.categories)
    root["categories"].push_back(
        {{"id", c.id}, {"name", std::to_string(c.id)}, {"supercategory", dataset_name}});
  root["images"] = Json::array();
  for (const auto& im : gt.images)
    root["images"].push_back({{"height", im.height}, {"id", im.id}, {"width", im.width}});
  root["info"] = {{"description", dataset_name}, {"url", "https://github.com/thodan/bop_toolkit"}};
  root["licenses"] = Json::array();
  return BopJsonText(root);
}

std::string CocoResultsJsonText(const std::vector<CocoResult>& results) {
  return BopJsonListText(results.size(), 160, [&](size_t i) {
    const CocoResult& r = results[i];
    std::string line = fmt::format(
        "{{\"scene_id\": {}, \"image_id\": {}, \"category_id\": {}, "
        "\"score\": {}",
        r.scene_id, r.image_id, r.category_id, PyFloatRepr(r.score));
    if (r.has_bbox) {
      line += ", \"bbox\": [";
      for (size_t k = 0; k < r.bbox.size(); ++k) line += (k ? ", " : "") + PyFloatRepr(r.bbox[k]);
      line += "]";
    }
    if (r.has_segm)
      line += fmt::format(", \"segmentation\": {{\"counts\": {}, \"size\": [{}, {}]}}",
                          Json(RleToString(r.segm)).dump(), r.segm.height, r.segm.width);
    if (r.has_time) line += ", \"time\": " + PyFloatRepr(r.time);
    line += "}";
    return line;
  });
}

}  // namespace bopeval

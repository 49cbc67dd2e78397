#include "dataset/dataset_params.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/model.h"

namespace bopeval {
namespace {

std::vector<int> Range(int a, int b_inclusive) {
  std::vector<int> v;
  for (int i = a; i <= b_inclusive; ++i) v.push_back(i);
  return v;
}

std::vector<int> ScenesFromFolders(const std::filesystem::path& split_path) {
  std::vector<int> ids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(split_path, ec)) {
    if (!e.is_directory()) continue;
    const std::string n = e.path().filename().string();
    if (n.size() == 6 && std::all_of(n.begin(), n.end(), ::isdigit)) ids.push_back(std::stoi(n));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace

std::vector<std::string> KnownDatasetNames() {
  return {"lm",    "lmo", "tless", "tudl", "tyol", "ruapc",  "icmi",   "icbin",
          "itodd", "hb",  "hbs",   "ycbv", "hope", "hopev2", "handal", "synth"};
}

DatasetParams GetDatasetParams(const std::string& dataset, const std::string& split,
                               const std::string& split_type_in, const DatasetOverrides& ov,
                               const std::filesystem::path& datasets_path) {
  DatasetParams p;
  p.name = dataset;
  p.folder = dataset == "hbs" ? "hb" : dataset;
  p.split = split;
  p.split_type = ov.split_type ? *ov.split_type : split_type_in;
  const bool test = split == "test";
  const std::vector<int> all_sym_tless = Range(1, 30);
  if (dataset == "lm") {
    p.scene_ids = Range(1, 15);
    p.obj_ids = Range(1, 15);
    p.symmetric_obj_ids = {3, 7, 10, 11};
    p.vsd_delta = 15;
  } else if (dataset == "lmo") {
    p.scene_ids = test ? std::vector<int>{2} : std::vector<int>{1, 5, 6, 8, 9, 10, 11, 12};
    p.obj_ids = {1, 5, 6, 8, 9, 10, 11, 12};
    p.symmetric_obj_ids = {10, 11};
    p.vsd_delta = 15;
  } else if (dataset == "tless") {
    if (p.split_type.empty()) p.split_type = "primesense";
    p.scene_ids = test ? Range(1, 20) : Range(1, 30);
    p.obj_ids = Range(1, 30);
    p.symmetric_obj_ids = all_sym_tless;
    p.vsd_delta = 15;
    if (test) {
      if (p.split_type == "canon") {
        p.im_width = 2560;
        p.im_height = 1920;
      } else {
        p.im_width = 720;
        p.im_height = 540;
      }
    } else {
      static const std::map<std::string, std::pair<int, int>> train = {
          {"primesense", {400, 400}},       {"kinect", {400, 400}}, {"canon", {1900, 1900}},
          {"render_reconst", {1280, 1024}}, {"pbr", {720, 540}},    {"synthetless", {400, 400}}};
      auto it = train.find(p.split_type);
      if (it != train.end()) std::tie(p.im_width, p.im_height) = it->second;
    }
  } else if (dataset == "tudl") {
    if (split == "train" && p.split_type.empty()) p.split_type = "render";
    p.scene_ids = Range(1, 3);
    p.obj_ids = Range(1, 3);
    p.vsd_delta = 15;
  } else if (dataset == "tyol") {
    p.scene_ids = Range(1, 21);
    p.obj_ids = Range(1, 21);
    p.symmetric_obj_ids = {3, 4, 5, 6, 7, 8, 10, 11, 12, 13, 15, 16, 17, 18, 19, 21};
    p.vsd_delta = 15;
  } else if (dataset == "ruapc") {
    p.scene_ids = Range(1, 14);
    p.obj_ids = Range(1, 14);
    p.symmetric_obj_ids = {8, 9, 12, 13};
    p.vsd_delta = 15;
  } else if (dataset == "icmi") {
    p.scene_ids = Range(1, 6);
    p.obj_ids = Range(1, 6);
    p.symmetric_obj_ids = {1, 2, 6};
    p.vsd_delta = 15;
  } else if (dataset == "icbin") {
    p.scene_ids = test ? Range(1, 3) : Range(1, 2);
    p.obj_ids = Range(1, 2);
    p.symmetric_obj_ids = {1};
    p.vsd_delta = 15;
  } else if (dataset == "itodd") {
    p.scene_ids = {1};
    p.obj_ids = Range(1, 28);
    p.symmetric_obj_ids = {2, 3, 4, 5, 7, 8, 9, 11, 12, 14, 17, 18, 19, 23, 24, 25, 27, 28};
    p.im_width = 1280;
    p.im_height = 960;
    p.vsd_delta = 5;
    p.depth_ext = ".tif";
    p.rgb_ext = ".tif";
  } else if (dataset == "hb" || dataset == "hbs") {
    if (p.split_type.empty()) p.split_type = "primesense";
    if (dataset == "hbs") {
      p.scene_ids = {3, 5, 13};
      p.obj_ids = {1, 3, 4, 8, 9, 10, 12, 15, 17, 18, 19, 22, 23, 29, 32, 33};
      p.symmetric_obj_ids = {10, 12, 18, 29};
    } else {
      p.scene_ids = Range(1, 13);
      p.obj_ids = Range(1, 33);
      p.symmetric_obj_ids = {6, 10, 11, 12, 13, 14, 18, 24, 29};
    }
    if (p.split_type == "kinect") {
      p.im_width = 1920;
      p.im_height = 1080;
    }
    p.vsd_delta = 15;
  } else if (dataset == "ycbv") {
    if (split == "train" && p.split_type.empty()) p.split_type = "real";
    p.scene_ids = test ? Range(48, 59) : std::vector<int>{};
    p.obj_ids = Range(1, 21);
    p.symmetric_obj_ids = {1, 13, 14, 16, 18, 19, 20, 21};
    p.vsd_delta = 15;
  } else if (dataset == "hope") {
    p.scene_ids = test ? Range(1, 40) : Range(1, 10);
    p.obj_ids = Range(1, 28);
    p.im_width = 1920;
    p.im_height = 1080;
    p.vsd_delta = 15;
  } else if (dataset == "hopev2") {
    p.scene_ids = test ? Range(1, 47) : Range(1, 10);
    p.obj_ids = Range(1, 28);
    p.im_width = 1920;
    p.im_height = 1080;
  } else if (dataset == "handal") {
    p.scene_ids = test ? Range(11, 71) : Range(1, 10);
    p.obj_ids = Range(1, 40);
    p.symmetric_obj_ids = {26, 35, 36, 37, 38, 39, 40};
    p.im_width = 1920;
    p.im_height = 1440;
    p.rgb_ext = ".jpg";
  } else if (dataset == "synth") {
    // `bopeval synth` datasets: 640x480, VSD delta 15 mm; object and scene ids, and the
    // symmetric objects for `ad`, come from the files (any --objects / --scenes works).
    p.vsd_delta = 15;
    p.known = false;
  } else {
    p.known = false;
    if (!ov.im_width || !ov.im_height) {
      throw std::invalid_argument(fmt::format(
          "dataset '{}' is not in bop_toolkit's table ({}); give --im-width and --im-height "
          "(and --vsd-delta, --sym-obj-ids as needed) to evaluate it",
          dataset, fmt::join(KnownDatasetNames(), ", ")));
    }
  }
  if (p.split_type == "pbr") {
    p.scene_ids = Range(0, 49);
    p.rgb_ext = ".jpg";
  }
  if (ov.im_width) p.im_width = *ov.im_width;
  if (ov.im_height) p.im_height = *ov.im_height;
  if (ov.vsd_delta) p.vsd_delta = *ov.vsd_delta;
  if (ov.symmetric_obj_ids) p.symmetric_obj_ids = *ov.symmetric_obj_ids;
  if (ov.obj_ids) p.obj_ids = *ov.obj_ids;
  if (ov.scene_ids) p.scene_ids = *ov.scene_ids;
  if (!p.known && !datasets_path.empty()) {
    const auto base = datasets_path / p.folder;
    if (!ov.scene_ids) p.scene_ids = ScenesFromFolders(base / p.SplitFolder());
    const auto info_path = base / "models_eval" / "models_info.json";
    if (std::filesystem::exists(info_path)) {
      const auto infos = LoadModelsInfo(info_path);
      if (!ov.obj_ids)
        for (const auto& [id, info] : infos) p.obj_ids.push_back(id);
      if (!ov.symmetric_obj_ids && dataset == "synth")
        for (const auto& [id, info] : infos)
          if (!info.symmetries_discrete.empty() || !info.symmetries_continuous.empty())
            p.symmetric_obj_ids.push_back(id);
    }
  }
  return p;
}

ResultFileName ParseResultFileName(const std::filesystem::path& path) {
  ResultFileName r;
  const std::string base = path.filename().string();
  r.result_name = base.substr(0, base.find('.'));
  std::vector<std::string> tok;
  size_t start = 0;
  while (true) {
    const size_t p = r.result_name.find('_', start);
    tok.push_back(
        r.result_name.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  auto bad = [&](const std::string& why) {
    return InputError(path.string(), 0, "file name",
                      fmt::format("{}; expected METHOD_DATASET-SPLIT[-SPLITTYPE][_ANY].csv "
                                  "(the method name must not contain '_')",
                                  why));
  };
  if (tok.size() < 2 || tok[0].empty()) throw bad("no '_' after the method name");
  r.method = tok[0];
  std::vector<std::string> ds;
  start = 0;
  while (true) {
    const size_t p = tok[1].find('-', start);
    ds.push_back(tok[1].substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  if (ds.size() < 2 || ds[0].empty() || ds[1].empty()) throw bad("no DATASET-SPLIT part");
  r.dataset = ds[0];
  r.split = ds[1];
  if (ds.size() > 2) r.split_type = ds[2];
  return r;
}

}  // namespace bopeval

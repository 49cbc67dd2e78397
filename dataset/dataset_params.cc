#include "dataset/dataset_params.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <limits>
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

// A BOP-Industrial sensor: scene_camera_{sensor}.json, {modality}_{sensor}/, depth_{sensor}/.
SensorLayout IndustrialLayout(const std::string& sensor, const std::string& modality, int w, int h,
                              const std::string& ext) {
  SensorLayout l;
  l.sensor = sensor;
  l.modality = modality;
  l.annotation_suffix = "_" + sensor;
  l.image_dir = modality + "_" + sensor;
  l.depth_dir = "depth_" + sensor;
  l.image_ext = l.depth_ext = ext;
  l.im_width = w;
  l.im_height = h;
  return l;
}

// A HOT3D sensor (separate annotations per modality): scene_camera_{modality}.json,
// {modality}/*.jpg, no depth.
SensorLayout Hot3dLayout(const std::string& sensor, const std::string& modality, int w, int h) {
  SensorLayout l;
  l.sensor = sensor;
  l.modality = modality;
  l.annotation_suffix = "_" + modality;
  l.image_dir = modality;
  l.image_ext = ".jpg";
  l.im_width = w;
  l.im_height = h;
  return l;
}

const std::vector<std::string> kBopIndustrialErrorTypes = {"ad", "add", "adi", "mssd", "mspd"};

}  // namespace

std::vector<std::string> KnownDatasetNames() {
  return {"lm",     "lmo",   "tless", "tudl",   "tyol",    "ruapc", "icmi",
          "icbin",  "itodd", "hb",    "hbs",    "ycbv",    "hope",  "hopev2",
          "handal", "hot3d", "ipd",   "xyzibd", "itoddmv", "synth"};
}

SensorLayout DatasetParams::Layout(int scene_id) const {
  if (sensors.empty()) {
    SensorLayout l;
    l.image_dir = name == "itodd" ? "gray" : "rgb";
    l.depth_dir = "depth";
    l.image_ext = rgb_ext;
    l.depth_ext = depth_ext;
    l.im_width = im_width;
    l.im_height = im_height;
    return l;
  }
  for (const SceneSensorRule& r : sensors)
    if (scene_id >= r.first_scene && scene_id <= r.last_scene) return r.layout;
  throw std::invalid_argument(
      fmt::format("scene_id {} not part of {} valid scenes", scene_id, name));
}

void DatasetParams::CheckErrorType(const std::string& error_type) const {
  if (supported_error_types.empty() ||
      std::find(supported_error_types.begin(), supported_error_types.end(), error_type) !=
          supported_error_types.end())
    return;
  throw std::invalid_argument(
      fmt::format("dataset '{}': error type '{}' is not supported (bop_toolkit's table lists {} "
                  "for it)",
                  name, error_type, fmt::join(supported_error_types, ", ")));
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
  } else if (dataset == "hot3d") {
    // BOP-H3: Quest3 scenes (train 0-1287, test 1288-1848) are evaluated on gray1, Aria
    // scenes (train 1849-3364, test 3365-3831) on rgb; cameras are `cam_model` descriptions.
    p.scene_ids = test ? Range(1288, 1848) : Range(0, 1287);
    if (test) {
      for (int i = 3365; i <= 3831; ++i) p.scene_ids.push_back(i);
    } else {
      for (int i = 1849; i <= 3364; ++i) p.scene_ids.push_back(i);
    }
    p.obj_ids = Range(1, 33);
    p.symmetric_obj_ids = {1, 2, 3, 5, 22, 24, 25, 29, 30, 32};
    p.sensors = {{0, 1848, Hot3dLayout("quest3", "gray1", 1280, 1024)},
                 {1849, 3831, Hot3dLayout("aria", "rgb", 1408, 1408)}};
    p.supported_error_types = kBopIndustrialErrorTypes;
  } else if (dataset == "ipd") {
    p.scene_ids = split == "train" ? Range(0, 9) : Range(0, 14);
    p.obj_ids = {0, 1, 4, 8, 10, 11, 14, 18, 19, 20};
    p.symmetric_obj_ids = {8, 14, 18, 19, 20};
    p.sensors = {{std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                  IndustrialLayout("photoneo", "rgb", 2064, 1544, ".png")}};
    p.supported_error_types = kBopIndustrialErrorTypes;
  } else if (dataset == "xyzibd") {
    const std::vector<int> val = {0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70};
    const std::vector<int> missing_pbr = {6, 7, 8, 18, 19, 20};
    if (split == "val") {
      p.scene_ids = val;
    } else if (split == "train") {
      for (int i = 0; i <= 50; ++i)
        if (std::find(missing_pbr.begin(), missing_pbr.end(), i) == missing_pbr.end())
          p.scene_ids.push_back(i);
    } else {
      for (int i = 1; i < 75; ++i)
        if (std::find(val.begin(), val.end(), i) == val.end()) p.scene_ids.push_back(i);
    }
    p.obj_ids = {1, 2, 4, 5, 6, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17};
    p.symmetric_obj_ids = {1, 2, 5, 8, 9, 11, 12, 16, 17};
    p.im_width = 1440;  // the "" (PBR, BOP-Classic layout) entry
    p.im_height = 1080;
    if (p.split_type != "pbr")
      p.sensors = {{std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                    IndustrialLayout("xyz", "gray", 1440, 1080, ".png")}};
    p.supported_error_types = kBopIndustrialErrorTypes;
  } else if (dataset == "itoddmv") {
    p.scene_ids = split == "train" ? Range(0, 49) : std::vector<int>{1};
    p.obj_ids = Range(1, 28);
    p.symmetric_obj_ids = {2, 3, 4, 5, 7, 8, 9, 11, 12, 14, 17, 18, 19, 23, 24, 25, 27, 28};
    p.im_width = 1280;  // the "" (PBR, BOP-Classic layout) entry
    p.im_height = 960;
    if (p.split_type != "pbr")
      p.sensors = {{std::numeric_limits<int>::min(), std::numeric_limits<int>::max(),
                    IndustrialLayout("3dlong", "gray", 1280, 960, ".tif")}};
    p.supported_error_types = kBopIndustrialErrorTypes;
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
    if (dataset != "xyzibd") p.scene_ids = Range(0, 49);
    p.rgb_ext = ".jpg";
  }
  if (!p.sensors.empty()) {  // the eval sensor's size (of the first rule: HOT3D's Quest3)
    p.im_width = p.sensors.front().layout.im_width;
    p.im_height = p.sensors.front().layout.im_height;
  }
  if (ov.im_width) p.im_width = *ov.im_width;
  if (ov.im_height) p.im_height = *ov.im_height;
  for (SceneSensorRule& r : p.sensors) {  // an override applies to every sensor
    if (ov.im_width) r.layout.im_width = *ov.im_width;
    if (ov.im_height) r.layout.im_height = *ov.im_height;
  }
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

#include "synth/synth_layouts.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <map>
#include <stdexcept>

#include "dataset/bop_dataset.h"
#include "dataset/bop_writers.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "dataset/targets.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

// The scene ids of the layout's test split that synthetic scenes 1..n become.
std::vector<int> LayoutSceneIds(const std::string& layout, const DatasetParams& table, int n) {
  std::vector<int> ids;
  if (layout == "hot3d") {  // Quest3 and Aria scenes alternately
    for (int i = 0; i < n; ++i) ids.push_back(i % 2 == 0 ? 1288 + i / 2 : 3365 + i / 2);
    return ids;
  }
  if (n > static_cast<int>(table.scene_ids.size()))
    throw std::invalid_argument(
        fmt::format("synth --layout {}: at most {} scenes (the test split "
                    "of bop_toolkit's table)",
                    layout, table.scene_ids.size()));
  return {table.scene_ids.begin(), table.scene_ids.begin() + n};
}

// A cam_model around the pinhole K of the rendered image (HOT3D's camera descriptions).
Json CamModel(const std::string& sensor, int im_id, const Eigen::Matrix3d& K,
              const SensorLayout& l) {
  Json m = Json::object();
  m["image_width"] = l.im_width;
  m["image_height"] = l.im_height;
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  Json p = Json::array();
  if (sensor == "quest3" && im_id % 2 == 1) {
    m["projection_model_type"] = "PinholePlane";
    for (double v : {fx, fy, cx, cy}) p.push_back(v);
  } else {
    m["projection_model_type"] = "CameraModelType.FISHEYE624";
    if (sensor == "aria") {  // f, cx, cy, k1-k6, p1, p2, s1-s4 (Aria-like coefficients)
      for (double v : {fx, cx, cy, 0.406093, -0.489688, 0.090512, 1.178666, -1.675657, 0.669428,
                       0.000447, -0.000109, -0.000439, 0.000118, 0.000181, -0.000112})
        p.push_back(v);
    } else {  // fx, fy, cx, cy, 12 coefficients
      for (double v : {fx, fy, cx, cy, -0.0175, 0.0832, -0.0612, 0.0185, -0.0021, 0.00012, 0.00031,
                       -0.00027, 0.0011, -0.00032, 0.00041, 0.00018})
        p.push_back(v);
    }
  }
  m["projection_params"] = p;
  return m;
}

void MoveFolder(const fs::path& from, const fs::path& to) {
  if (!fs::is_directory(from)) return;
  fs::create_directories(to.parent_path());
  fs::rename(from, to);
}

}  // namespace

std::vector<std::string> SynthLayoutNames() { return {"hot3d", "ipd", "xyzibd", "itoddmv"}; }

SynthLayoutFiles WriteSynthLayoutDataset(const fs::path& out, const std::string& layout,
                                         SynthOptions opt, const SynthPredictionOptions& popt) {
  const auto names = SynthLayoutNames();
  if (std::find(names.begin(), names.end(), layout) == names.end())
    throw std::invalid_argument(
        fmt::format("--layout: '{}' is not one of {}", layout, fmt::join(names, ", ")));
  const DatasetParams table = GetDatasetParams(layout, "test", "");
  const std::vector<int> scene_ids = LayoutSceneIds(layout, table, opt.num_scenes);
  opt.num_objects = static_cast<int>(table.obj_ids.size());
  opt.split = "test";
  opt.write_rgb = false;
  opt.write_masks = false;  // not read by the evaluation (gt-info writes them)

  const fs::path dataset_dir = out / layout;
  if (fs::exists(dataset_dir) && !fs::exists(dataset_dir / "bopeval_synth.json") &&
      !(fs::is_directory(dataset_dir) && fs::is_empty(dataset_dir)))
    throw std::invalid_argument(dataset_dir.string() +
                                " exists, is not empty and was not made by bopeval synth "
                                "(no bopeval_synth.json); refusing to overwrite it");
  // The classic synthetic dataset and its predictions, in a staging folder beside it.
  const fs::path staging = out / fmt::format(".bopeval_synth_{}_staging", layout);
  fs::remove_all(staging);
  struct Guard {
    fs::path dir;
    ~Guard() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } guard{staging};
  WriteSynthDataset(staging, "synth", opt);
  SynthPredictionOptions po = popt;
  po.split = "test";
  const SynthPredictionFiles pred =
      WriteSynthPredictions(staging, "synth", staging / "results", po);
  const fs::path src = staging / "synth";
  const fs::path dst = staging / layout;  // assembled here, then moved into place

  std::map<int, int> obj_map, scene_map;  // synthetic id -> table id
  for (size_t i = 0; i < table.obj_ids.size(); ++i)
    obj_map[static_cast<int>(i) + 1] = table.obj_ids[i];
  for (size_t i = 0; i < scene_ids.size(); ++i) scene_map[static_cast<int>(i) + 1] = scene_ids[i];

  // Models and models_info under the table's object ids.
  for (const char* folder : {"models", "models_eval"}) {
    const auto info = LoadModelsInfo(src / folder / "models_info.json");
    std::map<int, ModelInfo> remapped;
    for (const auto& [id, mi] : info) {
      remapped[obj_map.at(id)] = mi;
      fs::create_directories(dst / folder);
      fs::rename(src / folder / fmt::format("obj_{:06d}.ply", id),
                 dst / folder / fmt::format("obj_{:06d}.ply", obj_map.at(id)));
    }
    WriteFileAtomic(dst / folder / "models_info.json", ModelsInfoJsonText(remapped));
  }
  if (layout != "hot3d") fs::rename(src / "camera.json", dst / "camera.json");
  for (const char* t : {"test_targets_bop19.json", "test_targets_bop24.json"}) {
    std::vector<Target> targets = LoadTargets(src / t, false);
    for (Target& x : targets) {
      x.scene_id = scene_map.at(x.scene_id);
      if (x.obj_id >= 0) x.obj_id = obj_map.at(x.obj_id);
    }
    WriteFileAtomic(dst / t, TargetsJsonText(targets));
  }
  const BopPaths paths(out, table);
  SynthLayoutFiles files;
  for (const auto& [synth_scene, scene_id] : scene_map) {
    const SensorLayout l = table.Layout(scene_id);
    const fs::path from = src / "test" / fmt::format("{:06d}", synth_scene);
    const fs::path to = dst / "test" / fmt::format("{:06d}", scene_id);
    fs::create_directories(to);
    SceneGt gt = LoadSceneGt(from / "scene_gt.json");
    for (auto& [im, insts] : gt)
      for (GtInstance& g : insts) g.obj_id = obj_map.at(g.obj_id);
    WriteFileAtomic(to / ("scene_gt" + l.annotation_suffix + ".json"), SceneGtJsonText(gt));
    fs::rename(from / "scene_gt_info.json", to / ("scene_gt_info" + l.annotation_suffix + ".json"));
    if (layout == "hot3d") {
      const SceneCamera cams = LoadSceneCamera(from / "scene_camera.json");
      Json j = Json::object();
      for (const auto& [im, cam] : cams) {
        Json e = Json::object();
        e["cam_model"] = CamModel(l.sensor, im, cam.K, l);
        j[std::to_string(im)] = e;
      }
      WriteFileAtomic(to / ("scene_camera" + l.annotation_suffix + ".json"), BopJsonText(j));
    } else {
      fs::rename(from / "scene_camera.json", to / ("scene_camera" + l.annotation_suffix + ".json"));
      MoveFolder(from / "depth", to / l.depth_dir);  // PNG (itoddmv too: see the header)
    }
    MoveFolder(from / "mask", to / ("mask" + l.annotation_suffix));
    MoveFolder(from / "mask_visib", to / ("mask_visib" + l.annotation_suffix));
    files.num_images += static_cast<int>(gt.size());
  }
  WriteFileAtomic(dst / "bopeval_synth.json",
                  fmt::format("{{\"generator\": \"bopeval synth\", \"layout\": \"{}\", \"seed\": "
                              "{}}}",
                              layout, opt.seed));

  // The predictions with the table's ids.
  std::vector<Estimate> ests = LoadResultsCsv(pred.csv);
  for (Estimate& e : ests) {
    e.scene_id = scene_map.at(e.scene_id);
    e.obj_id = obj_map.at(e.obj_id);
  }
  files.num_rows = static_cast<int>(ests.size());
  files.dataset_dir = dataset_dir;
  files.csv = out / "results" / fmt::format("{}_{}-test.csv", po.method, layout);
  files.obj_ids = table.obj_ids;
  files.scene_ids = scene_ids;
  // Into place: the dataset folder, then the CSV.
  fs::remove_all(dataset_dir);
  fs::create_directories(out);
  fs::rename(dst, dataset_dir);
  WriteFileAtomic(files.csv, ResultsCsvText(ests));
  return files;
}

}  // namespace bopeval

#include "annotate/gt_info_pipeline.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/input_error.h"
#include "core/progress.h"
#include "dataset/bop_dataset.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/scene.h"

namespace bopeval {

void GtInfoRunOptions::Check() const {
  if (datasets_path.empty()) throw std::invalid_argument("gt-info: no datasets path");
  if (dataset.empty()) throw std::invalid_argument("gt-info: no dataset name");
  if (in_place && !out_dir.empty())
    throw std::invalid_argument("gt-info: an output folder and in_place exclude each other");
  if (!(gt_info.delta >= 0)) throw std::invalid_argument("gt-info: delta must be >= 0 (mm)");
}

std::filesystem::path RunGtInfo(const GtInfoRunOptions& c) {
  c.Check();
  const DatasetParams params =
      GetDatasetParams(c.dataset, c.split, c.split_type, c.overrides, c.datasets_path);
  const BopPaths paths(c.datasets_path, params);
  std::vector<int> scenes = c.scenes;
  if (scenes.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(paths.SplitDir())) {
      const std::string n = e.path().filename().string();
      if (e.is_directory() && n.size() == 6 &&
          n.find_first_not_of("0123456789") == std::string::npos)
        scenes.push_back(std::stoi(n));
    }
    std::sort(scenes.begin(), scenes.end());
  }
  // Load every scene first: bad input fails before anything is written.
  struct Scene {
    int id;
    SceneCamera camera;
    SceneGt gt;
  };
  std::vector<Scene> loaded;
  std::set<int> obj_ids;
  for (int s : scenes) {
    if (params.Layout(s).depth_dir.empty())  // HOT3D: calc_gt_info.py needs depth images
      throw std::invalid_argument(
          fmt::format("dataset '{}': gt-info needs depth images; scene {}'s eval sensor '{}' "
                      "has none",
                      params.name, s, params.Layout(s).sensor));
    Scene sc{s, LoadSceneCamera(paths.SceneCamera(s)), LoadSceneGt(paths.SceneGt(s))};
    for (const auto& [im, gts] : sc.gt) {
      if (!sc.camera.count(im))
        throw InputError(paths.SceneCamera(s).string(), 0, std::to_string(im),
                         "image of scene_gt.json has no camera entry");
      if (sc.camera.at(im).HasCamModel())  // calc_gt_info.py renders with cam_K
        throw InputError(paths.SceneCamera(s).string(), 0, std::to_string(im) + ".cam_model",
                         "gt-info needs a pinhole cam_K; this image has a cam_model");
      for (const GtInstance& g : gts) obj_ids.insert(g.obj_id);
    }
    loaded.push_back(std::move(sc));
  }
  Renderer renderer;
  std::string model_type = c.model_type;
  if (model_type.empty() && params.name == "tless") model_type = "cad";
  const std::filesystem::path models_dir =
      paths.DatasetDir() / (model_type.empty() ? "models" : "models_" + model_type);
  for (int id : obj_ids)
    renderer.AddModel(LoadPlyModel(models_dir / fmt::format("obj_{:06d}.ply", id), id));
  const GtInfoOptions& opt = c.gt_info;
  const std::filesystem::path out_root =
      c.in_place ? std::filesystem::path()
                 : (c.out_dir.empty() ? std::filesystem::path("gt_info") : c.out_dir) /
                       params.folder / params.SplitFolder();
  auto scene_dir = [&](int s) {
    return c.in_place ? paths.SceneDir(s) : out_root / fmt::format("{:06d}", s);
  };
  // Everything is written to a staging folder first and moved into place
  // only when every scene succeeded: a failure leaves no partial output.
  // (What killed runs left there goes first.)
  const std::filesystem::path staging_parent =
      c.in_place ? paths.SplitDir() : out_root.parent_path();
  RemoveStaleTemporaries(staging_parent);
  const std::filesystem::path staging = staging_parent / StagingFolderName(0);
  std::filesystem::remove_all(staging);
  auto staged = [&](int s) { return staging / fmt::format("{:06d}", s); };
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> moves;
  struct StagingGuard {
    std::filesystem::path dir;
    ~StagingGuard() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } guard{staging};
  long total = 0;
  for (const Scene& sc : loaded) total += static_cast<long>(sc.gt.size());
  Progress progress("gt-info images", total, c.quiet);
  for (const Scene& sc : loaded) {
    std::vector<int> ims;
    for (const auto& [im, g] : sc.gt) ims.push_back(im);
    std::vector<std::vector<GtInstanceInfo>> infos(ims.size());
    const SensorLayout layout = params.Layout(sc.id);
    const std::string& sfx = layout.annotation_suffix;  // "" for BOP-Classic
    tbb::parallel_for(size_t(0), ims.size(), [&](size_t i) {
      const int im = ims[i];
      const CameraInfo& cam = sc.camera.at(im);
      // As calc_gt_info.py: a missing .tif depth image is looked for as .png.
      std::filesystem::path depth_path = paths.Depth(sc.id, im);
      if (depth_path.extension() == ".tif" && !std::filesystem::exists(depth_path))
        depth_path.replace_extension(".png");
      const DepthImage depth =
          LoadDepthImage(depth_path, cam.depth_scale, layout.im_width, layout.im_height);
      infos[i] = CalcImageGtInfo(renderer, sc.gt.at(im), cam.K, depth, opt);
      progress.Add();
    });
    SceneGtInfo info;
    for (size_t i = 0; i < ims.size(); ++i) {
      for (size_t g = 0; g < infos[i].size(); ++g) {
        info[ims[i]].push_back(infos[i][g].info);
        if (opt.compute_masks) {
          const std::string name = fmt::format("{:06d}_{:06d}.png", ims[i], g);
          SaveMaskPng(staged(sc.id) / ("mask" + sfx) / name, infos[i][g].mask);
          SaveMaskPng(staged(sc.id) / ("mask_visib" + sfx) / name, infos[i][g].mask_visib);
          for (const char* kind : {"mask", "mask_visib"})
            moves.emplace_back(staged(sc.id) / (kind + sfx) / name,
                               scene_dir(sc.id) / (kind + sfx) / name);
        }
      }
      if (infos[i].empty()) info[ims[i]] = {};
    }
    const std::string info_name = "scene_gt_info" + sfx + ".json";
    WriteFileAtomic(staged(sc.id) / info_name, SceneGtInfoJsonText(info));
    moves.emplace_back(staged(sc.id) / info_name, scene_dir(sc.id) / info_name);
  }
  progress.Finish();
  for (const auto& [from, to] : moves) {
    std::filesystem::create_directories(to.parent_path());
    std::filesystem::rename(from, to);
  }
  return c.in_place ? paths.SplitDir() : out_root;
}

}  // namespace bopeval

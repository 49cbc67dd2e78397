#include "cli/gt_info_command.h"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>

#include "cli/cli_util.h"
#include "dataset/bop_dataset.h"
#include "dataset/image.h"
#include "dataset/input_error.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/progress.h"
#include "dataset/scene.h"
#include "render/gt_info.h"

namespace bopeval {

struct GtInfoCommand {
  CLI::App* app = nullptr;
  std::string datasets_path, dataset, split = "test", split_type, out;
  std::vector<int> scenes;
  double delta = 15.0;
  bool in_place = false, no_masks = false, quiet = false;
  int threads = 0;
  std::optional<int> im_width, im_height;
  std::string model_type;
};

std::shared_ptr<GtInfoCommand> AddGtInfoCommand(CLI::App& app) {
  auto c = std::make_shared<GtInfoCommand>();
  c->app = app.add_subcommand(
      "gt-info", "scene_gt_info.json, mask/ and mask_visib/ from GT poses and test depth");
  c->app->add_option("--datasets-path", c->datasets_path, "Folder holding the BOP datasets")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--dataset", c->dataset, "Dataset name (e.g. lmo)")->required();
  c->app->add_option("--split", c->split, "Split")->capture_default_str();
  c->app->add_option("--split-type", c->split_type, "Split type (e.g. primesense)");
  c->app->add_option("--scenes", c->scenes, "Scene ids (default: every scene folder)");
  c->app->add_option("--delta", c->delta, "Visibility tolerance in mm (5 for ITODD/PBR)")
      ->capture_default_str();
  auto* out = c->app->add_option(
      "--out", c->out, "Output root: OUT/<dataset>/<split>/<scene>/... (default gt_info)");
  c->app->add_flag("--in-place", c->in_place, "Write into the dataset's scene folders")
      ->excludes(out);
  c->app->add_flag("--no-masks", c->no_masks, "Only scene_gt_info.json, no mask PNGs");
  c->app->add_option("--model-type", c->model_type,
                     "Meshes to render: models_<TYPE>/ (e.g. eval); default models/ "
                     "(models_cad/ for T-LESS), as calc_gt_info.py");
  c->app->add_option("--im-width", c->im_width, "Image width (datasets outside the table)");
  c->app->add_option("--im-height", c->im_height, "Image height (datasets outside the table)");
  c->app->add_option("--threads", c->threads, "Worker threads (0 = all cores)");
  c->app->add_flag("--quiet,-q", c->quiet, "No progress line on stderr");
  return c;
}

int RunGtInfoCommand(const GtInfoCommand& c) {
  if (!*c.app) return -1;
  const auto limit = LimitThreads(c.threads);
  return GuardedRun([&] {
    DatasetOverrides ov;
    ov.im_width = c.im_width;
    ov.im_height = c.im_height;
    const DatasetParams params =
        GetDatasetParams(c.dataset, c.split, c.split_type, ov, c.datasets_path);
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
      Scene sc{s, LoadSceneCamera(paths.SceneCamera(s)), LoadSceneGt(paths.SceneGt(s))};
      for (const auto& [im, gts] : sc.gt) {
        if (!sc.camera.count(im))
          throw InputError(paths.SceneCamera(s).string(), 0, std::to_string(im),
                           "image of scene_gt.json has no camera entry");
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
    GtInfoOptions opt;
    opt.delta = c.delta;
    opt.compute_masks = !c.no_masks;
    const std::filesystem::path out_root =
        c.in_place ? std::filesystem::path()
                   : std::filesystem::path(c.out.empty() ? "gt_info" : c.out) / params.folder /
                         params.SplitFolder();
    auto scene_dir = [&](int s) {
      return c.in_place ? paths.SceneDir(s) : out_root / fmt::format("{:06d}", s);
    };
    // Everything is written to a staging folder first and moved into place
    // only when every scene succeeded: a failure leaves no partial output.
    const std::filesystem::path staging =
        (c.in_place ? paths.SplitDir() : out_root.parent_path()) /
        fmt::format(".bopeval_gt_info_staging_{}", static_cast<long>(::getpid()));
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
      tbb::parallel_for(size_t(0), ims.size(), [&](size_t i) {
        const int im = ims[i];
        const CameraInfo& cam = sc.camera.at(im);
        const DepthImage depth = LoadDepthImage(paths.Depth(sc.id, im), cam.depth_scale,
                                                params.im_width, params.im_height);
        infos[i] = CalcImageGtInfo(renderer, sc.gt.at(im), cam.K, depth, opt);
        progress.Add();
      });
      SceneGtInfo info;
      for (size_t i = 0; i < ims.size(); ++i) {
        for (size_t g = 0; g < infos[i].size(); ++g) {
          info[ims[i]].push_back(infos[i][g].info);
          if (!c.no_masks) {
            const std::string name = fmt::format("{:06d}_{:06d}.png", ims[i], g);
            SaveMaskPng(staged(sc.id) / "mask" / name, infos[i][g].mask);
            SaveMaskPng(staged(sc.id) / "mask_visib" / name, infos[i][g].mask_visib);
            for (const char* kind : {"mask", "mask_visib"})
              moves.emplace_back(staged(sc.id) / kind / name, scene_dir(sc.id) / kind / name);
          }
        }
        if (infos[i].empty()) info[ims[i]] = {};
      }
      WriteFileAtomic(staged(sc.id) / "scene_gt_info.json", SceneGtInfoJsonText(info));
      moves.emplace_back(staged(sc.id) / "scene_gt_info.json",
                         scene_dir(sc.id) / "scene_gt_info.json");
    }
    progress.Finish();
    for (const auto& [from, to] : moves) {
      std::filesystem::create_directories(to.parent_path());
      std::filesystem::rename(from, to);
    }
    std::printf("%s\n", (c.in_place ? paths.SplitDir() : out_root).c_str());
    return 0;
  });
}

}  // namespace bopeval

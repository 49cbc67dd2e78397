#include "model_runner/driver.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/input_error.h"
#include "core/progress.h"
#include "dataset/bop_dataset.h"
#include "dataset/dataset_params.h"
#include "dataset/detections.h"
#include "dataset/scene.h"

namespace bopeval {

RunnerConfig MakeRunnerConfig(const RunOptions& o, int* skipped) {
  const DatasetParams params =
      GetDatasetParams(o.dataset, o.split, o.split_type, {}, o.datasets_path);
  RunnerConfig c;
  c.datasets_path = o.datasets_path;
  c.dataset = o.dataset;
  c.dataset_dir = o.datasets_path / params.folder;
  c.dataset_obj_ids = params.obj_ids;
  c.model = o.model;
  c.tta = o.tta;
  c.options = o.options;
  c.threads = o.threads;
  c.detections_file = o.detections;
  c.detections = LoadDetections(o.detections);
  if (skipped) *skipped = 0;
  if (o.skip_other_objects) {
    std::vector<Detection> kept;
    for (const Detection& d : c.detections) {
      if (std::find(c.dataset_obj_ids.begin(), c.dataset_obj_ids.end(), d.obj_id) !=
          c.dataset_obj_ids.end())
        kept.push_back(d);
      else if (skipped)
        ++*skipped;
    }
    c.detections = std::move(kept);
  }
  CheckDetectionObjects(c.detections, c.dataset_obj_ids, o.detections.string(),
                        "the objects of dataset " + o.dataset +
                            " (--skip-other-objects drops such detections, as the official "
                            "MRC-Net inference does)");
  return c;
}

RunSummary RunPoseRunner(PoseRunner* runner, const RunOptions& o) {
  int skipped = 0;
  const RunnerConfig config = MakeRunnerConfig(o, &skipped);
  const DatasetParams params =
      GetDatasetParams(o.dataset, o.split, o.split_type, {}, o.datasets_path);
  const BopPaths paths(o.datasets_path, params);
  runner->Configure(config);

  RunSummary summary;
  summary.skipped_detections = skipped;
  const auto groups = GroupDetectionsByImage(config.detections);
  std::map<int, SceneCamera> cameras;
  Progress progress("run images", static_cast<long>(groups.size()), o.quiet);
  for (const auto& [key, dets] : groups) {
    const auto [scene_id, im_id] = key;
    auto cam_it = cameras.find(scene_id);
    if (cam_it == cameras.end())
      cam_it = cameras.emplace(scene_id, LoadSceneCamera(paths.SceneCamera(scene_id))).first;
    auto im_cam = cam_it->second.find(im_id);
    if (im_cam == cam_it->second.end())
      throw InputError(paths.SceneCamera(scene_id).string(), 0, std::to_string(im_id),
                       fmt::format("no camera for image {} (detections name scene {} image {})",
                                   im_id, scene_id, im_id));
    ImageRequest req;
    req.scene_id = scene_id;
    req.im_id = im_id;
    req.K = im_cam->second.K;
    req.image_path = paths.Rgb(scene_id, im_id);
    if (!std::filesystem::exists(req.image_path)) {
      const auto gray = paths.SceneDir(scene_id) / "gray" / fmt::format("{:06d}.tif", im_id);
      if (std::filesystem::exists(gray)) req.image_path = gray;
    }
    req.detections = dets;
    const auto t0 = std::chrono::steady_clock::now();
    ImageResult r = runner->Run(req);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double time = r.time_s.value_or(wall);
    for (Estimate& e : r.estimates) {
      e.scene_id = scene_id;
      e.im_id = im_id;
      e.time = time;
    }
    if (time > 0) summary.total_time_s += time;
    summary.num_detections += static_cast<int>(dets.size());
    summary.estimates.insert(summary.estimates.end(), r.estimates.begin(), r.estimates.end());
    ++summary.num_images;
    progress.Add();
  }
  progress.Finish();
  return summary;
}

}  // namespace bopeval

#include "model_runner/driver.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <set>

#include "core/input_error.h"
#include "core/progress.h"
#include "dataset/bop_dataset.h"
#include "dataset/dataset_params.h"
#include "dataset/detections.h"
#include "dataset/scene.h"
#include "eval/error_records.h"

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
  auto groups = GroupDetectionsByImage(config.detections);
  if (o.shard) {  // by scene, or by image when there are fewer scenes than shards
    const std::vector<SceneTargets> all = DetectionTargets(config.detections);
    summary.units = ShardUnitsOf(all, *o.shard);
    std::set<std::pair<int, int>> keep;
    for (const SceneTargets& st : ShardTargets(all, *o.shard))
      for (const ImageTargets& it : st.images) keep.insert({st.scene_id, it.im_id});
    for (auto it = groups.begin(); it != groups.end();)
      it = keep.count(it->first) ? std::next(it) : groups.erase(it);
  }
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

namespace bopeval {

std::vector<SceneTargets> DetectionTargets(const std::vector<Detection>& detections) {
  std::vector<SceneTargets> targets;
  for (const auto& [key, dets] : GroupDetectionsByImage(detections)) {
    if (targets.empty() || targets.back().scene_id != key.first) targets.push_back({key.first, {}});
    targets.back().images.push_back({key.second, {}});
  }
  return targets;
}

void WriteRunPart(const RunSummary& summary, const std::filesystem::path& part_dir,
                  const ShardRun& run, const std::filesystem::path& detections) {
  ShardRun r = run;
  Json counts = Json::object();  // the shard's own (not compared between parts)
  counts["num_images"] = summary.num_images;
  counts["num_detections"] = summary.num_detections;
  counts["total_time_s"] = summary.total_time_s;
  counts["skipped_detections"] = summary.skipped_detections;
  r.manifest["counts"] = counts;
  StagedOutput files(part_dir.parent_path());
  PartWriter part(&files, part_dir);
  part.Add("rows.csv", ResultsCsvText(summary.estimates));
  part.AddManifest(r, detections, summary.units);
  std::filesystem::remove_all(part_dir);  // an earlier try of this shard
  files.Commit();
}

RunSummary MergeRunParts(const PartSet& parts, const RunOptions& options) {
  const RunnerConfig config = MakeRunnerConfig(options);
  const std::vector<SceneTargets> targets = DetectionTargets(config.detections);
  CheckPartResults(parts, options.detections, targets);
  RunSummary s;
  CsvOptions any;  // the runner's rows as it wrote them: no rotation check
  any.rotation_tolerance = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(parts.parts.size());
  for (size_t k = 0; k < parts.parts.size(); ++k) {
    const std::string mfile = (parts.parts[k] / kPartManifestName).string();
    const Json& m = JsonMember(parts.manifests[k], "counts", mfile, "");
    if (!m.is_object()) throw InputError(mfile, 0, "counts", "expected an object");
    const std::filesystem::path rows_file = parts.parts[k] / "rows.csv";
    const std::vector<Estimate> rows = LoadResultsCsv(rows_file, any);
    std::set<std::pair<int, int>> images;
    for (const SceneTargets& st : ShardTargets(targets, {static_cast<int>(k), n}))
      for (const ImageTargets& it : st.images) images.insert({st.scene_id, it.im_id});
    for (const Estimate& e : rows) {
      if (!images.count({e.scene_id, e.im_id}))
        throw InputError(rows_file.string(), e.line, "im_id",
                         fmt::format("scene {} image {} is not one of part {}'s images (the "
                                     "detections' images of its units)",
                                     e.scene_id, e.im_id, k));
      if (!config.dataset_obj_ids.empty() &&
          std::find(config.dataset_obj_ids.begin(), config.dataset_obj_ids.end(), e.obj_id) ==
              config.dataset_obj_ids.end())
        throw InputError(rows_file.string(), e.line, "obj_id",
                         fmt::format("object {} is not in dataset {}", e.obj_id, options.dataset));
    }
    s.estimates.insert(s.estimates.end(), rows.begin(), rows.end());
    const int num_images =
        JsonInt(JsonMember(m, "num_images", mfile, "counts"), mfile, "counts.num_images");
    if (num_images != static_cast<int>(images.size()))
      throw InputError(mfile, 0, "counts.num_images",
                       fmt::format("{} images; part {} has {}", num_images, k, images.size()));
    s.num_images += num_images;
    s.num_detections +=
        JsonInt(JsonMember(m, "num_detections", mfile, "counts"), mfile, "counts.num_detections");
    s.skipped_detections += JsonInt(JsonMember(m, "skipped_detections", mfile, "counts"), mfile,
                                    "counts.skipped_detections");
    s.total_time_s +=
        JsonNumber(JsonMember(m, "total_time_s", mfile, "counts"), mfile, "counts.total_time_s");
  }
  return s;
}

}  // namespace bopeval

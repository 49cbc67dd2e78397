#include "eval/errors_stage.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <numeric>

#include "core/input_error.h"
#include "core/progress.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "eval/vsd_errors.h"
#include "metrics/pose_error.h"

namespace bopeval {
namespace {

using Job = ErrorJob;

}  // namespace

std::vector<ErrorJob> ListErrorJobs(const DatasetData& data, const ResultsData& results,
                                    int n_top) {
  std::vector<ErrorJob> jobs;
  for (const SceneTargets& st : data.targets) {
    for (const ImageTargets& it : st.images) {
      for (const Target& t : it.objects) {
        const int k = n_top == 0  ? std::numeric_limits<int>::max()
                      : n_top < 0 ? t.inst_count
                                  : n_top;
        auto g = results.groups.find({st.scene_id, it.im_id, t.obj_id});
        if (g == results.groups.end()) continue;
        std::vector<int> order(g->second.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          return results.estimates[g->second[a]].score > results.estimates[g->second[b]].score;
        });
        for (int i = 0; i < static_cast<int>(order.size()) && i < k; ++i)
          jobs.push_back({st.scene_id, it.im_id, t.obj_id, g->second[order[i]], order[i]});
      }
    }
  }
  return jobs;
}

ErrorSet ComputeErrors(const DatasetData& data, const ResultsData& results, ErrorType type,
                       const ErrorsOptions& opt) {
  ErrorSet set;
  set.type = type;
  set.n_top = opt.n_top;
  if (type == ErrorType::kVsd && !opt.renderer) throw std::invalid_argument("VSD needs a renderer");
  double vsd_delta = 0;
  if (type == ErrorType::kVsd) {
    if (opt.vsd_delta)
      vsd_delta = *opt.vsd_delta;
    else if (data.params.vsd_delta)
      vsd_delta = *data.params.vsd_delta;
    else
      throw std::invalid_argument(
          fmt::format("dataset '{}' has no VSD delta in bop_toolkit's table; give --vsd-delta",
                      data.params.name));
  }

  for (const SceneTargets& st : data.targets) {
    set.scene_order.push_back(st.scene_id);
    set.scenes[st.scene_id];
  }
  const std::vector<Job> jobs = ListErrorJobs(data, results, opt.n_top);

  // VSD needs the test depth of each image: load the ones with jobs once.
  std::map<std::pair<int, int>, size_t> depth_index;
  std::vector<std::pair<int, int>> depth_keys;
  if (type == ErrorType::kVsd) {
    for (const Job& j : jobs) {
      const auto key = std::make_pair(j.scene_id, j.im_id);
      if (depth_index.emplace(key, depth_keys.size()).second) depth_keys.push_back(key);
    }
  }
  std::vector<DepthImage> depths(depth_keys.size());
  const BopPaths paths = data.paths();
  tbb::parallel_for(size_t(0), depth_keys.size(), [&](size_t i) {
    const auto [scene_id, im_id] = depth_keys[i];
    const CameraInfo& cam = data.scenes.at(scene_id).camera.at(im_id);
    depths[i] = LoadDepthImage(paths.Depth(scene_id, im_id), cam.depth_scale, data.params.im_width,
                               data.params.im_height);
  });

  // VSD: one GT render per GT instance that some estimate is compared with.
  std::map<std::tuple<int, int, int>, size_t> gt_render_index;
  std::vector<std::tuple<int, int, int>> gt_render_keys;
  if (type == ErrorType::kVsd) {
    for (const Job& j : jobs) {
      const auto& im_gt = data.scenes.at(j.scene_id).gt.at(j.im_id);
      for (int g = 0; g < static_cast<int>(im_gt.size()); ++g) {
        if (im_gt[g].obj_id != j.obj_id) continue;
        const auto key = std::make_tuple(j.scene_id, j.im_id, g);
        if (gt_render_index.emplace(key, gt_render_keys.size()).second)
          gt_render_keys.push_back(key);
      }
    }
  }
  std::vector<DepthPatch> gt_renders(gt_render_keys.size());
  tbb::parallel_for(size_t(0), gt_render_keys.size(), [&](size_t i) {
    const auto [scene_id, im_id, gt_id] = gt_render_keys[i];
    const SceneData& sd = data.scenes.at(scene_id);
    const GtInstance& gt = sd.gt.at(im_id)[gt_id];
    gt_renders[i] =
        RenderGtForVsd(*opt.renderer, gt.obj_id, gt.cam_from_model, sd.camera.at(im_id).K,
                       data.params.im_width, data.params.im_height);
  });

  // ADI: one k-d tree per object, in model coordinates.
  std::map<int, std::unique_ptr<ModelNnIndex>> nn_index;
  if (type == ErrorType::kAdi || type == ErrorType::kAd) {
    for (const Job& j : jobs)
      if (!nn_index.count(j.obj_id))
        nn_index[j.obj_id] = std::make_unique<ModelNnIndex>(data.models.at(j.obj_id).vertices);
  }

  std::vector<ErrorRecord> records(jobs.size());
  Progress progress(fmt::format("errors {}", ErrorTypeName(type)), static_cast<long>(jobs.size()),
                    opt.quiet);
  tbb::parallel_for(size_t(0), jobs.size(), [&](size_t ji) {
    const Job& j = jobs[ji];
    const Estimate& est = results.estimates[j.est_index];
    const SceneData& sd = data.scenes.at(j.scene_id);
    const std::vector<GtInstance>& im_gt = sd.gt.at(j.im_id);
    const std::vector<GtInfo>& im_info = sd.gt_info.at(j.im_id);
    const CameraInfo& cam = sd.camera.at(j.im_id);
    const ModelInfo& info = data.models_info.at(j.obj_id);
    ErrorRecord r;
    r.scene_id = j.scene_id;
    r.im_id = j.im_id;
    r.obj_id = j.obj_id;
    r.est_id = j.est_id;
    r.score = est.score;
    for (int gt_id = 0; gt_id < static_cast<int>(im_gt.size()); ++gt_id) {
      const GtInstance& gt = im_gt[gt_id];
      if (gt.obj_id != j.obj_id) continue;
      GtError ge;
      ge.gt_id = gt_id;
      ge.visib_fract = im_info[gt_id].visib_fract;
      const Pose& cam_from_model_est = est.cam_from_model;
      const Pose& cam_from_model_gt = gt.cam_from_model;
      const Eigen::Vector3d& t_e = cam_from_model_est.t;
      const Eigen::Vector3d& t_g = cam_from_model_gt.t;
      const double inf = std::numeric_limits<double>::infinity();
      auto pts = [&]() -> const Points3& { return data.models.at(j.obj_id).vertices; };
      switch (type) {
        case ErrorType::kVsd: {
          const DepthImage& depth = depths[depth_index.at({j.scene_id, j.im_id})];
          const DepthPatch& gt_render =
              gt_renders[gt_render_index.at(std::make_tuple(j.scene_id, j.im_id, gt_id))];
          ge.values = ComputeVsdErrors(*opt.renderer, j.obj_id, info.diameter, cam_from_model_est,
                                       cam_from_model_gt, gt_render, cam.K, depth, vsd_delta,
                                       opt.vsd_taus, opt.vsd_normalized_by_diameter);
          break;
        }
        case ErrorType::kMssd:
          ge.values = {opt.precheck && CentersFarApart(t_e, t_g, info.diameter)
                           ? inf
                           : Mssd(cam_from_model_est, cam_from_model_gt, pts(),
                                  data.symmetries.at(j.obj_id))};
          break;
        case ErrorType::kMspd:
          ge.values = {Mspd(cam_from_model_est, cam_from_model_gt, cam.K, pts(),
                            data.symmetries.at(j.obj_id))};
          break;
        case ErrorType::kAd:
        case ErrorType::kAdd:
        case ErrorType::kAdi: {
          bool sym = type == ErrorType::kAdi;
          if (type == ErrorType::kAd) {
            const auto& s = data.params.symmetric_obj_ids;
            sym = std::find(s.begin(), s.end(), j.obj_id) != s.end();
          }
          if (opt.precheck && CentersFarApart(t_e, t_g, info.diameter)) {
            ge.values = {inf};
          } else {
            ge.values = {
                sym ? Adi(cam_from_model_est, cam_from_model_gt, pts(), *nn_index.at(j.obj_id))
                    : Add(cam_from_model_est, cam_from_model_gt, pts())};
          }
          break;
        }
        case ErrorType::kRe:
          ge.values = {Re(cam_from_model_est, cam_from_model_gt)};
          break;
        case ErrorType::kTe:
          ge.values = {Te(cam_from_model_est, cam_from_model_gt)};
          break;
        case ErrorType::kProj:
          ge.values = {Proj(cam_from_model_est, cam_from_model_gt, cam.K, pts())};
          break;
      }
      r.errors.push_back(std::move(ge));
    }
    records[ji] = std::move(r);
    progress.Add();
  });
  progress.Finish();
  for (size_t i = 0; i < jobs.size(); ++i)
    set.scenes[jobs[i].scene_id].push_back(std::move(records[i]));
  return set;
}

std::vector<std::filesystem::path> WriteErrorSet(const ErrorSet& set,
                                                 const std::filesystem::path& result_dir,
                                                 const ErrorsOptions& opt, double vsd_delta) {
  std::vector<std::filesystem::path> dirs;
  for (const ErrorFolder& f : SplitErrorFolders(set, result_dir, opt.vsd_taus, vsd_delta)) {
    WriteOutputFiles(ErrorFolderFiles(f));
    dirs.push_back(f.dir);
  }
  return dirs;
}

}  // namespace bopeval

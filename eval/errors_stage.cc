#include "eval/errors_stage.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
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
  data.params.CheckErrorType(ErrorTypeName(type));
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
  const BopPaths paths = data.paths();
  if (type == ErrorType::kVsd) {  // bop_toolkit asserts a K for VSD
    for (const Job& j : jobs)
      if (data.scenes.at(j.scene_id).camera.at(j.im_id).HasCamModel())
        throw InputError(paths.SceneCamera(j.scene_id).string(), 0,
                         fmt::format("{}.cam_model", j.im_id),
                         "VSD needs a pinhole cam_K; this image has a cam_model");
  }

  // ADI: one k-d tree per object, in model coordinates.
  std::map<int, std::unique_ptr<ModelNnIndex>> nn_index;
  if (type == ErrorType::kAdi || type == ErrorType::kAd) {
    for (const Job& j : jobs)
      if (!nn_index.count(j.obj_id))
        nn_index[j.obj_id] = std::make_unique<ModelNnIndex>(data.models.at(j.obj_id).vertices);
  }

  // The errors of one job; VSD's come computed per image (one per GT instance of the object,
  // in gt_id order).
  auto compute = [&](size_t ji, const std::vector<std::vector<double>>* vsd_values) {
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
        case ErrorType::kVsd:
          ge.values = (*vsd_values)[r.errors.size()];
          break;
        case ErrorType::kMssd:
          ge.values = {opt.precheck && CentersFarApart(t_e, t_g, info.diameter)
                           ? inf
                           : Mssd(cam_from_model_est, cam_from_model_gt, pts(),
                                  data.symmetries.at(j.obj_id))};
          break;
        case ErrorType::kMspd:
          ge.values = {Mspd(cam_from_model_est, cam_from_model_gt, cam.model, pts(),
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
          ge.values = {Proj(cam_from_model_est, cam_from_model_gt, cam.model, pts())};
          break;
      }
      r.errors.push_back(std::move(ge));
    }
    return r;
  };

  std::vector<ErrorRecord> records(jobs.size());
  Progress progress(fmt::format("errors {}", ErrorTypeName(type)), static_cast<long>(jobs.size()),
                    opt.quiet);
  if (type != ErrorType::kVsd) {
    tbb::parallel_for(size_t(0), jobs.size(), [&](size_t ji) {
      records[ji] = compute(ji, nullptr);
      progress.Add();
    });
  } else {
    // VSD streams image by image: an image's test depth and renders live only while its jobs
    // run (on one thread), so memory does not grow with the number of images. Jobs come
    // grouped by image.
    std::vector<std::pair<size_t, size_t>> images;  // [begin, end) of each image's jobs
    for (size_t b = 0; b < jobs.size();) {
      size_t e = b + 1;
      while (e < jobs.size() && jobs[e].scene_id == jobs[b].scene_id &&
             jobs[e].im_id == jobs[b].im_id)
        ++e;
      images.emplace_back(b, e);
      b = e;
    }
    VsdParams vp;
    vp.delta = vsd_delta;
    vp.taus = opt.vsd_taus;
    vp.normalized_by_diameter = opt.vsd_normalized_by_diameter;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, images.size(), 1), [&](const tbb::blocked_range<size_t>& rr) {
          for (size_t ii = rr.begin(); ii != rr.end(); ++ii) {
            const auto [b, e] = images[ii];
            const int scene_id = jobs[b].scene_id, im_id = jobs[b].im_id;
            const SceneData& sd = data.scenes.at(scene_id);
            const CameraInfo& cam = sd.camera.at(im_id);
            const std::vector<GtInstance>& im_gt = sd.gt.at(im_id);
            VsdImageJob vj;
            vj.renderer = opt.renderer;
            vj.K = cam.K;
            vj.width = data.params.im_width;
            vj.height = data.params.im_height;
            vj.depth_path = paths.Depth(scene_id, im_id);
            vj.depth_scale = cam.depth_scale;
            vj.params = vp;
            for (const GtInstance& gt : im_gt) vj.gts.push_back({gt.obj_id, &gt.cam_from_model});
            for (size_t ji = b; ji < e; ++ji) {
              VsdImageJob::Est est;
              est.obj_id = jobs[ji].obj_id;
              est.cam_from_model = &results.estimates[jobs[ji].est_index].cam_from_model;
              est.diameter = data.models_info.at(jobs[ji].obj_id).diameter;
              for (int g = 0; g < static_cast<int>(im_gt.size()); ++g)
                if (im_gt[g].obj_id == est.obj_id) est.gts.push_back(g);
              vj.ests.push_back(std::move(est));
            }
            const auto values = ComputeImageVsdErrors(vj);
            for (size_t ji = b; ji < e; ++ji) {
              records[ji] = compute(ji, &values[ji - b]);
              progress.Add();
            }
          }
        });
  }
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

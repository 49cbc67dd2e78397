#include "eval/vsd_errors.h"

#include <algorithm>
#include <ctime>
#include <stdexcept>

namespace bopeval {
namespace {

RenderOptions SingleThreaded() {
  RenderOptions ro;
  ro.parallel = false;  // the errors stage runs images in parallel
  return ro;
}

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Adds the thread CPU time since the last call to *slot (nothing without times).
class PartClock {
 public:
  explicit PartClock(VsdPartTimes* times) : times_(times), last_(times ? ThreadCpuSeconds() : 0) {}
  void Charge(double VsdPartTimes::*slot) {
    if (!times_) return;
    const double now = ThreadCpuSeconds();
    times_->*slot += now - last_;
    last_ = now;
  }

 private:
  VsdPartTimes* times_;
  double last_;
};

}  // namespace

DepthPatch RenderGtForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_gt,
                          const Eigen::Matrix3d& K, int width, int height) {
  return RenderForVsd(renderer, obj_id, cam_from_model_gt, K, width, height, SingleThreaded());
}

std::vector<double> ComputeVsdErrors(const Renderer& renderer, int obj_id, double diameter,
                                     const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                     const DepthPatch& gt_render, const Eigen::Matrix3d& K,
                                     const DepthImage& depth, double delta,
                                     const std::vector<double>& taus, bool normalized_by_diameter) {
  VsdParams p;
  p.delta = delta;
  p.taus = taus;
  p.normalized_by_diameter = normalized_by_diameter;
  return VsdWithGtRender(renderer, obj_id, cam_from_model_est, cam_from_model_gt, gt_render, depth,
                         K, diameter, p, SingleThreaded());
}

std::vector<std::vector<std::vector<double>>> ComputeImageVsdErrors(const VsdImageJob& job,
                                                                    VsdPartTimes* times) {
  PartClock clock(times);
  const VsdParams& p = job.params;
  const RenderOptions ro = SingleThreaded();
  // The precheck of every pair (VsdWithGtRender's): no overlap gives 1.0 without rendering.
  std::vector<std::vector<char>> overlap(job.ests.size());
  std::vector<char> gt_needed(job.gts.size(), 0), est_needed(job.ests.size(), 0);
  for (size_t e = 0; e < job.ests.size(); ++e) {
    const VsdImageJob::Est& est = job.ests[e];
    overlap[e].resize(est.gts.size());
    for (size_t k = 0; k < est.gts.size(); ++k) {
      const VsdImageJob::Gt& gt = job.gts[static_cast<size_t>(est.gts[k])];
      overlap[e][k] =
          SphereProjectionsOverlap(0.5 * est.diameter, est.cam_from_model->t, gt.cam_from_model->t);
      if (overlap[e][k]) {
        est_needed[e] = 1;
        gt_needed[static_cast<size_t>(est.gts[k])] = 1;
      }
    }
  }
  std::vector<DepthPatch> gt_renders(job.gts.size()), est_renders(job.ests.size());
  for (size_t g = 0; g < job.gts.size(); ++g) {
    if (!gt_needed[g]) continue;
    gt_renders[g] = RenderForVsd(*job.renderer, job.gts[g].obj_id, *job.gts[g].cam_from_model,
                                 job.K, job.width, job.height, ro);
    if (times) ++times->gt_renders;
  }
  clock.Charge(&VsdPartTimes::gt_render);
  for (size_t e = 0; e < job.ests.size(); ++e) {
    if (!est_needed[e]) continue;
    est_renders[e] = RenderForVsd(*job.renderer, job.ests[e].obj_id, *job.ests[e].cam_from_model,
                                  job.K, job.width, job.height, ro);
    if (times) ++times->est_renders;
  }
  clock.Charge(&VsdPartTimes::est_render);
  // Test depth: only the rows of the union boxes (pixels outside both renders are not read).
  int row_begin = job.height, row_end = 0;
  for (size_t e = 0; e < job.ests.size(); ++e) {
    for (size_t k = 0; k < job.ests[e].gts.size(); ++k) {
      if (!overlap[e][k]) continue;
      const PixelBox box =
          est_renders[e].hit_box.Union(gt_renders[static_cast<size_t>(job.ests[e].gts[k])].hit_box);
      if (box.empty()) continue;
      row_begin = std::min(row_begin, box.y0);
      row_end = std::max(row_end, box.y1);
    }
  }
  thread_local DepthImage depth;
  LoadDepthImageRows(job.depth_path, job.depth_scale, job.width, job.height, row_begin, row_end,
                     &depth);
  if (times) {
    ++times->images;
    times->depth_rows += std::max(0, std::min(row_end, depth.height) - row_begin);
  }
  clock.Charge(&VsdPartTimes::decode);
  std::vector<std::vector<std::vector<double>>> out(job.ests.size());
  for (size_t e = 0; e < job.ests.size(); ++e) {
    const VsdImageJob::Est& est = job.ests[e];
    out[e].resize(est.gts.size());
    for (size_t k = 0; k < est.gts.size(); ++k) {
      if (!overlap[e][k]) {
        out[e][k].assign(p.taus.size(), 1.0);
        continue;
      }
      out[e][k] = VsdFromRenders(depth, est_renders[e], gt_renders[static_cast<size_t>(est.gts[k])],
                                 job.K, est.diameter, p)
                      .errors;
      if (times) ++times->pairs;
    }
  }
  clock.Charge(&VsdPartTimes::vsd);
  return out;
}

}  // namespace bopeval

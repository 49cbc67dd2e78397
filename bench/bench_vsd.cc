// Where the VSD errors stage spends its time, per part, on a dataset:
//   bench_vsd DATASETS_PATH RESULTS_CSV [--reps N] [--no-eval] [--im-width W --im-height H]
// Prints, single-threaded (thread CPU ms): the parts of the errors stage's pipeline
// (ComputeImageVsdErrors: depth PNG decode of the needed rows, GT renders, estimate renders,
// VSD arithmetic) next to the same parts done the way the stage did them before (whole depth
// decoded, every GT instance of the image's objects rendered, the estimate rendered once per
// GT pair), per estimate and per image; then the whole VSD errors stage
// (ComputeErrors) with 1 and 2 threads (CPU and wall), and the whole BOP'19 evaluation
// (RunEval, default errors vsd,mssd,mspd, files written to a temporary folder) with 1 and 2
// threads. Every figure is the best of --reps runs (default 3).
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <string>

#include "dataset/image.h"
#include "eval/bop19.h"
#include "eval/errors_stage.h"
#include "eval/vsd_errors.h"
#include "metrics/vsd.h"
#include "render/renderer.h"

using namespace bopeval;
using Clock = std::chrono::steady_clock;

namespace {

double Wall(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }
double ThreadCpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double ProcessCpu() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// The VsdImageJob of every image with VSD jobs (as the errors stage builds them).
std::vector<VsdImageJob> ImageJobs(const DatasetData& data, const ResultsData& results,
                                   const Renderer& renderer, size_t* n_estimates) {
  const std::vector<ErrorJob> jobs = ListErrorJobs(data, results, -1);
  *n_estimates = jobs.size();
  const BopPaths paths = data.paths();
  std::vector<VsdImageJob> out;
  for (size_t b = 0; b < jobs.size();) {
    size_t e = b + 1;
    while (e < jobs.size() && jobs[e].scene_id == jobs[b].scene_id &&
           jobs[e].im_id == jobs[b].im_id)
      ++e;
    const SceneData& sd = data.scenes.at(jobs[b].scene_id);
    const CameraInfo& cam = sd.camera.at(jobs[b].im_id);
    const std::vector<GtInstance>& im_gt = sd.gt.at(jobs[b].im_id);
    VsdImageJob vj;
    vj.renderer = &renderer;
    vj.K = cam.K;
    vj.width = data.params.im_width;
    vj.height = data.params.im_height;
    vj.depth_path = paths.Depth(jobs[b].scene_id, jobs[b].im_id);
    vj.depth_scale = cam.depth_scale;
    vj.params.delta = *data.params.vsd_delta;
    for (const GtInstance& gt : im_gt) vj.gts.push_back({gt.obj_id, &gt.cam_from_model});
    for (size_t ji = b; ji < e; ++ji) {
      VsdImageJob::Est est;
      est.obj_id = jobs[ji].obj_id;
      est.cam_from_model = &results.estimates[jobs[ji].est_index].cam_from_model;
      est.diameter = data.models_info.at(est.obj_id).diameter;
      for (int g = 0; g < static_cast<int>(im_gt.size()); ++g)
        if (im_gt[g].obj_id == est.obj_id) est.gts.push_back(g);
      vj.ests.push_back(std::move(est));
    }
    out.push_back(std::move(vj));
    b = e;
  }
  return out;
}

// The stage's former way, part by part.
VsdPartTimes FormerPipeline(const std::vector<VsdImageJob>& images) {
  VsdPartTimes t;
  RenderOptions ro;
  ro.parallel = false;
  for (const VsdImageJob& vj : images) {
    double c = ThreadCpu();
    const DepthImage depth = LoadDepthImage(vj.depth_path, vj.depth_scale, vj.width, vj.height);
    double n = ThreadCpu();
    t.decode += n - c;
    c = n;
    ++t.images;
    t.depth_rows += depth.height;
    std::map<int, DepthPatch> gt;
    for (size_t g = 0; g < vj.gts.size(); ++g) {
      bool used = false;
      for (const auto& est : vj.ests) used = used || est.obj_id == vj.gts[g].obj_id;
      if (!used) continue;
      gt[static_cast<int>(g)] = RenderForVsd(
          *vj.renderer, vj.gts[g].obj_id, *vj.gts[g].cam_from_model, vj.K, vj.width, vj.height, ro);
      ++t.gt_renders;
    }
    n = ThreadCpu();
    t.gt_render += n - c;
    for (const auto& est : vj.ests) {
      for (int g : est.gts) {
        if (!SphereProjectionsOverlap(0.5 * est.diameter, est.cam_from_model->t,
                                      vj.gts[static_cast<size_t>(g)].cam_from_model->t))
          continue;
        c = ThreadCpu();
        const DepthPatch er = RenderForVsd(*vj.renderer, est.obj_id, *est.cam_from_model, vj.K,
                                           vj.width, vj.height, ro);
        n = ThreadCpu();
        t.est_render += n - c;
        ++t.est_renders;
        VsdFromRenders(depth, er, gt.at(g), vj.K, est.diameter, vj.params);
        t.vsd += ThreadCpu() - n;
        ++t.pairs;
      }
    }
  }
  return t;
}

VsdPartTimes Best(const VsdPartTimes& a, const VsdPartTimes& b) {
  VsdPartTimes r = a;
  r.decode = std::min(a.decode, b.decode);
  r.gt_render = std::min(a.gt_render, b.gt_render);
  r.est_render = std::min(a.est_render, b.est_render);
  r.vsd = std::min(a.vsd, b.vsd);
  return r;
}

void PrintParts(const char* name, const VsdPartTimes& t, size_t n_est) {
  const double total = t.decode + t.gt_render + t.est_render + t.vsd;
  auto row = [&](const char* part, double s, long count, const char* what) {
    fmt::print("| {} | {} | {:.3f} | {:.3f} | {} {} | {:.1f} % |\n", name, part, 1e3 * s / n_est,
               1e3 * s / t.images, count, what, 100.0 * s / total);
  };
  row("depth PNG decode", t.decode, t.depth_rows, "rows");
  row("GT renders", t.gt_render, t.gt_renders, "renders");
  row("estimate renders", t.est_render, t.est_renders, "renders");
  row("VSD arithmetic (10 tau)", t.vsd, t.pairs, "pairs");
  fmt::print("| {} | **all parts** | **{:.3f}** | {:.3f} | {} images | 100 % |\n", name,
             1e3 * total / n_est, 1e3 * total / t.images, t.images);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    fmt::print(stderr,
               "usage: bench_vsd DATASETS_PATH RESULTS_CSV [--reps N] [--no-eval] [--im-width W "
               "--im-height H]\n");
    return 2;
  }
  const std::filesystem::path datasets = argv[1], csv = argv[2];
  int reps = 3;
  bool run_eval = true;
  DatasetOverrides overrides;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::stoi(argv[++i]));
    if (a == "--no-eval") run_eval = false;
    if (a == "--im-width" && i + 1 < argc) overrides.im_width = std::stoi(argv[++i]);
    if (a == "--im-height" && i + 1 < argc) overrides.im_height = std::stoi(argv[++i]);
  }
  DatasetOptions lo;
  lo.datasets_path = datasets;
  lo.overrides = overrides;
  const ResultFileName name = ParseResultFileName(csv);
  const DatasetData data = LoadDatasetData(name.dataset, name.split, name.split_type, lo);
  const ResultsData results = LoadResults(csv, data);
  Renderer renderer;
  for (const auto& [id, m] : data.models) renderer.AddModel(m);
  size_t n_est = 0;
  const std::vector<VsdImageJob> images = ImageJobs(data, results, renderer, &n_est);
  fmt::print("{}: {} images with VSD jobs, {} estimates evaluated, {}x{}, best of {}\n\n",
             csv.filename().string(), images.size(), n_est, data.params.im_width,
             data.params.im_height, reps);

  VsdPartTimes former, now;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    for (int r = 0; r < reps; ++r) {
      const VsdPartTimes f = FormerPipeline(images);
      former = r == 0 ? f : Best(former, f);
      VsdPartTimes t;
      for (const VsdImageJob& vj : images) ComputeImageVsdErrors(vj, &t);
      now = r == 0 ? t : Best(now, t);
    }
  }
  fmt::print("| pipeline | part | ms / estimate | ms / image | work | share |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- |\n");
  PrintParts("former", former, n_est);
  PrintParts("now", now, n_est);

  ErrorsOptions eo;
  eo.quiet = true;
  eo.renderer = &renderer;
  double stage_cpu[2] = {1e30, 1e30}, stage_wall[2] = {1e30, 1e30};
  for (int k = 0; k < 2; ++k) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, k + 1);
    for (int r = 0; r < reps; ++r) {
      const double c = ProcessCpu();
      const auto w = Clock::now();
      ComputeErrors(data, results, ErrorType::kVsd, eo);
      stage_wall[k] = std::min(stage_wall[k], Wall(w));
      stage_cpu[k] = std::min(stage_cpu[k], ProcessCpu() - c);
    }
  }
  fmt::print(
      "\n| VSD errors stage (ComputeErrors) | CPU ms / estimate | wall s | wall ms / estimate |\n");
  fmt::print("| --- | --- | --- | --- |\n");
  for (int k = 0; k < 2; ++k)
    fmt::print("| {} thread{} | {:.3f} | {:.3f} | {:.3f} |\n", k + 1, k ? "s" : "",
               1e3 * stage_cpu[k] / n_est, stage_wall[k], 1e3 * stage_wall[k] / n_est);
  fmt::print("2 threads vs 1 (wall): {:.2f}x\n", stage_wall[0] / stage_wall[1]);

  if (run_eval) {
    EvalOptions opt;
    opt.input.datasets_path = datasets;
    opt.input.overrides = overrides;
    opt.out_dir = std::filesystem::temp_directory_path() / "bopeval_bench_vsd";
    opt.quiet = true;
    double wall[2] = {1e30, 1e30};
    for (int k = 0; k < 2; ++k) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, k + 1);
      for (int r = 0; r < reps; ++r) {
        const auto w = Clock::now();
        RunEval(csv, opt);
        wall[k] = std::min(wall[k], Wall(w));
      }
    }
    std::filesystem::remove_all(opt.out_dir);
    fmt::print(
        "\nwhole BOP'19 eval (RunEval, vsd,mssd,mspd, loading + files): 1 thread {:.3f} s, "
        "2 threads {:.3f} s ({:.2f}x)\n",
        wall[0], wall[1], wall[0] / wall[1]);
  }
  return 0;
}

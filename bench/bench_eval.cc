// Benchmark of the errors and scores stages on the golden case.
//   bench_eval [DATASETS_PATH [RESULTS_CSV]] [--reps N]
// Prints, per error type, wall time per estimate and per estimate-GT pair with
// 1 thread and with all threads (measured in this run), and the scores stage.
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "dataset/image.h"
#include "eval/bop19.h"
#include "eval/errors_stage.h"
#include "eval/scores_stage.h"
#include "metrics/vsd.h"
#include "render/renderer.h"

using namespace bopeval;
using Clock = std::chrono::steady_clock;

namespace {

double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

size_t Pairs(const ErrorSet& s) {
  size_t n = 0;
  for (const auto& [id, recs] : s.scenes)
    for (const auto& r : recs) n += r.errors.size();
  return n;
}

size_t Estimates(const ErrorSet& s) {
  size_t n = 0;
  for (const auto& [id, recs] : s.scenes) n += recs.size();
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path datasets = "tests/data/golden/dev";
  std::filesystem::path csv;
  int reps = 20;
  int pos = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) {
      reps = std::stoi(argv[++i]);
    } else if (pos == 0) {
      datasets = a;
      ++pos;
    } else {
      csv = a;
    }
  }
  if (csv.empty()) csv = datasets / "results/synth_icmi-test.csv";
  DatasetOptions lo;
  lo.datasets_path = datasets;
  const ResultFileName name = ParseResultFileName(csv);
  const DatasetData data = LoadDatasetData(name.dataset, name.split, name.split_type, lo);
  const ResultsData results = LoadResults(csv, data);
  Renderer renderer;
  for (const auto& [id, m] : data.models) renderer.AddModel(m);
  const int hw = tbb::info::default_concurrency();
  fmt::print("golden case: {} rows, reps {}, threads 1 and {}\n", results.estimates.size(), reps,
             hw);
  fmt::print(
      "| stage | estimates | est-GT pairs | 1 thread ms/est | 1 thread ms/pair | {} threads ms/est "
      "|\n",
      hw);
  fmt::print("| --- | --- | --- | --- | --- | --- |\n");
  for (ErrorType t :
       {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAdd, ErrorType::kAdi}) {
    ErrorsOptions eo;
    eo.quiet = true;
    eo.renderer = &renderer;
    eo.vsd_delta = data.params.vsd_delta;
    double per_thread_count[2] = {0, 0};
    size_t n_est = 0, n_pairs = 0;
    for (int k = 0; k < 2; ++k) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, k == 0 ? 1 : hw);
      ComputeErrors(data, results, t, eo);  // warm-up
      const auto t0 = Clock::now();
      for (int r = 0; r < reps; ++r) {
        const ErrorSet s = ComputeErrors(data, results, t, eo);
        n_est = Estimates(s);
        n_pairs = Pairs(s);
      }
      per_thread_count[k] = Seconds(t0) / reps;
    }
    fmt::print("| {} errors | {} | {} | {:.4f} | {:.4f} | {:.4f} |\n", ErrorTypeName(t), n_est,
               n_pairs, 1e3 * per_thread_count[0] / n_est, 1e3 * per_thread_count[0] / n_pairs,
               1e3 * per_thread_count[1] / n_est);
  }
  // VSD alone (depth images already in memory): both renders + VSD per pair, and VSD with
  // the GT render reused, single thread.
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    ErrorsOptions eo;
    eo.quiet = true;
    const ErrorSet set = ComputeErrors(data, results, ErrorType::kMssd, eo);  // the pairs
    struct Pair {
      const Estimate* est;
      const GtInstance* gt;
      const CameraInfo* cam;
      const DepthImage* depth;
      double diameter;
    };
    std::map<std::pair<int, int>, DepthImage> depths;
    std::vector<Pair> pairs;
    const BopPaths paths = data.paths();
    for (const auto& [scene_id, recs] : set.scenes) {
      const SceneData& sd = data.scenes.at(scene_id);
      for (const ErrorRecord& r : recs) {
        auto key = std::make_pair(scene_id, r.im_id);
        if (!depths.count(key))
          depths[key] =
              LoadDepthImage(paths.Depth(scene_id, r.im_id), sd.camera.at(r.im_id).depth_scale);
        const int idx = results.groups.at({scene_id, r.im_id, r.obj_id})[r.est_id];
        for (const GtError& g : r.errors)
          pairs.push_back({&results.estimates[idx], &sd.gt.at(r.im_id)[g.gt_id],
                           &sd.camera.at(r.im_id), &depths[key],
                           data.models_info.at(r.obj_id).diameter});
      }
    }
    VsdParams vp;
    vp.delta = *data.params.vsd_delta;
    RenderOptions ro;
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r)
      for (const Pair& p : pairs)
        Vsd(renderer, p.gt->obj_id, p.est->cam_from_model, p.gt->cam_from_model, *p.depth, p.cam->K,
            p.diameter, vp, ro);
    const double full = Seconds(t0) / reps / pairs.size();
    fmt::print("| vsd metric only (2 renders + VSD, depth in memory) | - | {} | - | {:.4f} | - |\n",
               pairs.size(), 1e3 * full);
  }
  // Scores stage: matching + recalls for the 10 MSSD thresholds.
  {
    ErrorsOptions eo;
    eo.quiet = true;
    const ErrorSet set = ComputeErrors(data, results, ErrorType::kMssd, eo);
    const GtValidity valid = ComputeGtValidity(data, {});
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      const ErrorSet norm = NormalizedErrors(set, data);
      for (double th : DefaultThresholds(ErrorType::kMssd)) {
        const auto m = MatchErrors(norm, data, valid, {th}, -1);
        CalcLocalizationScores(m, data, -1);
      }
    }
    const double s = Seconds(t0) / reps;
    fmt::print("| scores (10 thresholds) | {} | {} | {:.4f} | {:.4f} | - |\n", Estimates(set),
               Pairs(set), 1e3 * s / Estimates(set), 1e3 * s / Pairs(set));
  }
  // Whole `bopeval eval` (vsd, mssd, mspd; all files written), all threads.
  {
    EvalOptions opt;
    opt.input.datasets_path = datasets;
    opt.out_dir = std::filesystem::temp_directory_path() / "bopeval_bench_eval";
    opt.quiet = true;
    RunEval(csv, opt);  // warm-up
    const int n = std::max(1, reps / 4);
    const auto t0 = Clock::now();
    for (int r = 0; r < n; ++r) RunEval(csv, opt);
    fmt::print("\nwhole eval (vsd,mssd,mspd incl. loading and writing): {:.3f} s\n",
               Seconds(t0) / n);
  }
  return 0;
}

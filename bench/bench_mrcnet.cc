// CPU cost of the MRC-Net runner per detection: stage 1, render, stage 2, TTA off / on
// (OpenCV dnn + Embree), beside PyTorch on the same network widths measured in the same run
// when /usr/bin/python3 has torch (model_runner/mrcnet/export/bench_torch.py).
//
//   bench_mrcnet [--model DIR] [--datasets-path DIR --dataset NAME --detections FILE]
//                [--rounds N] [--threads N] [--widths fixture|official] [--no-torch]
//                [--backend opencv|torch]
// --backend torch: the libtorch backend on the model's TorchScript traces (export_mrcnet.py
// --torchscript; needs a build with -DBOPEVAL_WITH_TORCH=ON).
// Defaults: the committed fixture (reduced widths, tests/data/mrcnet_fixture).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <limits>

#include "dataset/bop_dataset.h"
#include "dataset/dataset_params.h"
#include "dataset/detections.h"
#include "dataset/scene.h"
#include "model_runner/mrcnet/mrcnet_runner.h"

using namespace bopeval;

int main(int argc, char** argv) {
  const std::filesystem::path fixture =
      std::filesystem::path(BOPEVAL_SOURCE_DIR) / "tests/data/mrcnet_fixture";
  std::string model = (fixture / "split").string();
  std::string datasets_path = (fixture / "datasets").string();
  std::string dataset = "lmo";
  std::string detections = (fixture / "detections.json").string();
  std::string widths = "fixture";
  std::string backend = "opencv";
  int rounds = 3, threads = 0, max_detections = 2;
  bool no_torch = false;
  CLI::App app{"MRC-Net runner CPU benchmark"};
  app.add_option("--model", model, "Export folder (model.json)")->capture_default_str();
  app.add_option("--datasets-path", datasets_path)->capture_default_str();
  app.add_option("--dataset", dataset)->capture_default_str();
  app.add_option("--detections", detections)->capture_default_str();
  app.add_option("--max-detections", max_detections)->capture_default_str();
  app.add_option("--rounds", rounds, "Minimum over this many rounds")->capture_default_str();
  app.add_option("--threads", threads, "OpenCV / torch threads (0 = default)");
  app.add_option("--widths", widths, "Widths of the PyTorch twin: fixture|official")
      ->capture_default_str();
  app.add_option("--backend", backend, "opencv (ONNX, OpenCV dnn) | torch (TorchScript, libtorch)")
      ->capture_default_str();
  app.add_flag("--no-torch", no_torch, "Skip the PyTorch measurement");
  CLI11_PARSE(app, argc, argv);

  try {
    const DatasetParams params = GetDatasetParams(dataset, "test", "", {}, datasets_path);
    const BopPaths paths(datasets_path, params);
    std::vector<Detection> dets = LoadDetections(detections);
    if (static_cast<int>(dets.size()) > max_detections) dets.resize(max_detections);
    const MrcNetBackend be = ParseMrcNetBackend(backend);
    std::printf("model %s, %zu detections, %d rounds (min), threads %d, backend %s\n",
                model.c_str(), dets.size(), rounds, threads, backend.c_str());
    std::printf("%-8s %10s %10s %10s %10s %10s\n", "TTA", "prep ms", "stage1 ms", "render ms",
                "stage2 ms", "total ms");
    int num_rot = 0;
    for (bool tta : {false, true}) {
      MrcNetRunner runner;
      MrcNetOptions options{tta, std::nullopt, threads};
      options.backend = be;
      runner.Load(model, datasets_path / std::filesystem::path(params.folder), options);
      num_rot = runner.model_info().num_rotation_bins;
      double best[5];
      std::fill(best, best + 5, std::numeric_limits<double>::infinity());
      std::map<int, SceneCamera> cams;
      for (int r = 0; r < rounds + 1; ++r) {  // round 0 loads the graphs (warm-up)
        double sum[5] = {0, 0, 0, 0, 0};
        for (const Detection& d : dets) {
          if (!cams.count(d.scene_id))
            cams[d.scene_id] = LoadSceneCamera(paths.SceneCamera(d.scene_id));
          const FloatImage img = LoadBgrImage(paths.Rgb(d.scene_id, d.im_id));
          const MrcNetDetectionResult res =
              runner.RunDetection(img, cams[d.scene_id].at(d.im_id).K, d);
          sum[0] += res.preprocess_s;
          sum[1] += res.stage1_s;
          sum[2] += res.render_s;
          sum[3] += res.stage2_s;
          sum[4] += res.total_s;
        }
        if (r == 0) continue;
        for (int i = 0; i < 5; ++i) best[i] = std::min(best[i], sum[i] / dets.size());
      }
      std::printf("%-8s %10.1f %10.1f %10.1f %10.1f %10.1f   (%s, per detection)\n",
                  tta ? "on (4)" : "off (1)", best[0] * 1e3, best[1] * 1e3, best[2] * 1e3,
                  best[3] * 1e3, best[4] * 1e3,
                  be == MrcNetBackend::kTorch ? "libtorch" : "OpenCV dnn");
    }
    if (no_torch) return 0;
    const std::string script =
        (std::filesystem::path(BOPEVAL_SOURCE_DIR) / "model_runner/mrcnet/export/bench_torch.py")
            .string();
    const std::string cmd = fmt::format(
        "/usr/bin/python3 -c 'import torch' 2>/dev/null && /usr/bin/python3 {} "
        "--widths {} --n-rot {} --rounds {} --threads {} 2>/dev/null",
        script, widths, num_rot, rounds, threads);
    std::string line;
    if (FILE* p = popen(cmd.c_str(), "r")) {
      char buf[4096];
      while (fgets(buf, sizeof buf, p)) line += buf;
      pclose(p);
    }
    if (line.empty()) {
      std::printf("PyTorch: not installed (/usr/bin/python3 cannot import torch): C++ only\n");
    } else {
      std::printf("PyTorch (same widths, random weights, reference forward, no render): %s",
                  line.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_mrcnet: %s\n", e.what());
    return 2;
  }
  return 0;
}

// libFuzzer harness for bopeval's input readers (dataset/): one binary, the reader chosen by
// BOPEVAL_FUZZ_TARGET (results_csv, json, scene_gt, scene_camera, scene_gt_info, models_info,
// targets, detections, ply, depth_png, mask_png, rgb_image, coco_results, coco_gt). Built with
// -DBOPEVAL_FUZZ=ON (clang, -fsanitize=fuzzer,address,undefined); run by tests/dataset/run_fuzz.sh.
//
// Every reader must either return or throw InputError: any other exception, a crash, a
// sanitizer report, a hang (libFuzzer -timeout) or runaway memory (-rss_limit_mb) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include "core/input_error.h"
#include "dataset/coco.h"
#include "dataset/detections.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "tests/fuzz_support.h"

namespace fs = std::filesystem;

namespace {

std::string g_target;
fs::path g_dir;  // a private folder for the readers that take a path

fs::path WriteInput(const std::string& bytes, const char* name) {
  const fs::path p = g_dir / name;
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) std::abort();
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  return p;
}

void Read(const std::string& bytes) {
  using namespace bopeval;
  if (g_target == "results_csv") {
    ParseResultsCsv(bytes, "fuzz.csv");
  } else if (g_target == "json") {
    ParseJsonText(bytes, "fuzz.json");
  } else if (g_target == "scene_gt") {
    LoadSceneGt(WriteInput(bytes, "scene_gt.json"));
  } else if (g_target == "scene_camera") {
    LoadSceneCamera(WriteInput(bytes, "scene_camera.json"));
  } else if (g_target == "scene_gt_info") {
    LoadSceneGtInfo(WriteInput(bytes, "scene_gt_info.json"));
  } else if (g_target == "models_info") {
    LoadModelsInfo(WriteInput(bytes, "models_info.json"));
  } else if (g_target == "targets") {
    LoadTargets(WriteInput(bytes, "test_targets_bop19.json"), false);
  } else if (g_target == "detections") {
    LoadDetections(WriteInput(bytes, "detections.json"));
  } else if (g_target == "ply") {
    LoadPlyModel(WriteInput(bytes, "obj_000001.ply"), 1);
  } else if (g_target == "depth_png") {
    const auto path = WriteInput(bytes, "depth.png");
    try {  // VSD's row reader (libdeflate fast path) on the same bytes, then the whole image
      DepthImage rows;
      LoadDepthImageRows(path, 0.1, 0, 0, 1, 40, &rows);
    } catch (const InputError&) {
    }
    LoadDepthImage(path, 0.1);
  } else if (g_target == "mask_png") {
    LoadMask(WriteInput(bytes, "mask.png"));
  } else if (g_target == "coco_results") {  // bbox and segm results (check, coco)
    LoadCocoResults(WriteInput(bytes, "m_synth-test.json"), {1, 2, 3, 4, 5, 6}, CocoAnnType::kAny);
  } else if (g_target == "coco_gt") {  // scene_gt_coco.json
    LoadCocoGt(WriteInput(bytes, "scene_gt_coco.json"));
  } else if (g_target == "rgb_image") {  // PNG, JPEG or TIFF (the runners, the overlays)
    LoadRgbImage(WriteInput(bytes, "rgb.png"));
  } else {
    std::fprintf(stderr, "fuzz_readers: unknown BOPEVAL_FUZZ_TARGET '%s'\n", g_target.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* t = std::getenv("BOPEVAL_FUZZ_TARGET");
  if (!t) {
    std::fprintf(stderr, "fuzz_readers: set BOPEVAL_FUZZ_TARGET\n");
    std::abort();
  }
  g_target = t;
  g_dir = bopeval::fuzz_support::PrivateDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    Read(bytes);
  } catch (const bopeval::InputError&) {
    // The promised outcome for bad input.
  }
  // Anything else propagates: std::terminate, reported by libFuzzer as a crash.
  return 0;
}

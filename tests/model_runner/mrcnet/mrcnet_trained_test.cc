// The trained regression fixture (tests/data/mrcnet_trained_fixture: a small MRC-Net trained by
// `bopeval ablate examples/ablation_synth/config.json`, see its SOURCES.md) through the
// `bopeval` binary on the held-out synthetic test set of `bopeval synth` (seed 1; the model
// was trained on train_pbr images of seed 11):
//  * its AR is what was measured when the fixture was made, far above the random-weight synth
//    fixture's on the same set;
//  * `bopeval compare` passes against itself and fails when the crop preprocessing is broken
//    (the principal point transposed in scene_camera.json: cx and cy swapped), so a CI gate on
//    a model change measures something.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
const fs::path kTrained = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_trained_fixture";
const fs::path kRandom = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_synth_fixture/split";
// BOP'19 AR on `bopeval synth` (seed 1) with TTA, measured when the fixtures were made.
constexpr double kTrainedAr = 0.047354;
constexpr double kRandomAr = 0.018783;

int Bopeval(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(BOPEVAL_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  size_t n;
  std::string text;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) text.append(buf.data(), n);
  const int status = pclose(p);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double Ar(const fs::path& eval_dir) {
  return LoadJsonFile(eval_dir / "scores_bop19.json")["bop19_average_recall"].get<double>();
}

TEST(MrcNetTrained, ArAboveChanceAndBrokenPreprocessingFailsTheGate) {
  const test_support::TempDir tmp_dir("mrcnet_trained");
  const fs::path& tmp = tmp_dir.path();
  std::string log;
  ASSERT_EQ(Bopeval(fmt::format("synth --out {} --quiet", tmp.string()), &log), 0) << log;
  const fs::path dets = tmp / "detections/synth_synth-test.json";
  auto run = [&](const fs::path& model, const fs::path& datasets, const std::string& method) {
    const fs::path csv = tmp / "results" / (method + "_synth-test.csv");
    EXPECT_EQ(Bopeval(fmt::format("run --runner mrcnet --datasets-path {} --dataset synth "
                                  "--detections {} --model {} --out {} --quiet",
                                  datasets.string(), dets.string(), model.string(), csv.string()),
                      &log),
              0)
        << log;
    // Scored against the true dataset whatever the run was given.
    EXPECT_EQ(Bopeval(fmt::format("eval --datasets-path {} --results {} --out {} --quiet",
                                  tmp.string(), csv.string(), (tmp / "eval").string()),
                      &log),
              0)
        << log;
    return tmp / "eval" / (method + "_synth-test");
  };

  const fs::path good = run(kTrained, tmp, "trained");
  const fs::path random = run(kRandom, tmp, "random");
  // Measured when the fixture was made (tests/data/mrcnet_trained_fixture/SOURCES.md); the
  // poses are deterministic, the tolerance allows for OpenCV builds that round differently.
  EXPECT_NEAR(Ar(good), kTrainedAr, 0.005);
  EXPECT_NEAR(Ar(random), kRandomAr, 0.005);
  EXPECT_GT(Ar(good), 2.0 * Ar(random));

  // The same model, the camera's principal point transposed (a crop-preprocessing bug).
  const fs::path broken = tmp / "broken";
  fs::create_directories(broken);
  fs::copy(tmp / "synth", broken / "synth", fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(broken / "synth" / "test")) {
    if (e.path().filename() != "scene_camera.json") continue;
    Json cams = LoadJsonFile(e.path());
    for (auto it = cams.begin(); it != cams.end(); ++it) {
      Json& K = (*it)["cam_K"];
      std::swap(K[2], K[5]);
    }
    WriteFileAtomic(e.path(), cams.dump());
  }
  const fs::path bad = run(kTrained, broken, "broken");
  EXPECT_LT(Ar(bad), Ar(good) - 0.02);
  EXPECT_EQ(Bopeval(fmt::format("compare {} {}", good.string(), good.string()), &log), 0) << log;
  EXPECT_EQ(Bopeval(fmt::format("compare {} {}", good.string(), bad.string()), &log), 1) << log;
}

}  // namespace
}  // namespace bopeval

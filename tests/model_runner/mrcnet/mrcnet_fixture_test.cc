// The MRC-Net runner (OpenCV dnn + Embree) against PyTorch outputs of the same reduced-width
// networks (tests/data/mrcnet_fixture, made by model_runner/mrcnet/export/export_mrcnet.py
// --fixture).
#include <gtest/gtest.h>

#include <fstream>

#include "core/input_error.h"
#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "model_runner/mrcnet/mrcnet_runner.h"
#include "tests/model_runner/mrcnet/mrcnet_fixture_check.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using namespace fixture_check;
class MrcNetFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(MrcNetFixture, MatchesPyTorch) {
  const std::string layout = GetParam();
  const Fixture fx;
  for (bool tta : {true, false}) {
    MrcNetRunner runner;
    const fs::path dir = kFixture / layout;
    const MrcNetModelInfo info = LoadMrcNetModelInfo(dir);
    if (!info.HasBatch(tta ? 4 : 1)) continue;
    runner.Load(dir, kFixture / "datasets/lmo", MrcNetOptions{tta, std::nullopt, 0});
    int checked = 0;
    for (const Json& c : fx.expected["cases"]) {
      if (c["tta"].get<bool>() != tta) continue;
      if (!info.decoder_index.count(c["obj_id"].get<int>())) continue;
      CheckCase(runner, fx, c,
                layout + " det " + std::to_string(c["det_index"].get<int>()) + " tta " +
                    (tta ? "on" : "off"));
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, MrcNetFixture, ::testing::Values("split", "monolithic"));

// ---- bad input

// A copy of the split model that a test may corrupt, removed when it goes.
test_support::TempDir CopyModel(const std::string& name) {
  test_support::TempDir dst("mrcnet_" + name);
  fs::copy(kFixture / "split", dst.path(), fs::copy_options::recursive);
  return dst;
}

using test_support::ReplaceInFile;

TEST(MrcNetBadInput, ModelJsonKDoesNotMatchNetwork) {
  const test_support::TempDir tmp = CopyModel("badk");
  const fs::path& dir = tmp.path();
  ReplaceInFile(dir / "model.json", "\"num_rotation_bins\": 576", "\"num_rotation_bins\": 1944");
  const Fixture fx;
  MrcNetRunner runner;
  runner.Load(dir, kFixture / "datasets/lmo", MrcNetOptions{false, std::nullopt, 0});
  try {
    runner.RunDetection(fx.image, fx.K, fx.dets[0]);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "model.json").string());
    EXPECT_EQ(e.field(), "num_rotation_bins");
    EXPECT_NE(std::string(e.what()).find("576"), std::string::npos) << e.what();
  }
  // Not a grid size at all.
  ReplaceInFile(dir / "model.json", "1944", "1000");
  try {
    runner.Load(dir, kFixture / "datasets/lmo", MrcNetOptions{false, std::nullopt, 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "num_rotation_bins");
  }
}

RunnerConfig FixtureConfig(const fs::path& model, bool tta) {
  RunnerConfig c;
  c.datasets_path = kFixture / "datasets";
  c.dataset = "lmo";
  c.dataset_dir = kFixture / "datasets/lmo";
  c.dataset_obj_ids = {1, 5, 6, 8, 9, 10, 11, 12};
  c.model = model;
  c.tta = tta;
  c.detections_file = kFixture / "detections.json";
  c.detections = LoadDetections(c.detections_file);
  return c;
}

TEST(MrcNetBadInput, DetectionForObjectWithoutDecoder) {
  RunnerConfig c = FixtureConfig(kFixture / "split", false);
  c.detections[1].obj_id = 6;  // an LM-O object the model was not exported for
  MrcNetRunner runner;
  try {
    runner.Configure(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), c.detections_file.string());
    EXPECT_EQ(e.field(), "[1].category_id");
    EXPECT_NE(std::string(e.what()).find("object 6"), std::string::npos) << e.what();
  }
}

TEST(MrcNetBadInput, MissingImage) {
  MrcNetRunner runner;
  runner.Configure(FixtureConfig(kFixture / "split", false));
  ImageRequest req;
  req.scene_id = 2;
  req.im_id = 4;
  req.image_path = kFixture / "datasets/lmo/test/000002/rgb/000004.png";
  req.detections = LoadDetections(kFixture / "detections.json");
  try {
    runner.Run(req);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), req.image_path.string());
  }
}

TEST(MrcNetBadInput, OnnxFileThatIsNotANetwork) {
  const test_support::TempDir tmp = CopyModel("garbage");
  const fs::path& dir = tmp.path();
  WriteFileAtomic(dir / "heads1_b1.onnx", "this is not an ONNX model\n");
  MrcNetRunner runner;
  try {
    runner.Configure(FixtureConfig(dir, false));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "heads1_b1.onnx").string());
    EXPECT_NE(std::string(e.what()).find("ONNX"), std::string::npos) << e.what();
  }
  fs::remove(dir / "heads1_b1.onnx");
  try {
    MrcNetRunner r2;
    r2.Configure(FixtureConfig(dir, false));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "heads1_b1.onnx").string());
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST(MrcNetBadInput, TtaNeedsBatchFour) {
  const test_support::TempDir tmp = CopyModel("nob4");
  const fs::path& dir = tmp.path();
  ReplaceInFile(dir / "model.json", "\"batch_sizes\": [\n  1,\n  4\n ]", "\"batch_sizes\": [1]");
  MrcNetRunner runner;
  try {
    runner.Load(dir, kFixture / "datasets/lmo", MrcNetOptions{true, std::nullopt, 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "batch_sizes");
  }
}

}  // namespace
}  // namespace bopeval

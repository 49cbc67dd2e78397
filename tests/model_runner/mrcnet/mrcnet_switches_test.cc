// The mrcnet runner's ablation switches (issue #13): stage=1 (classification only) against
// the classified poses the PyTorch fixture recorded (tests/data/mrcnet_fixture/expected.json),
// persp_correction=off (zero fov and fov2), and the option checks.
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "model_runner/mrcnet/mrcnet_runner.h"
#include "model_runner/mrcnet/rotation6d.h"
#include "tests/model_runner/mrcnet/mrcnet_fixture_check.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using namespace fixture_check;

const fs::path kDataset = kFixture / "datasets/lmo";

MrcNetOptions Options(bool tta, int stage = 2, std::optional<bool> persp = std::nullopt) {
  MrcNetOptions o;
  o.tta = tta;
  o.stage = stage;
  o.persp_correction = persp;
  return o;
}

// The stage-1 output expected for a case of expected.json: per crop the recorded classified
// pose (R0, t0, rotated camera) with Rz undone; R from the crop with the largest recorded raw
// rotation logit, t from the crop with the largest raw depth logit (first on ties).
struct Stage1Expected {
  int rot_crop = 0, trans_crop = 0;
  std::vector<Pose> crops;
  Pose pose;
};

Stage1Expected ExpectedStage1(const Json& c) {
  Stage1Expected e;
  const Json& crops = c["crops"];
  for (size_t k = 0; k < crops.size(); ++k) {
    const Json& cr = crops[k];
    e.crops.push_back(
        UndoInplaneRotation(InplaneRotation(cr["k"].get<int>()), {Mat3(cr["R0"]), Vec3(cr["t0"])}));
    if (cr["rot_max"].get<double>() > crops[e.rot_crop]["rot_max"].get<double>())
      e.rot_crop = static_cast<int>(k);
    if (cr["z_max"].get<double>() > crops[e.trans_crop]["z_max"].get<double>())
      e.trans_crop = static_cast<int>(k);
  }
  e.pose = {e.crops[e.rot_crop].R, e.crops[e.trans_crop].t};
  return e;
}

// Tolerances of CheckCase for the classified pose R0, t0 (mrcnet_fixture_check.h).
constexpr double kTolR = 1e-12, kTolT = 1e-9;

void ExpectStage1(const MrcNetDetectionResult& r, const Json& c) {
  const Stage1Expected e = ExpectedStage1(c);
  ASSERT_EQ(r.crops.size(), e.crops.size());
  for (size_t k = 0; k < e.crops.size(); ++k) {
    SCOPED_TRACE("crop " + std::to_string(k));
    const MrcNetCropTrace& t = r.crops[k];
    EXPECT_EQ(t.rot_bin, c["crops"][k]["rot_argmax"].get<int>());
    EXPECT_EQ(t.z_bin, c["crops"][k]["z_argmax"].get<int>());
    EXPECT_EQ(t.xy_cell, c["crops"][k]["xy_argmax"].get<int>());
    EXPECT_LT((t.cam_from_model.R - e.crops[k].R).cwiseAbs().maxCoeff(), kTolR);
    EXPECT_LT((t.cam_from_model.t - e.crops[k].t).cwiseAbs().maxCoeff(), kTolT);
    // No render, no stage 2.
    EXPECT_EQ(t.render_pixels, 0);
    EXPECT_EQ(t.render_sum, 0.0);
    EXPECT_EQ(t.fov2.cwiseAbs().maxCoeff(), 0.0);
    for (double v : t.rot6d) EXPECT_EQ(v, 0.0);
  }
  // The recorded TTA choice (the same crops give R and t on this fixture).
  EXPECT_EQ(e.rot_crop, c["k_rot"].get<int>());
  EXPECT_EQ(e.trans_crop, c["k_trans"].get<int>());
  EXPECT_EQ(r.rot_crop, e.rot_crop);
  EXPECT_EQ(r.trans_crop, e.trans_crop);
  EXPECT_LT((r.cam_from_model.R - e.pose.R).cwiseAbs().maxCoeff(), kTolR);
  EXPECT_LT((r.cam_from_model.t - e.pose.t).cwiseAbs().maxCoeff(), kTolT);
}

class MrcNetStage1 : public ::testing::TestWithParam<std::string> {};

TEST_P(MrcNetStage1, EqualsRecordedClassifiedPoses) {
  const Fixture fx;
  for (bool tta : {true, false}) {
    SCOPED_TRACE(tta ? "tta on" : "tta off");
    const fs::path dir = kFixture / GetParam();
    if (!LoadMrcNetModelInfo(dir).HasBatch(tta ? 4 : 1)) continue;  // monolithic: batch 4 only
    MrcNetRunner runner;
    runner.Load(dir, kDataset, Options(tta, 1));
    int checked = 0;
    for (const Json& c : fx.expected["cases"]) {
      if (c["tta"].get<bool>() != tta) continue;
      if (!runner.model_info().decoder_index.count(c["obj_id"].get<int>())) continue;
      SCOPED_TRACE("det " + std::to_string(c["det_index"].get<int>()));
      ExpectStage1(runner.RunDetection(fx.image, fx.K, fx.dets[c["det_index"].get<int>()]), c);
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, MrcNetStage1, ::testing::Values("split", "monolithic"));

RunnerConfig SwitchesConfig(const fs::path& model, bool tta,
                            std::map<std::string, std::string> options = {}) {
  RunnerConfig c;
  c.datasets_path = kFixture / "datasets";
  c.dataset = "lmo";
  c.dataset_dir = kDataset;
  c.dataset_obj_ids = {1, 5, 6, 8, 9, 10, 11, 12};
  c.model = model;
  c.tta = tta;
  c.options = std::move(options);
  c.detections_file = kFixture / "detections.json";
  c.detections = LoadDetections(c.detections_file);
  return c;
}

ImageRequest FixtureRequest() {
  ImageRequest req;
  req.scene_id = 2;
  req.im_id = 3;
  req.K = Mat3(LoadJsonFile(kFixture / "expected.json")["K"]);
  req.image_path = kDataset / "test/000002/rgb/000003.png";
  req.detections = LoadDetections(kFixture / "detections.json");
  return req;
}

TEST(MrcNetStage1Run, RunsWithoutStage2Graphs) {
  // --option stage=1 through Configure/Run on a model folder without the stage-2 graph.
  const test_support::TempDir tmp("mrcnet_stage1");
  fs::copy(kFixture / "split", tmp.path(), fs::copy_options::recursive);
  for (const char* f : {"stage2_b1.onnx", "stage2_b4.onnx"}) fs::remove(tmp / f);
  const Fixture fx;
  for (bool tta : {true, false}) {
    SCOPED_TRACE(tta ? "tta on" : "tta off");
    MrcNetRunner runner;
    runner.Configure(SwitchesConfig(tmp.path(), tta, {{"stage", "1"}}));
    const ImageResult r = runner.Run(FixtureRequest());
    ASSERT_EQ(r.estimates.size(), fx.dets.size());
    int checked = 0;
    for (const Json& c : fx.expected["cases"]) {
      if (c["tta"].get<bool>() != tta) continue;
      const Stage1Expected e = ExpectedStage1(c);
      const Estimate& est = r.estimates[c["det_index"].get<int>()];
      EXPECT_LT((est.cam_from_model.R - e.pose.R).cwiseAbs().maxCoeff(), kTolR);
      EXPECT_LT((est.cam_from_model.t - e.pose.t).cwiseAbs().maxCoeff(), kTolT);
      ++checked;
    }
    EXPECT_EQ(checked, 2);
    // Stage 2 does need the graph.
    MrcNetRunner full;
    EXPECT_THROW(full.Configure(SwitchesConfig(tmp.path(), tta)), InputError);
  }
}

// ---- persp_correction

TEST(MrcNetPerspCorrection, OffFeedsZeroFovAndFov2) {
  const Fixture fx;
  const fs::path dir = kFixture / "split";
  for (bool tta : {true, false}) {
    SCOPED_TRACE(tta ? "tta on" : "tta off");
    MrcNetRunner on, off;
    on.Load(dir, kDataset, Options(tta));
    off.Load(dir, kDataset, Options(tta, 2, false));
    const Detection& det = fx.dets[0];
    const MrcNetDetectionResult a = on.RunDetection(fx.image, fx.K, det, true);
    const MrcNetDetectionResult b = off.RunDetection(fx.image, fx.K, det, true);
    ASSERT_EQ(a.crops.size(), b.crops.size());
    double max_logit_diff = 0;
    for (size_t k = 0; k < a.crops.size(); ++k) {
      SCOPED_TRACE("crop " + std::to_string(k));
      EXPECT_EQ(b.crops[k].fov.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(b.crops[k].fov2.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_GT(a.crops[k].fov.norm(), 0.1);  // s / fx = 0.189 on this detection
      EXPECT_GT(a.crops[k].fov2.norm(), 0.1);
      // Same crops (images, box maps), different heads input.
      for (int ch = 0; ch < 4; ++ch)
        EXPECT_EQ(a.crops[k].input_sums[ch], b.crops[k].input_sums[ch]);
      for (size_t i = 0; i < a.crops[k].rot_logits.size(); ++i)
        max_logit_diff = std::max(
            max_logit_diff, double(std::abs(a.crops[k].rot_logits[i] - b.crops[k].rot_logits[i])));
    }
    EXPECT_GT(max_logit_diff, 1e-4);
    EXPECT_GT((a.cam_from_model.t - b.cam_from_model.t).norm(), 1e-6);
    // Stage 1 with persp_correction off: zero fov too.
    MrcNetRunner s1;
    s1.Load(dir, kDataset, Options(tta, 1, false));
    for (const MrcNetCropTrace& t : s1.RunDetection(fx.image, fx.K, det).crops)
      EXPECT_EQ(t.fov.cwiseAbs().maxCoeff(), 0.0);
  }
}

using test_support::ReplaceInFile;

TEST(MrcNetPerspCorrection, ModelJsonDefaultAndOptionOverride) {
  const test_support::TempDir tmp("mrcnet_persp");
  fs::copy(kFixture / "split", tmp.path(), fs::copy_options::recursive);
  const fs::path json = tmp / "model.json";
  EXPECT_TRUE(LoadMrcNetModelInfo(kFixture / "split").persp_correction);  // absent: true
  ReplaceInFile(json, "\"fov_mode\"", "\"persp_correction\": false, \"fov_mode\"");
  EXPECT_FALSE(LoadMrcNetModelInfo(tmp.path()).persp_correction);
  const Fixture fx;
  {
    MrcNetRunner r;  // model.json says off
    r.Configure(SwitchesConfig(tmp.path(), false));
    EXPECT_EQ(r.RunDetection(fx.image, fx.K, fx.dets[0]).crops[0].fov.cwiseAbs().maxCoeff(), 0.0);
  }
  {
    MrcNetRunner r;  // the option wins
    r.Configure(SwitchesConfig(tmp.path(), false, {{"persp_correction", "on"}}));
    EXPECT_GT(r.RunDetection(fx.image, fx.K, fx.dets[0]).crops[0].fov.norm(), 0.1);
  }
  ReplaceInFile(json, "\"persp_correction\": false", "\"persp_correction\": \"no\"");
  try {
    LoadMrcNetModelInfo(tmp.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), json.string());
    EXPECT_EQ(e.field(), "persp_correction");
    EXPECT_NE(std::string(e.what()).find("expected true or false"), std::string::npos) << e.what();
  }
}

// ---- option checks

void ExpectBadOption(const std::map<std::string, std::string>& options, const std::string& what) {
  SCOPED_TRACE(what);
  RunnerConfig c = SwitchesConfig(kFixture / "split", false, options);
  try {
    MrcNetRunner runner;
    runner.Configure(c);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), what);
  }
}

TEST(MrcNetOptionsTest, UnknownKeysAndBadValuesRejected) {
  ExpectBadOption({{"foo", "1"}},
                  "runner mrcnet: unknown option 'foo' (known: backend, fov_mode, "
                  "persp_correction, stage)");
  ExpectBadOption({{"stage", "1"}, {"tta", "off"}},
                  "runner mrcnet: unknown option 'tta' (known: backend, fov_mode, "
                  "persp_correction, stage)");
  ExpectBadOption({{"stage", "3"}}, "runner mrcnet: stage must be 1 or 2, got '3'");
  ExpectBadOption({{"stage", "one"}}, "runner mrcnet: stage must be 1 or 2, got 'one'");
  ExpectBadOption({{"persp_correction", "maybe"}},
                  "runner mrcnet: persp_correction must be on or off, got 'maybe'");
  ExpectBadOption({{"fov_mode", "pp"}},
                  "runner mrcnet: fov_mode must be official or training, got 'pp'");
  ExpectBadOption({{"backend", "cuda"}},
                  "runner mrcnet: backend must be opencv or torch, got 'cuda'");
  // Options are checked before the model folder is needed.
  RunnerConfig no_model = SwitchesConfig("", false, {{"foo", "1"}});
  MrcNetRunner runner;
  EXPECT_THROW(runner.Configure(no_model), std::invalid_argument);
  MrcNetRunner r2;
  EXPECT_THROW(r2.Load(kFixture / "split", kDataset, Options(false, 0)), std::invalid_argument);
}

TEST(MrcNetOptionsTest, ParsesValues) {
  const MrcNetOptions d = ParseMrcNetOptions(SwitchesConfig("", true));
  EXPECT_EQ(d.stage, 2);
  EXPECT_FALSE(d.persp_correction.has_value());
  EXPECT_TRUE(d.tta);
  const MrcNetOptions o = ParseMrcNetOptions(SwitchesConfig(
      "", false, {{"stage", "1"}, {"persp_correction", "off"}, {"fov_mode", "training"}}));
  EXPECT_EQ(o.stage, 1);
  EXPECT_EQ(o.persp_correction, std::optional<bool>(false));
  EXPECT_EQ(o.fov_mode, std::optional<FovMode>(FovMode::kTraining));
  EXPECT_FALSE(o.tta);
  // Ablation configs write JSON booleans as true / false.
  EXPECT_EQ(ParseMrcNetOptions(SwitchesConfig("", false, {{"persp_correction", "true"}}))
                .persp_correction,
            std::optional<bool>(true));
  EXPECT_EQ(ParseMrcNetOptions(SwitchesConfig("", false, {{"persp_correction", "false"}}))
                .persp_correction,
            std::optional<bool>(false));
}

}  // namespace
}  // namespace bopeval

// The MRC-Net runner's libtorch backend (backend=torch) against the PyTorch outputs of the
// committed fixture (tests/data/mrcnet_fixture/expected.json, the same tolerances as
// mrcnet_fixture_test.cc). The TorchScript traces of the fixture network are in
// tests/data/mrcnet_fixture_torchscript (export_mrcnet.py --fixture-torchscript). Built only
// with -DBOPEVAL_WITH_TORCH=ON and libtorch found.
#include <gtest/gtest.h>

#include <fstream>

#include "core/input_error.h"
#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "model_runner/mrcnet/mrcnet_runner.h"
#include "tests/model_runner/mrcnet/mrcnet_fixture_check.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using namespace fixture_check;
const fs::path kTorchDir = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_fixture_torchscript";

TEST(TorchBackend, MatchesPyTorch) {
  ASSERT_TRUE(MrcNetTorchBackendAvailable());
  const Fixture fx;
  const MrcNetModelInfo info = LoadMrcNetModelInfo(kTorchDir);
  ASSERT_FALSE(info.torchscript_files.empty());
  for (bool tta : {true, false}) {
    MrcNetRunner runner;
    MrcNetOptions o{tta, std::nullopt, 0};
    o.backend = MrcNetBackend::kTorch;
    runner.Load(kTorchDir, kFixture / "datasets/lmo", o);
    int checked = 0;
    for (const Json& c : fx.expected["cases"]) {
      if (c["tta"].get<bool>() != tta) continue;
      if (!info.decoder_index.count(c["obj_id"].get<int>())) continue;
      // libtorch's float32 kernels: the earlier, looser gates (not re-measured on this
      // machine, which has no libtorch build).
      FixtureTolerances tol;
      tol.logit = 1e-4;
      tol.R = 1e-4;
      tol.t_mm = 1e-3;
      CheckCase(
          runner, fx, c,
          "torch det " + std::to_string(c["det_index"].get<int>()) + " tta " + (tta ? "on" : "off"),
          tol);
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

TEST(TorchBackend, MissingTracesNameTheKey) {
  // The OpenCV-only fixture folder has no "torchscript" list.
  MrcNetOptions o{true, std::nullopt, 0};
  o.backend = MrcNetBackend::kTorch;
  MrcNetRunner runner;
  try {
    runner.Load(kFixture / "split", kFixture / "datasets/lmo", o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("torchscript"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bopeval

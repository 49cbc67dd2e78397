// `bopeval run` (cli/run_command.cc), in-process through BopevalMain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kMrcnetFixture;

TEST(RunCommand, MrcNetWritesBopCsv) {
  const test_support::TempDir tmp("runcmd");
  const fs::path out = tmp / "mrcnet_lmo-test.csv";
  ASSERT_EQ(BopevalMain({"run", "--runner", "mrcnet", "--datasets-path",
                         (kMrcnetFixture / "datasets").string(), "--dataset", "lmo", "--detections",
                         (kMrcnetFixture / "detections.json").string(), "--model",
                         (kMrcnetFixture / "split").string(), "--tta", "off", "--out", out.string(),
                         "--quiet"}),
            0);
  const auto ests = LoadResultsCsv(out);
  ASSERT_EQ(ests.size(), 2u);
  EXPECT_TRUE(CheckTimings(ests, out.string()).available);
  const Json expected = LoadJsonFile(kMrcnetFixture / "expected.json");
  double max_dt = 0.0;
  for (const Json& c : expected["cases"]) {
    if (c["tta"].get<bool>()) continue;
    const Estimate& e = ests[c["det_index"].get<int>()];
    // The CSV holds shortest round-trip doubles: the runner's own error (TTA off), measured
    // max 6.98e-6 mm.
    for (int i = 0; i < 3; ++i) {
      max_dt = std::max(max_dt, std::abs(e.cam_from_model.t[i] - c["t"][i].get<double>()));
      EXPECT_NEAR(e.cam_from_model.t[i], c["t"][i].get<double>(), 1.3e-5);
    }
  }
  std::printf("bopeval run vs PyTorch: max |dt| %.3g mm\n", max_dt);
}

TEST(RunCommand, BadInputExitsTwo) {
  const std::string ds = (kMrcnetFixture / "datasets").string();
  const std::string det = (kMrcnetFixture / "detections.json").string();
  EXPECT_EQ(BopevalMain({"run", "--runner", "nope", "--datasets-path", ds, "--dataset", "lmo",
                         "--detections", det, "--quiet"}),
            2);
  EXPECT_EQ(BopevalMain({"run", "--runner", "mrcnet", "--datasets-path", ds, "--dataset", "lmo",
                         "--detections", det, "--model", "/nonexistent", "--quiet"}),
            2);
  EXPECT_EQ(BopevalMain({"run", "--runner", "mrcnet", "--datasets-path", ds, "--dataset", "lmo",
                         "--detections", det, "--tta", "maybe"}),
            2);
  EXPECT_EQ(BopevalMain({"run", "--runner", "csv", "--datasets-path", ds, "--dataset", "lmo",
                         "--detections", det, "--option", "novalue", "--model", det, "--quiet"}),
            2);
}

TEST(RunCommand, EvalOptionsAreCheckedBeforeTheRunnerWritesTheCsv) {
  const test_support::TempDir tmp("runcmd_eval");
  const std::string ds = (kMrcnetFixture / "datasets").string();
  const std::string det = (kMrcnetFixture / "detections.json").string();
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--errors", "vsd,bogus", "--out",
                                 (tmp / "out/m_lmo-test.csv").string()},
        {"--out", (tmp / "out/results.csv").string()}}) {  // no METHOD_DATASET-SPLIT name
    std::vector<std::string> args = {"run",
                                     "--runner",
                                     "mrcnet",
                                     "--datasets-path",
                                     ds,
                                     "--dataset",
                                     "lmo",
                                     "--detections",
                                     det,
                                     "--model",
                                     (kMrcnetFixture / "split").string(),
                                     "--eval",
                                     "--eval-out",
                                     (tmp / "eval").string(),
                                     "--quiet"};
    args.insert(args.end(), bad.begin(), bad.end());
    testing::internal::CaptureStderr();
    EXPECT_EQ(BopevalMain(args), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find(bad[0] == "--errors" ? "unknown error type 'bogus'" : "results.csv"),
              std::string::npos)
        << err;
    EXPECT_FALSE(fs::exists(tmp / "out")) << err;
    EXPECT_FALSE(fs::exists(tmp / "eval")) << err;
  }
}

}  // namespace
}  // namespace bopeval

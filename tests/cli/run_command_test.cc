// `bopeval run` glue (cli/run_command.cc) on a CLI11 app of its own.
#include "cli/run_command.h"

#include <gtest/gtest.h>

#include "dataset/json_io.h"
#include "dataset/results_csv.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
const fs::path kFixture = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_fixture";

int RunCli(std::vector<std::string> argv) {
  CLI::App app;
  RunCommandArgs args;
  CLI::App* run = AddRunCommand(&app, &args);
  argv.insert(argv.begin(), "bopeval");
  std::vector<const char*> c;
  for (const auto& s : argv) c.push_back(s.c_str());
  try {
    app.parse(static_cast<int>(c.size()), c.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  EXPECT_TRUE(*run);
  return RunRunCommand(args);
}

TEST(RunCommand, MrcNetWritesBopCsv) {
  const fs::path out = fs::temp_directory_path() / "bopeval_runcmd" / "mrcnet_lmo-test.csv";
  fs::remove(out);
  ASSERT_EQ(
      RunCli({"run", "--runner", "mrcnet", "--datasets-path", (kFixture / "datasets").string(),
              "--dataset", "lmo", "--detections", (kFixture / "detections.json").string(),
              "--model", (kFixture / "split").string(), "--tta", "off", "--out", out.string(),
              "--quiet"}),
      0);
  const auto ests = LoadResultsCsv(out);
  ASSERT_EQ(ests.size(), 2u);
  EXPECT_TRUE(CheckTimings(ests, out.string()).available);
  const Json expected = LoadJsonFile(kFixture / "expected.json");
  for (const Json& c : expected["cases"]) {
    if (c["tta"].get<bool>()) continue;
    const Estimate& e = ests[c["det_index"].get<int>()];
    // The CSV holds shortest round-trip doubles: same tolerances as the runner test.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.cam_from_model.t[i], c["t"][i].get<double>(), 1e-3);
  }
}

TEST(RunCommand, BadInputExitsTwo) {
  const std::string ds = (kFixture / "datasets").string();
  const std::string det = (kFixture / "detections.json").string();
  EXPECT_EQ(RunCli({"run", "--runner", "nope", "--datasets-path", ds, "--dataset", "lmo",
                    "--detections", det, "--quiet"}),
            2);
  EXPECT_EQ(RunCli({"run", "--runner", "mrcnet", "--datasets-path", ds, "--dataset", "lmo",
                    "--detections", det, "--model", "/nonexistent", "--quiet"}),
            2);
  EXPECT_EQ(RunCli({"run", "--runner", "mrcnet", "--datasets-path", ds, "--dataset", "lmo",
                    "--detections", det, "--tta", "maybe"}),
            2);
  EXPECT_EQ(RunCli({"run", "--runner", "csv", "--datasets-path", ds, "--dataset", "lmo",
                    "--detections", det, "--option", "novalue", "--model", det, "--quiet"}),
            2);
}

}  // namespace
}  // namespace bopeval

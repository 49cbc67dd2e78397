// `bopeval synth --layout`, `eval`, `gt-info` on the multi-sensor layouts, through the binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

test_support::CommandResult RunBin(const std::string& args) {
  return test_support::RunCommand(std::string(BOPEVAL_BINARY) + " " + args);
}

TEST(MultiSensorCli, UnsupportedErrorTypeIsOneLineAndWritesNothing) {
  const TempDir d("ms_cli_vsd");
  ASSERT_EQ(
      RunBin("synth --quiet --layout hot3d --scenes 2 --images 1 --out " + d.path().string()).code,
      0);
  const std::string csv = (d / "results/synth_hot3d-test.csv").string();
  const auto r = RunBin("eval --quiet --datasets-path " + d.path().string() + " --results " + csv +
                        " --out " + (d / "eval").string());  // default errors: vsd,mssd,mspd
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "bopeval: error: dataset 'hot3d': error type 'vsd' is not supported (bop_toolkit's "
            "table lists ad, add, adi, mssd, mspd for it)\n");
  EXPECT_FALSE(fs::exists(d / "eval"));
  const auto ok = RunBin("eval --quiet --errors mssd,mspd --datasets-path " + d.path().string() +
                         " --results " + csv + " --out " + (d / "eval").string());
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(d / "eval/synth_hot3d-test/error=mspd_ntop=-1/errors_003365.json"));
  // gt-info needs depth images, which HOT3D's sensors do not have.
  const auto gi = RunBin("gt-info --quiet --datasets-path " + d.path().string() +
                         " --dataset hot3d --out " + (d / "gi").string());
  EXPECT_EQ(gi.code, 2);
  EXPECT_NE(gi.err.find("dataset 'hot3d': gt-info needs depth images"), std::string::npos)
      << gi.err;
}

// gt-info writes the per-sensor files (scene_gt_info_{sensor}.json, mask_visib_{sensor}/) and
// reproduces the GT info that synth computed (the same renderer and depth images).
TEST(MultiSensorCli, GtInfoWritesTheSensorsFiles) {
  const TempDir d("ms_cli_gtinfo");
  for (const char* layout : {"ipd", "itoddmv"}) {
    SCOPED_TRACE(layout);
    ASSERT_EQ(RunBin(std::string("synth --quiet --layout ") + layout +
                     " --scenes 1 --images 1 --out " + d.path().string())
                  .code,
              0);
    const auto r =
        RunBin(std::string("gt-info --quiet --datasets-path ") + d.path().string() + " --dataset " +
               layout + " --im-width 640 --im-height 480 --out " + (d / "gi").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string scene = std::string(layout) == "ipd" ? "000000" : "000001";
    const std::string sensor = std::string(layout) == "ipd" ? "photoneo" : "3dlong";
    const fs::path made = d / "gi" / layout / "test" / scene;
    EXPECT_EQ(ReadFileText(made / ("scene_gt_info_" + sensor + ".json")),
              ReadFileText(d / layout / "test" / scene / ("scene_gt_info_" + sensor + ".json")));
    EXPECT_TRUE(fs::exists(made / ("mask_visib_" + sensor) / "000000_000000.png"));
    EXPECT_TRUE(fs::exists(made / ("mask_" + sensor) / "000000_000000.png"));
    EXPECT_FALSE(fs::exists(made / "scene_gt_info.json"));
  }
}

TEST(MultiSensorCli, SynthLayoutChecksItsArguments) {
  const TempDir d("ms_cli_args");
  auto r = RunBin("synth --quiet --layout lmo --out " + d.path().string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: --layout: 'lmo' is not one of hot3d, ipd, xyzibd, itoddmv\n");
  r = RunBin("synth --quiet --layout itoddmv --scenes 2 --out " + d.path().string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("at most 1 scenes"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bopeval

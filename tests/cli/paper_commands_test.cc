// The `bop24` and `paper` subcommands (cli/paper_commands.cc), parsed and run in-process
// through BopevalMain (cli/command.h) as cli/main.cc does.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kGoldenDev;
using test_support::kTestData;
using test_support::kYcbvSlice;
using test_support::kYcbvSliceCsv;

using test_support::TempDir;

// Parses and runs argv as the bopeval binary does, in-process.

TEST(PaperCommands, UnknownSubcommandIsAUsageError) { EXPECT_EQ(BopevalMain({"other"}), 2); }

TEST(PaperCommands, Bop24FromCsvAndFromErrorTree) {
  const TempDir tmp("cli_bop24");
  const fs::path& dir = tmp.path();
  const std::string csv = kGoldenDev / "results/synth_icmi-test.csv";
  EXPECT_EQ(BopevalMain({"bop24", "--datasets-path", kGoldenDev, "--results", csv, "--out",
                         dir / "eval", "--targets-filename", "test_targets_bop19.json", "-q"}),
            0);
  const fs::path rd = dir / "eval/synth_icmi-test";
  ASSERT_TRUE(fs::exists(rd / "scores_bop24.json"));
  const Json j = LoadJsonFile(rd / "scores_bop24.json");
  for (const char* k : {"bop24_mAP", "bop24_mAP_mspd", "bop24_mAP_mssd", "bop24_mAP_mssd_mm",
                        "bop25_mAP", "bop25_mAP_mm", "bop24_average_time_per_image"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(fs::exists(rd / "mAP_mssd.csv"));
  // The error tree again, with the CSV for the times: the same scores.
  EXPECT_EQ(BopevalMain({"bop24", "--datasets-path", kGoldenDev, "--result-dir", rd, "--results",
                         csv, "--scores-dir", dir / "again", "--targets-filename",
                         "test_targets_bop19.json", "-q"}),
            0);
  EXPECT_EQ(LoadJsonFile(dir / "again/scores_bop24.json"), j);
  // Neither --results nor --result-dir.
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain({"bop24", "--datasets-path", kGoldenDev, "-q"}), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("--results"), std::string::npos);
}

TEST(PaperCommands, PaperWritesTheTable) {
  const TempDir tmp("cli_paper");
  const fs::path& dir = tmp.path();
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"paper", "--datasets-path", kYcbvSlice, "--results", kYcbvSliceCsv,
                         "--out", dir, "--obj-ids", "1", "--auc", "gdrnpp", "--sym-convention",
                         "bop", "--instances", "-q"}),
            0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("mean"), std::string::npos) << out;
  const Json j =
      LoadJsonFile(dir / "cnos-fastsammegapose_ycbv-test_slice/scores_paper_gdrnpp_bopsym.json");
  EXPECT_EQ(j["objects"]["1"]["n_instances"].get<int>(), 5);
  EXPECT_EQ(j["instances"].size(), 5u);
  EXPECT_EQ(j["settings"]["auc"].get<std::string>(), "gdrnpp");
  // Without --obj-ids the slice lacks the other 20 YCB-V objects' models_info.
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain({"paper", "--datasets-path", kYcbvSlice, "--results", kYcbvSliceCsv,
                         "--out", dir, "-q"}),
            2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("models_info.json"), std::string::npos) << err;
}

TEST(PaperCommands, PaperOnGolden) {
  const TempDir tmp("cli_paper_golden");
  const fs::path& dir = tmp.path();
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"paper", "--datasets-path", kGoldenDev, "--results",
                         kGoldenDev / "results/synth_icmi-test.csv", "--out", dir,
                         "--sym-convention", "bop", "-q"}),
            0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("AUC ADD-S"), std::string::npos);
  const Json j = LoadJsonFile(dir / "synth_icmi-test/scores_paper_bopsym.json");
  // bop_toolkit's "ad" recall at 0.1 d (reference/summary.json: 44 of 68 instances).
  EXPECT_EQ(j["all_instances"]["recall_add_s"].get<double>(), 0.6470588235294118);
  // The papers' convention is unknown for icmi: asked for explicitly, a one-line error, exit 2.
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain({"paper", "--datasets-path", kGoldenDev, "--results",
                         kGoldenDev / "results/synth_icmi-test.csv", "--out", dir, "-q",
                         "--sym-convention", "paper"}),
            2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("bopeval: error:"), std::string::npos);
  EXPECT_NE(err.find("icmi"), std::string::npos);
}

TEST(PaperCommands, BadCsvNamesFileLineField) {
  const TempDir tmp("cli_bad");
  const fs::path& dir = tmp.path();
  const fs::path csv = dir / "bad_icmi-test.csv";
  std::ofstream(csv) << "scene_id,im_id,obj_id,score,R,t,time\n"
                        "1,0,5,0.9,1 0 0 0 1 0 0 0 1,0 0 500,0.1\n"
                        "1,0,5,abc,1 0 0 0 1 0 0 0 1,0 0 500,0.1\n";
  for (const char* cmd : {"bop24", "paper"}) {
    testing::internal::CaptureStderr();
    std::vector<std::string> argv{cmd, "--datasets-path", kGoldenDev,   "--results",
                                  csv, "--out",           dir / "eval", "-q"};
    if (std::string(cmd) == "bop24") {
      argv.push_back("--targets-filename");
      argv.push_back("test_targets_bop19.json");
    } else {
      argv.push_back("--sym-convention");
      argv.push_back("bop");
    }
    EXPECT_EQ(BopevalMain(argv), 2) << cmd;
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find(csv.string() + ":3"), std::string::npos) << err;
    EXPECT_NE(err.find("score"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir / "eval")) << "nothing is written on bad input";
  }
}

}  // namespace
}  // namespace bopeval

// `bopeval eval` on partial datasets (--obj-ids, --skip-other-objects) and $BOP_PATH as the
// default --datasets-path, in-process through BopevalMain (cli/command.h).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "cli/command.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kTestData;
using test_support::kYcbvSlice;
using test_support::kYcbvSliceCsv;

using test_support::TempDir;

// The slice's CSV plus one row of object 2 (not in the slice): METHOD_ycbv-test.csv in `dir`.
fs::path CsvWithOtherObject(const fs::path& dir) {
  std::string text = ReadFileText(kYcbvSliceCsv);
  const size_t last = text.rfind('\n', text.size() - 2) + 1;
  std::string row = text.substr(last);
  row.replace(row.find(",1,"), 3, ",2,");
  const fs::path p = dir / "other_ycbv-test.csv";
  std::ofstream(p) << text << row;
  return p;
}

std::vector<std::string> SliceEval(const fs::path& csv, const fs::path& out) {
  return {"eval",
          "--results",
          csv.string(),
          "--obj-ids",
          "1",
          "--targets-filename",
          "ycbv_test_targets_keyframe_slice.json",
          "--errors",
          "mssd,mspd",
          "--out",
          out.string(),
          "-q"};
}

class BopPathEnv {  // sets $BOP_PATH for the scope, restores it after
 public:
  explicit BopPathEnv(const char* value) {
    if (const char* v = std::getenv("BOP_PATH")) old_ = v;
    value ? setenv("BOP_PATH", value, 1) : unsetenv("BOP_PATH");
  }
  ~BopPathEnv() { old_.empty() ? unsetenv("BOP_PATH") : setenv("BOP_PATH", old_.c_str(), 1); }

 private:
  std::string old_;
};

TEST(EvalCommand, ObjIdsScoresThePartialYcbvSlice) {
  const BopPathEnv env(nullptr);
  const TempDir tmp("cli_eval_slice");
  std::vector<std::string> args = SliceEval(kYcbvSliceCsv, tmp / "eval");
  args.insert(args.begin() + 1, {"--datasets-path", kYcbvSlice.string()});
  testing::internal::CaptureStdout();
  ASSERT_EQ(BopevalMain(args), 0);
  testing::internal::GetCapturedStdout();
  const Json j = LoadJsonFile(tmp / "eval/cnos-fastsammegapose_ycbv-test_slice/scores_bop19.json");
  // bopeval's own scores of the slice (5 targets, one estimate each), recorded when the slice
  // was first scored: AR_MSSD 3/5, AR_MSPD 7/10 (the recalls are multiples of 1/5 over 10
  // thresholds). Not a bop_toolkit value: bop_toolkit cannot score a partial dataset.
  EXPECT_DOUBLE_EQ(j["bop19_average_recall_mssd"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["bop19_average_recall_mspd"].get<double>(), 0.7);
  // Without --obj-ids the slice lacks the other YCB-V objects' models_info entries.
  args.erase(args.begin() + 5, args.begin() + 7);
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain(args), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("models_info.json: field '2'"),
            std::string::npos);
}

TEST(EvalCommand, SkipOtherObjectsDropsRowsOfObjectsNotInTheList) {
  const BopPathEnv env(nullptr);
  const TempDir tmp("cli_eval_skip");
  const fs::path csv = CsvWithOtherObject(tmp.path());
  std::vector<std::string> args = SliceEval(csv, tmp / "eval");
  args.insert(args.begin() + 1, {"--datasets-path", kYcbvSlice.string()});
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain(args), 2);
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(":7: field 'obj_id': unknown object 2"), std::string::npos) << err;
  EXPECT_NE(err.find("--skip-other-objects"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp / "eval"));
  args.push_back("--skip-other-objects");
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  ASSERT_EQ(BopevalMain(args), 0);
  testing::internal::GetCapturedStdout();
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("skipped 1 of 6 estimates, of objects 2"), std::string::npos) << err;
  // The same scores as the slice's own file (the extra row is the only difference).
  const Json j = LoadJsonFile(tmp / "eval/other_ycbv-test/scores_bop19.json");
  EXPECT_DOUBLE_EQ(j["bop19_average_recall_mssd"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["bop19_average_recall_mspd"].get<double>(), 0.7);
}

TEST(EvalCommand, BopPathIsTheDefaultDatasetsPath) {
  const TempDir tmp("cli_eval_env");
  {
    const BopPathEnv env(kYcbvSlice.c_str());
    testing::internal::CaptureStdout();
    ASSERT_EQ(BopevalMain(SliceEval(kYcbvSliceCsv, tmp / "eval")), 0);
    testing::internal::GetCapturedStdout();
    EXPECT_TRUE(fs::exists(tmp / "eval/cnos-fastsammegapose_ycbv-test_slice/scores_bop19.json"));
  }
  {
    const BopPathEnv env((tmp / "missing").c_str());
    testing::internal::CaptureStderr();
    EXPECT_EQ(BopevalMain(SliceEval(kYcbvSliceCsv, tmp / "eval2")), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("is not a folder (from $BOP_PATH"), std::string::npos) << err;
  }
  {
    const BopPathEnv env(nullptr);
    testing::internal::CaptureStderr();
    EXPECT_EQ(BopevalMain(SliceEval(kYcbvSliceCsv, tmp / "eval3")), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("--datasets-path is required"), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(tmp / "eval2"));
  EXPECT_FALSE(fs::exists(tmp / "eval3"));
}

}  // namespace
}  // namespace bopeval

namespace bopeval {
namespace {

// A small synth dataset twice in one datasets folder: DIR/d/synth and DIR/d/synthb (a copy, a
// dataset outside bop_toolkit's table), and its predictions as m_synth-test.csv and
// m_synthb-test.csv.
struct TwoDatasets {
  explicit TwoDatasets(const fs::path& dir) : d(dir / "d") {
    testing::internal::CaptureStdout();
    EXPECT_EQ(BopevalMain({"synth", "--out", (dir / "s").string(), "--scenes", "1", "--images", "2",
                           "--objects", "3", "-q"}),
              0);
    testing::internal::GetCapturedStdout();
    fs::create_directories(d);
    fs::copy(dir / "s/synth", d / "synth", fs::copy_options::recursive);
    fs::copy(dir / "s/synth", d / "synthb", fs::copy_options::recursive);
    a = dir / "m_synth-test.csv";
    b = dir / "m_synthb-test.csv";
    fs::copy_file(dir / "s/results/synth_synth-test.csv", a);
    fs::copy_file(a, b);
  }
  std::vector<std::string> Eval(const fs::path& out) const {
    return {"eval",        "--datasets-path",
            d.string(),    "--results",
            a.string(),    b.string(),
            "--errors",    "vsd",
            "--out",       out.string(),
            "--im-width",  "640",
            "--im-height", "480",
            "--vsd-delta", "15",
            "-q"};
  }
  fs::path d, a, b;
};

TEST(EvalCommand, SeveralResultsFilesAreAllCheckedBeforeAnyIsWritten) {
  const BopPathEnv env(nullptr);
  const TempDir tmp("cli_eval_multi");
  const TwoDatasets t(tmp.path());
  std::ofstream(t.b, std::ios::app) << "0,0,1,0.5,1 0 0 0 1 0 0 0 1,1 2,0.1\n";
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain(t.Eval(tmp / "eval")), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("m_synthb-test.csv:9: field 't'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp / "eval"));  // not even the first file's scores
}

TEST(EvalCommand, AFileFailingAtRunTimeLeavesTheEarlierOnesComplete) {
  const BopPathEnv env(nullptr);
  const TempDir tmp("cli_eval_multi_run");
  const TwoDatasets t(tmp.path());
  // Only VSD reads the depth images: the check before the run cannot see this one missing.
  fs::remove(t.d / "synthb/test/000001/depth/000001.png");
  testing::internal::CaptureStderr();
  EXPECT_EQ(BopevalMain(t.Eval(tmp / "eval")), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("depth image not found"), std::string::npos) << err;
  EXPECT_NE(err.find("m_synthb-test.csv: failed; the 1 results file before it (" + t.a.string() +
                     ") is complete, the 0 after it not run"),
            std::string::npos)
      << err;
  EXPECT_TRUE(fs::exists(tmp / "eval/m_synth-test/scores_bop19.json"));
  EXPECT_FALSE(fs::exists(tmp / "eval/m_synthb-test"));
}

}  // namespace
}  // namespace bopeval

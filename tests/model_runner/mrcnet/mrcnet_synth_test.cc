// End to end through the `bopeval` binary: `bopeval synth` makes the synthetic demo dataset,
// `bopeval run --runner mrcnet ... --eval` runs the random-weight synth fixture network
// (tests/data/mrcnet_synth_fixture, export_mrcnet.py --fixture-synth) on its detections and
// scores the CSV in the same command, with TTA on and off.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
const fs::path kModel = fs::path(BOPEVAL_TEST_DATA) / "mrcnet_synth_fixture/split";

struct RunResult {
  int code = -1;
  std::string out, err;
};

RunResult RunBopeval(const std::string& args, const fs::path& err_file) {
  const std::string cmd = std::string(BOPEVAL_BINARY) + " " + args + " 2>" + err_file.string();
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (fs::exists(err_file)) r.err = ReadFileText(err_file);
  return r;
}

void RunOnSynth(bool tta) {
  // Own folder per test and process (ctest runs the tests in parallel), removed at return.
  const test_support::TempDir tmp_dir(fmt::format("mrcnet_synth_{}", tta ? "tta" : "nott"));
  const fs::path& tmp = tmp_dir.path();
  const fs::path err = tmp / "stderr.txt";

  const RunResult synth = RunBopeval(fmt::format("synth --out {} --quiet", tmp.string()), err);
  ASSERT_EQ(synth.code, 0) << synth.out << synth.err;
  const fs::path dets_file = tmp / "detections/synth_synth-test.json";
  ASSERT_TRUE(fs::exists(dets_file));

  const std::string method = tta ? "mrcnet" : "mrcnet-ttaoff";
  const fs::path csv = tmp / (method + "_synth-test.csv");
  const fs::path eval_out = tmp / "eval";
  const RunResult run = RunBopeval(
      fmt::format("run --runner mrcnet --datasets-path {} --dataset synth --detections {} "
                  "--model {} --tta {} --out {} --eval --eval-out {} --quiet",
                  tmp.string(), dets_file.string(), kModel.string(), tta ? "on" : "off",
                  csv.string(), eval_out.string()),
      err);
  ASSERT_EQ(run.code, 0) << run.out << run.err;

  // One row per detection (all detections are of the model's objects 1..6), in the images of
  // the detections; LoadResultsCsv checks the fields and that every R is a rotation.
  const Json dets = LoadJsonFile(dets_file);
  ASSERT_TRUE(dets.is_array());
  std::map<std::tuple<int, int, int>, int> want;  // (scene, im, obj) -> count
  for (const Json& d : dets) {
    const int obj = d["category_id"].get<int>();
    ASSERT_GE(obj, 1);
    ASSERT_LE(obj, 6);
    ++want[{d["scene_id"].get<int>(), d["image_id"].get<int>(), obj}];
  }
  ASSERT_TRUE(fs::exists(csv));
  const std::vector<Estimate> ests = LoadResultsCsv(csv);
  ASSERT_EQ(ests.size(), dets.size());
  std::map<std::tuple<int, int, int>, int> got;
  for (const Estimate& e : ests) {
    ++got[{e.scene_id, e.im_id, e.obj_id}];
    EXPECT_TRUE(e.cam_from_model.t.allFinite()) << "line " << e.line;
    EXPECT_GT(e.cam_from_model.t.z(), 0.0) << "line " << e.line;
    EXPECT_GE(e.time, 0.0) << "line " << e.line;
  }
  EXPECT_EQ(got, want);
  const TimingInfo timing = CheckTimings(ests, csv.string());  // throws when inconsistent
  EXPECT_TRUE(timing.available);
  EXPECT_GE(timing.average_per_image, 0.0);

  const fs::path scores = eval_out / (method + "_synth-test") / "scores_bop19.json";
  ASSERT_TRUE(fs::exists(scores)) << run.out;
  const Json j = LoadJsonFile(scores);
  for (const char* key : {"bop19_average_recall", "bop19_average_recall_mspd",
                          "bop19_average_recall_mssd", "bop19_average_recall_vsd"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    const double v = j[key].get<double>();
    EXPECT_GE(v, 0.0) << key;
    EXPECT_LE(v, 1.0) << key;
  }
  ASSERT_TRUE(j.contains("bop19_average_time_per_image"));
  EXPECT_GE(j["bop19_average_time_per_image"].get<double>(), 0.0);
  EXPECT_EQ(j.size(), 5u) << j.dump();
}

TEST(MrcNetSynth, RunAndEvalTtaOn) { RunOnSynth(true); }
TEST(MrcNetSynth, RunAndEvalTtaOff) { RunOnSynth(false); }

}  // namespace
}  // namespace bopeval

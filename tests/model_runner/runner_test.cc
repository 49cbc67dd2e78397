// Runner API: detections reader, registry, plugin loading, the csv and command runners and the
// driver (on the MRC-Net fixture's tiny LM-O dataset).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "model_runner/csv_runner.h"
#include "model_runner/driver.h"
#include "model_runner/registry.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kMrcnetFixture;
// The BOP'22 default CosyPose detections of LM-O without their RLE masks, gzip-compressed
// (tests/data/lmo_detections/SOURCES.md).
const fs::path kLmoDetectionsGz =
    fs::path(BOPEVAL_TEST_DATA) / "lmo_detections/challenge2022-524061_lmo-test.json.gz";

// Writes `text` to a file `name` in a folder of this process, removed at exit.
fs::path Temp(const std::string& name, const std::string& text) {
  static const test_support::TempDir dir("runner_test");
  const fs::path p = dir / name;
  WriteFileAtomic(p, text);
  return p;
}

template <typename F>
InputError ExpectInputError(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "");
}

TEST(Detections, ReadsFixture) {
  const auto d = LoadDetections(kMrcnetFixture / "detections.json");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].scene_id, 2);
  EXPECT_EQ(d[0].im_id, 3);
  EXPECT_EQ(d[0].obj_id, 1);
  EXPECT_DOUBLE_EQ(d[0].score, 0.98);
  EXPECT_DOUBLE_EQ(d[0].bbox[2], 71.9);
  EXPECT_DOUBLE_EQ(d[0].time, 0.05);
  EXPECT_EQ(d[1].index, 1);
}

TEST(Detections, ReadsRealLmoFile) {
  const test_support::TempDir tmp("lmo_detections");
  const fs::path file = tmp / "challenge2022-524061_lmo-test.json";
  WriteFileAtomic(file, test_support::ReadGzFile(kLmoDetectionsGz));
  const auto d = LoadDetections(file);
  ASSERT_EQ(d.size(), 4572u);
  EXPECT_EQ(d[0].scene_id, 2);
  EXPECT_EQ(d[0].im_id, 217);
  EXPECT_EQ(d[0].obj_id, 12);
  EXPECT_EQ(d[0].bbox[0], 180.11715698242188);  // record 0's bbox x in the file, parsed exactly
  // CosyPose's LM-O detector reports all 15 LM objects: record 1 is object 2.
  const InputError e = ExpectInputError([&] {
    CheckDetectionObjects(d, {1, 5, 6, 8, 9, 10, 11, 12}, file.string());
  });
  EXPECT_EQ(e.field(), "[1].category_id");
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = file;
  o.skip_other_objects = true;
  int skipped = 0;
  const RunnerConfig c = MakeRunnerConfig(o, &skipped);
  // Counted in the file with Python (SOURCES.md): 1751 of the other LM objects, 2821 of LM-O's.
  EXPECT_EQ(skipped, 1751);
  EXPECT_EQ(c.detections.size(), 2821u);
  EXPECT_EQ(c.detections[0].index, 0);  // positions in the file are kept
  o.skip_other_objects = false;
  EXPECT_EQ(ExpectInputError([&] { MakeRunnerConfig(o); }).field(), "[1].category_id");
  const auto groups = GroupDetectionsByImage(d);
  EXPECT_LT(groups.begin()->first, std::next(groups.begin())->first);
}

TEST(Detections, ErrorsNameFileAndField) {
  const fs::path p = Temp("bad_det.json",
                          R"([{"scene_id": 2, "image_id": 3, "category_id": 1, "score": 0.5,
                               "bbox": [1, 2, 3, 4]},
                              {"scene_id": 2, "image_id": 3, "category_id": 1, "score": 0.5,
                               "bbox": [1, 2, 3]}])");
  InputError e = ExpectInputError([&] { LoadDetections(p); });
  EXPECT_EQ(e.file(), p.string());
  EXPECT_EQ(e.field(), "[1].bbox");
  const fs::path q =
      Temp("bad_det2.json",
           R"([{"scene_id": 2, "category_id": 1, "score": 0.5, "bbox": [1, 2, 3, 4]}])");
  e = ExpectInputError([&] { LoadDetections(q); });
  EXPECT_EQ(e.field(), "[0].image_id");
  const fs::path r = Temp("bad_det3.json", R"([{"scene_id": 2, "image_id": 3, "category_id": 1,
                           "score": "high", "bbox": [1, 2, 3, 4]}])");
  EXPECT_EQ(ExpectInputError([&] { LoadDetections(r); }).field(), "[0].score");
  EXPECT_EQ(ExpectInputError([&] { LoadDetections("/nonexistent/det.json"); }).file(),
            "/nonexistent/det.json");
  const fs::path z = Temp("bad_det4.json", R"([{"scene_id": 2, "image_id": 3, "category_id": 1,
                           "score": 0.5, "bbox": [1, 2, 0, 4]}])");
  EXPECT_EQ(ExpectInputError([&] { LoadDetections(z); }).field(), "[0].bbox");
  const fs::path t = Temp("bad_det5.json", R"([{"scene_id": 2, "image_id": 3, "category_id": 1,
                           "score": 0.5, "bbox": [1, 2, 3, 4], "time": NaN}])");
  EXPECT_EQ(ExpectInputError([&] { LoadDetections(t); }).field(), "[0].time");
}

TEST(Detections, UnknownObject) {
  auto d = LoadDetections(kMrcnetFixture / "detections.json");
  d[1].obj_id = 2;  // LM has 2, LM-O does not
  const InputError e = ExpectInputError([&] {
    CheckDetectionObjects(d, {1, 5, 6, 8, 9, 10, 11, 12}, "det.json", "LM-O objects");
  });
  EXPECT_EQ(e.field(), "[1].category_id");
  EXPECT_NE(std::string(e.what()).find("object 2"), std::string::npos);
}

TEST(Registry, BuiltinsAndUnknownName) {
  RunnerRegistry reg;
  RegisterBuiltinRunners(&reg);
  EXPECT_TRUE(reg.Has("csv"));
  EXPECT_TRUE(reg.Has("command"));
  EXPECT_TRUE(reg.Has("mrcnet"));
  EXPECT_NE(reg.Create("csv"), nullptr);
  try {
    reg.Create("nope");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mrcnet"), std::string::npos);
  }
}

TEST(Registry, LoadsPlugin) {
  RunnerRegistry reg;
  LoadRunnerPlugin(BOPEVAL_TEST_PLUGIN, &reg);
  ASSERT_TRUE(reg.Has("constant"));
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.quiet = true;
  o.tta = false;
  auto runner = reg.Create("constant");
  const RunSummary s = RunPoseRunner(runner.get(), o);
  ASSERT_EQ(s.estimates.size(), 2u);
  EXPECT_EQ(s.estimates[0].scene_id, 2);
  EXPECT_EQ(s.estimates[0].im_id, 3);
  EXPECT_DOUBLE_EQ(s.estimates[1].cam_from_model.t.z(), 500.0);
  EXPECT_DOUBLE_EQ(s.estimates[1].time, 0.25);
  EXPECT_DOUBLE_EQ(s.estimates[1].score, 0.75);
}

TEST(Registry, PluginErrors) {
  RunnerRegistry reg;
  InputError e = ExpectInputError([&] { LoadRunnerPlugin("/nonexistent/libx.so", &reg); });
  EXPECT_EQ(e.file(), "/nonexistent/libx.so");
  e = ExpectInputError([&] { LoadRunnerPlugin(BOPEVAL_TEST_NOT_A_PLUGIN, &reg); });
  EXPECT_EQ(e.file(), BOPEVAL_TEST_NOT_A_PLUGIN);
  EXPECT_NE(std::string(e.what()).find("not a bopeval runner plugin"), std::string::npos);
}

const char* kCsv =
    "scene_id,im_id,obj_id,score,R,t,time\n"
    "2,3,1,0.9,1 0 0 0 1 0 0 0 1,10 20 800,0.5\n"
    "2,3,5,0.8,1 0 0 0 1 0 0 0 1,-10 20 900,0.5\n"
    "2,7,5,0.8,1 0 0 0 1 0 0 0 1,-10 20 900,0.2\n";

TEST(CsvRunner, PassesThroughRowsOfDetectedImages) {
  const fs::path csv = Temp("pred_lmo-test.csv", kCsv);
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.model = csv;
  o.quiet = true;
  CsvRunner runner;
  const RunSummary s = RunPoseRunner(&runner, o);
  ASSERT_EQ(s.estimates.size(), 2u);  // image 7 has no detections
  EXPECT_EQ(runner.dropped_rows(), 1);
  EXPECT_DOUBLE_EQ(s.estimates[0].cam_from_model.t.z(), 800.0);
  EXPECT_DOUBLE_EQ(s.estimates[1].time, 0.5);
  const std::vector<Estimate> back = ParseResultsCsv(ResultsCsvText(s.estimates), "x.csv");
  EXPECT_EQ(back.size(), 2u);
}

TEST(CsvRunner, RejectsBadCsv) {
  const fs::path csv = Temp("bad_lmo-test.csv",
                            "scene_id,im_id,obj_id,score,R,t,time\n2,3,2,0.9,1 0 0 0 1 0 0 0 "
                            "1,10 20 800,0.5\n");
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.model = csv;
  o.quiet = true;
  CsvRunner runner;
  const InputError e = ExpectInputError([&] { RunPoseRunner(&runner, o); });
  EXPECT_EQ(e.file(), csv.string());
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "obj_id");
}

TEST(CommandRunner, RunsProgramAndValidatesItsCsv) {
  const fs::path csv = Temp("cmd_src.csv", kCsv);
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.quiet = true;
  o.options["command"] =
      "sh -c 'test -f \"$1\" && cp " + csv.string() + " \"$2\"' sh {detections} {out}";
  CommandRunner runner;
  const RunSummary s = RunPoseRunner(&runner, o);
  EXPECT_EQ(s.estimates.size(), 2u);

  // Exit status != 0.
  o.options["command"] = "sh -c 'exit 3'";
  CommandRunner r2;
  InputError e = ExpectInputError([&] { RunPoseRunner(&r2, o); });
  EXPECT_NE(std::string(e.what()).find("status 3"), std::string::npos) << e.what();
  // Writes an invalid CSV: R is not a rotation.
  o.options["command"] =
      "sh -c 'printf \"scene_id,im_id,obj_id,score,R,t,time\\n2,3,1,0.9,2 0 0 0 1 0 0 0 1,1 2 "
      "3,0.1\\n\" > \"$1\"' sh {out}";
  const test_support::TempDir out_dir("cmd_out");
  o.options["out"] = (out_dir / "cmd_out.csv").string();
  CommandRunner r3;
  e = ExpectInputError([&] { RunPoseRunner(&r3, o); });
  EXPECT_EQ(e.file(), o.options["out"]);
  EXPECT_EQ(e.line(), 2);
  // Writes nothing.
  o.options["command"] = "true";
  CommandRunner r4;
  e = ExpectInputError([&] { RunPoseRunner(&r4, o); });
  EXPECT_NE(std::string(e.what()).find("did not write"), std::string::npos) << e.what();
}

TEST(CommandRunner, UnknownOptionsAndTempCsvOnEveryExitPath) {
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.quiet = true;
  o.options["comand"] = "true";  // a typo
  CommandRunner r1;
  try {
    RunPoseRunner(&r1, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "runner command: unknown option 'comand' (known: command, out)");
  }
  CsvRunner csv;
  RunOptions c = o;
  c.options = {{"out", "x.csv"}};
  c.model = Temp("opt_src.csv", kCsv);
  try {
    RunPoseRunner(&csv, c);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "runner csv: unknown option 'out' (the runner has no options)");
  }
  // The runner's own temporary CSV (no "out" option) is gone after a failing command and
  // after a CSV that does not validate, as after a good run.
  const test_support::TempDir tmp("cmd_tmpdir");
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  setenv("TMPDIR", tmp.path().c_str(), 1);
  const std::string src = Temp("cmd_src2.csv", kCsv).string();
  for (const std::string& cmd :
       {"sh -c 'cp " + src + " \"$1\" && exit 3' sh {out}",
        std::string("sh -c 'printf \"scene_id,im_id,obj_id,score,R,t,time\\n2,3,1,0.9,2 0 0 0 1 "
                    "0 0 0 1,1 2 3,0.1\\n\" > \"$1\"' sh {out}"),
        "cp " + src + " {out}"}) {
    o.options = {{"command", cmd}};
    CommandRunner r;
    try {
      RunPoseRunner(&r, o);
    } catch (const InputError&) {
    }
    EXPECT_TRUE(fs::is_empty(tmp.path())) << cmd;
  }
  if (old)
    setenv("TMPDIR", saved.c_str(), 1);
  else
    unsetenv("TMPDIR");
}

// Placeholders are substituted in one pass: a value holding "{model}" reaches the program as
// it is (quoted), so a path cannot pull another value into the command unquoted.
TEST(CommandRunner, PlaceholdersInValuesAreNotSubstitutedAgain) {
  const test_support::TempDir tmp("cmd_inject");
  const fs::path det = tmp.path() / "det{model}{tta}.json";
  fs::copy_file(kMrcnetFixture / "detections.json", det);
  const fs::path planted = tmp.path() / "planted";
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = det;
  o.model = ";touch " + planted.string() + ";";
  o.quiet = true;
  const std::string src = Temp("cmd_inject_src.csv", kCsv).string();
  const fs::path seen = tmp.path() / "seen.txt";
  o.options = {{"command", "sh -c 'printf \"%s|%s\" \"$1\" \"$2\" > " + seen.string() + " && cp " +
                               src + " \"$3\"' sh {detections} {model} {out}"}};
  CommandRunner r;
  const RunSummary s = RunPoseRunner(&r, o);
  EXPECT_EQ(s.estimates.size(), 2u);
  EXPECT_FALSE(fs::exists(planted));
  EXPECT_EQ(ReadFileText(seen), det.string() + "|" + o.model.string());
}

// Issue 26, item 9: the template is run without a shell. A placeholder that the template
// quotes itself ('{detections}', "{detections}") used to pull the value out of the runner's
// own quoting, so a detections file named x;touch M;.json or x$(touch M).json ran `touch M`.
// Such templates are refused now, before anything runs, and an unquoted placeholder is one
// argument whatever its value holds.
TEST(CommandRunner, NoShellQuotedPlaceholdersRefusedValuesAreOneArgument) {
  const test_support::TempDir tmp("cmd_noshell");
  const fs::path planted = tmp / "M";
  const std::string src = Temp("cmd_noshell_src.csv", kCsv).string();
  // A file name cannot hold the planted path's '/': the shell would expand the variable.
  setenv("BOPEVAL_TEST_PLANT", planted.c_str(), 1);
  for (const std::string& name :
       std::vector<std::string>{"x;touch ${BOPEVAL_TEST_PLANT};.json",
                                "x$(touch ${BOPEVAL_TEST_PLANT}).json", "a b'c\".json"}) {
    const fs::path det = tmp / name;
    fs::copy_file(kMrcnetFixture / "detections.json", det);
    RunOptions o;
    o.datasets_path = kMrcnetFixture / "datasets";
    o.dataset = "lmo";
    o.detections = det;
    o.quiet = true;
    for (const std::string& cmd : std::vector<std::string>{
             "cat '{detections}'", "cat \"{detections}\"", "cp " + src + " '{out}'",
             "cat {detections}; true", "cat {detections} && cp " + src + " {out}",
             "cat $(echo {detections})", "cat `echo {detections}`", "cat {detections} > x",
             "sh -c \"cat $1\" sh {detections}"}) {
      o.options = {{"command", cmd}};
      CommandRunner r;
      try {
        RunPoseRunner(&r, o);
        ADD_FAILURE() << "accepted: " << cmd;
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()).rfind("runner command: option command: ", 0), 0u)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("without a shell"), std::string::npos) << e.what();
      }
      EXPECT_FALSE(fs::exists(planted)) << cmd << " with " << name;
    }
    // The value is one argument: $# is 2 and $1 the file's name, byte for byte.
    const fs::path seen = tmp / "seen.txt";
    o.options = {{"command", "sh -c 'test \"$#\" = 2 && printf %s \"$1\" > " + seen.string() +
                                 " && cp " + src + " \"$2\"' sh {detections} {out}"}};
    CommandRunner r;
    EXPECT_EQ(RunPoseRunner(&r, o).estimates.size(), 2u) << name;
    EXPECT_FALSE(fs::exists(planted)) << name;
    EXPECT_EQ(ReadFileText(seen), det.string());
    fs::remove(det);
  }
  unsetenv("BOPEVAL_TEST_PLANT");
  // A program that does not exist: an InputError naming it, status 127.
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.quiet = true;
  o.options = {{"command", "bopeval-no-such-program {out}"}};
  CommandRunner r;
  const InputError e = ExpectInputError([&] { RunPoseRunner(&r, o); });
  EXPECT_NE(std::string(e.what()).find("status 127"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("bopeval-no-such-program"), std::string::npos) << e.what();
}

// Issue 26, item 11: option out naming an input is refused before it is removed.
TEST(CommandRunner, OutOptionThatIsAnInputIsRefused) {
  const test_support::TempDir tmp("cmd_out_input");
  const fs::path det = tmp / "det.json";
  fs::copy_file(kMrcnetFixture / "detections.json", det);
  const std::string before = ReadFileText(det);
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = det;
  o.quiet = true;
  o.options = {{"command", "true"}, {"out", det.string()}};
  CommandRunner r;
  try {
    RunPoseRunner(&r, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is the --detections file"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ReadFileText(det), before);
}

TEST(Driver, MrcNetEndToEnd) {
  RunnerRegistry reg;
  RegisterBuiltinRunners(&reg);
  auto runner = reg.Create("mrcnet");
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = kMrcnetFixture / "detections.json";
  o.model = kMrcnetFixture / "split";
  o.tta = true;
  o.quiet = true;
  const RunSummary s = RunPoseRunner(runner.get(), o);
  ASSERT_EQ(s.estimates.size(), 2u);
  const Json expected = LoadJsonFile(kMrcnetFixture / "expected.json");
  double max_dt = 0.0, max_dR = 0.0;
  for (const Json& c : expected["cases"]) {
    if (!c["tta"].get<bool>()) continue;
    const Estimate& e = s.estimates[c["det_index"].get<int>()];
    for (int i = 0; i < 3; ++i) {
      max_dt = std::max(max_dt, std::abs(e.cam_from_model.t[i] - c["t"][i].get<double>()));
      EXPECT_NEAR(e.cam_from_model.t[i], c["t"][i].get<double>(),
                  3.5e-6);  // measured max 1.87e-6 mm
    }
    for (int i = 0; i < 9; ++i) {
      max_dR =
          std::max(max_dR, std::abs(e.cam_from_model.R(i / 3, i % 3) - c["R"][i].get<double>()));
      EXPECT_NEAR(e.cam_from_model.R(i / 3, i % 3), c["R"][i].get<double>(),
                  9e-6);  // measured max 4.76e-6
    }
  }
  std::printf("driver vs PyTorch: max |dt| %.3g mm, max |dR| %.3g\n", max_dt, max_dR);
  EXPECT_GT(s.estimates[0].time, 0.0);
  EXPECT_EQ(s.estimates[0].time, s.estimates[1].time);  // one per-image time
  EXPECT_DOUBLE_EQ(s.estimates[1].score, 0.75);
  // The CSV it writes passes bop_toolkit's timing check.
  const auto back = ParseResultsCsv(ResultsCsvText(s.estimates), "mrcnet_lmo-test.csv");
  EXPECT_TRUE(CheckTimings(back, "mrcnet_lmo-test.csv").available);
}

TEST(Driver, UnknownObjectAndMissingCamera) {
  const fs::path det = Temp("det_obj2.json", R"([{"scene_id": 2, "image_id": 3,
      "category_id": 2, "score": 0.5, "bbox": [1, 2, 30, 40]}])");
  RunOptions o;
  o.datasets_path = kMrcnetFixture / "datasets";
  o.dataset = "lmo";
  o.detections = det;
  o.quiet = true;
  CsvRunner runner;
  InputError e = ExpectInputError([&] { RunPoseRunner(&runner, o); });
  EXPECT_EQ(e.file(), det.string());
  EXPECT_EQ(e.field(), "[0].category_id");
  const fs::path det2 = Temp("det_im9.json", R"([{"scene_id": 2, "image_id": 9,
      "category_id": 1, "score": 0.5, "bbox": [1, 2, 30, 40]}])");
  o.detections = det2;
  o.model = Temp("empty_lmo-test.csv", "scene_id,im_id,obj_id,score,R,t,time\n");
  e = ExpectInputError([&] { RunPoseRunner(&runner, o); });
  EXPECT_NE(e.file().find("scene_camera.json"), std::string::npos);
}

}  // namespace
}  // namespace bopeval

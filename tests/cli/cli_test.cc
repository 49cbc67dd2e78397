// End-to-end tests of the `bopeval` binary, run as a user would.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kGoldenCsv;
using test_support::kGoldenDev;

using RunResult = test_support::CommandResult;

RunResult RunBopeval(const std::string& args) {
  return test_support::RunCommand(std::string(BOPEVAL_BINARY) + " " + args);
}

using test_support::TempDir;

TempDir Fresh(const std::string& name) { return TempDir("cli_" + name); }

// A copy of the golden dataset that a test may corrupt.
TempDir CopyDataset(const std::string& name) {
  TempDir d = Fresh(name);
  fs::copy(kGoldenDev / "icmi", d / "icmi", fs::copy_options::recursive);
  return d;
}

// Writes the golden CSV with line `line_no` (1-based) replaced.
fs::path CsvWithLine(const fs::path& dir, int line_no, const std::string& replacement) {
  std::istringstream in(ReadFileText(kGoldenCsv));
  std::string line, out;
  for (int i = 1; std::getline(in, line); ++i) out += (i == line_no ? replacement : line) + "\n";
  const fs::path p = dir / "synth_icmi-test.csv";
  std::ofstream(p) << out;
  return p;
}

std::string Line(int line_no) {
  std::istringstream in(ReadFileText(kGoldenCsv));
  std::string line;
  for (int i = 1; std::getline(in, line); ++i)
    if (i == line_no) return line;
  return "";
}

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Expects exit code 2, one error line naming `what`, and no output folder.
void ExpectBadInput(const std::string& args, const fs::path& out_dir, const std::string& what) {
  const RunResult r = RunBopeval(args + " --quiet --out " + out_dir.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << r.err;  // --quiet: no progress line, one error line
  EXPECT_FALSE(fs::exists(out_dir / "synth_icmi-test")) << "partial output left behind";
}

std::string EvalArgs(const fs::path& datasets, const fs::path& csv,
                     const std::string& errors = "mssd,mspd") {
  return "eval --datasets-path " + datasets.string() + " --results " + csv.string() + " --errors " +
         errors;
}

TEST(Cli, HelpListsSubcommands) {
  const RunResult r = RunBopeval("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"eval", "errors", "scores"}) EXPECT_NE(r.out.find(s), std::string::npos);
}

TEST(Cli, TyposGetDidYouMean) {
  struct Case {
    std::string args, err;
  };
  const std::string eval = EvalArgs(kGoldenDev, kGoldenCsv);
  const std::vector<Case> cases = {
      {"evl",
       "bopeval: error: unknown subcommand 'evl'; did you mean 'eval'? (bopeval --help "
       "lists them)\n"},
      {"reprot x",
       "bopeval: error: unknown subcommand 'reprot'; did you mean 'report'? "
       "(bopeval --help lists them)\n"},
      {"frobnicate",
       "bopeval: error: unknown subcommand 'frobnicate' (bopeval --help lists "
       "them)\n"},
      {eval + " --eror vsd",
       "bopeval: error: eval: unknown option '--eror'; did you mean "
       "'--errors'?\n"},
      {eval + " --thread=2",
       "bopeval: error: eval: unknown option '--thread'; did you mean "
       "'--threads'?\n"},
      {eval + " --zzzzzzzz",
       "bopeval: error: eval: unknown option '--zzzzzzzz' (bopeval eval "
       "--help lists the options)\n"},
      {"eval --datasets_path " + kGoldenDev.string() + " --results " + kGoldenCsv.string(),
       "bopeval: error: eval: '--datasets_path' is bop_toolkit's spelling; bopeval's is "
       "'--datasets-path'\n"},
      {"eval --datasets-path " + kGoldenDev.string() + " --result_filenames " + kGoldenCsv.string(),
       "bopeval: error: eval: '--result_filenames' is bop_toolkit's option; bopeval eval takes "
       "'--results' with the paths of the CSVs (several allowed: --results A.csv B.csv)\n"},
      {eval + " --eval_path out",
       "bopeval: error: eval: '--eval_path' is bop_toolkit's "
       "spelling; bopeval's is '--out'\n"},
      {eval + " --targets_filename t.json",
       "bopeval: error: eval: '--targets_filename' is "
       "bop_toolkit's spelling; bopeval's is "
       "'--targets-filename'\n"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const RunResult r = RunBopeval(c.args);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err, c.err);
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // Values after a known option are not taken for options.
  const TempDir tmp = Fresh("typo_ok");
  EXPECT_EQ(RunBopeval(eval + " --quiet --out " + (tmp / "o").string()).code, 0);
}

TEST(Cli, ConsoleNumbersAreShortJsonKeepsFullPrecision) {
  const TempDir tmp = Fresh("console");
  const RunResult r = RunBopeval(EvalArgs(kGoldenDev, kGoldenCsv, "vsd,mssd,mspd") +
                                 " --quiet --out " + tmp.path().string());
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = LoadJsonFile(tmp / "synth_icmi-test/scores_bop19.json");
  const double mssd = j["bop19_average_recall_mssd"].get<double>();
  const double time = j["bop19_average_time_per_image"].get<double>();
  EXPECT_NE(r.out.find(fmt::format("  AR_mssd  {:.5g}\n", mssd)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(fmt::format("  time/im  {:.5g} s\n", time)), std::string::npos) << r.out;
  // At most 5 significant digits on the console, more in the file.
  EXPECT_NE(fmt::format("{}", mssd), fmt::format("{:.5g}", mssd));
  for (const char* line : {"  AR_mssd  ", "  AR_mspd  ", "  AR       "}) {
    const size_t p = r.out.find(line);
    ASSERT_NE(p, std::string::npos) << line;
    const std::string v = r.out.substr(p + 11, r.out.find('\n', p) - p - 11);
    EXPECT_LE(v.size(), 7u) << v;  // "0.12345"
  }
}

TEST(Cli, ScoresHonoursOut) {
  const TempDir tmp = Fresh("scores_out");
  fs::copy(kGoldenDev / "reference/synth_icmi-test", tmp / "synth_icmi-test",
           fs::copy_options::recursive);
  const RunResult r = RunBopeval("scores --quiet --datasets-path " + kGoldenDev.string() +
                                 " --result-dir " + (tmp / "synth_icmi-test").string() +
                                 " --errors mssd --out " + (tmp / "elsewhere").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path out = tmp / "elsewhere/synth_icmi-test";
  ASSERT_TRUE(fs::exists(out / "scores_bop19.json"));
  EXPECT_TRUE(fs::exists(out / "bopeval_summary.json"));
  EXPECT_FALSE(fs::exists(tmp / "synth_icmi-test/bopeval_summary.json"));  // nothing written there
  const Json ref = LoadJsonFile(kGoldenDev / "reference/scores_bop19.json");
  EXPECT_EQ(LoadJsonFile(out / "scores_bop19.json")["bop19_average_recall_mssd"],
            ref["bop19_average_recall_mssd"]);
  // The score files of the error folders went there too.
  size_t scores = 0;
  for (const auto& e : fs::recursive_directory_iterator(out))
    scores += e.path().filename().string().rfind("scores_th=", 0) == 0;
  EXPECT_GT(scores, 0u);
  EXPECT_NE(r.out.find((out / "scores_bop19.json").string()), std::string::npos) << r.out;
}

TEST(Cli, VisDrawsChosenImages) {
  const TempDir tmp = Fresh("vis");
  const std::string common = "vis --datasets-path " + kGoldenDev.string() + " --results " +
                             kGoldenCsv.string() + " --scene 1 --images 0,2 --out ";
  // Without an eval folder: GT and every estimate, labelled with their scores.
  const RunResult plain = RunBopeval(common + (tmp / "plain").string());
  ASSERT_EQ(plain.code, 0) << plain.err;
  for (const char* f : {"synth_icmi-test_000001_000000.png", "synth_icmi-test_000001_000002.png"})
    EXPECT_GT(fs::file_size(tmp / "plain" / f), 10000u) << f;
  EXPECT_EQ(CountLines(plain.out), 2) << plain.out;
  // With it: the errors and the missed GT; --objects keeps those objects only.
  ASSERT_EQ(
      RunBopeval(EvalArgs(kGoldenDev, kGoldenCsv) + " --quiet --out " + (tmp / "eval").string())
          .code,
      0);
  const RunResult ev = RunBopeval(common + (tmp / "ev").string() + " --eval " +
                                  (tmp / "eval").string() + " --objects 1");
  ASSERT_EQ(ev.code, 0) << ev.err;
  EXPECT_TRUE(fs::exists(tmp / "ev/synth_icmi-test_000001_000002.png"));
  EXPECT_FALSE(ReadFileText(tmp / "ev/synth_icmi-test_000001_000002.png") ==
               ReadFileText(tmp / "plain/synth_icmi-test_000001_000002.png"));
  // An image that is not a target image: one error line, exit 2.
  const RunResult bad =
      RunBopeval("vis --datasets-path " + kGoldenDev.string() + " --results " +
                 kGoldenCsv.string() + " --scene 1 --images 999 --out " + (tmp / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err,
            "bopeval: error: --images: scene 1 image 999 is not among the dataset's "
            "target images (test_targets_bop19.json)\n");
  EXPECT_FALSE(fs::exists(tmp / "bad"));
  const RunResult ids = RunBopeval("vis --datasets-path " + kGoldenDev.string() + " --results " +
                                   kGoldenCsv.string() + " --scene 1 --images 0,x");
  EXPECT_EQ(ids.code, 2);
  EXPECT_EQ(ids.err, "bopeval: error: --images: 'x' is not an integer\n");
}

TEST(Cli, BadCsvRows) {
  const TempDir tmp = Fresh("badcsv");
  const fs::path& d = tmp.path();
  const std::string l2 = Line(2);
  struct Case {
    std::string line, what;
  };
  const std::vector<Case> cases = {
      {"1,4,2,0.5,1 0 0 0 1 0 0 0 1,1 2 3", "synth_icmi-test.csv:2: expected 7"},
      {"1,four,2,0.5,1 0 0 0 1 0 0 0 1,1 2 3,0.298", ":2: field 'im_id'"},
      {"1,4,2,nan,1 0 0 0 1 0 0 0 1,1 2 3,0.298", ":2: field 'score': non-finite"},
      {"1,4,2,0.5,1 0 0 0 1 0 0 0 1,1 inf 3,0.298", ":2: field 't[1]': non-finite"},
      {"1,4,2,0.5,1 0 0 0 2 0 0 0 1,1 2 3,0.298", ":2: field 'R': not a rotation"},
      {"1,4,99,0.5,1 0 0 0 1 0 0 0 1,1 2 3,0.298", ":2: field 'obj_id': unknown object 99"},
      {"77,4,2,0.5,1 0 0 0 1 0 0 0 1,1 2 3,0.298", ":2: field 'scene_id': scene 77"},
      {"1,400,2,0.5,1 0 0 0 1 0 0 0 1,1 2 3,0.298", ":2: field 'im_id': image 400"},
      {"1,4,2,0.5,1 0 0 0 1 0 0 0 1,1 2 3,9.5", "field 'time'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    const fs::path csv = CsvWithLine(d, 2, c.line);
    ExpectBadInput(EvalArgs(kGoldenDev, csv), d / "out", c.what);
  }
}

TEST(Cli, OptionValuesAreChecked) {
  const TempDir tmp = Fresh("options");
  const fs::path d = tmp.path();
  const std::string eval = EvalArgs(kGoldenDev, kGoldenCsv);
  ExpectBadInput(eval + " --sym-obj-ids a,b", d,
                 "bopeval: error: --sym-obj-ids: 'a' is not an integer");
  ExpectBadInput(eval + " --sym-obj-ids 99999999999", d,
                 "bopeval: error: --sym-obj-ids: '99999999999' is not an integer");
  ExpectBadInput(eval + " --obj-ids 1,x", d, "bopeval: error: --obj-ids: 'x' is not an integer");
  ExpectBadInput(eval + " --vsd-delta -1", d, "bopeval: error: --vsd-delta: -1 mm");
  ExpectBadInput(eval + " --rotation-tolerance nan", d, "bopeval: error: --rotation-tolerance");
  ExpectBadInput(eval + " --im-width 0", d, "bopeval: error: --im-width: 0 is not positive");
  ExpectBadInput(eval + " --max-sym-disc-step 0", d,
                 "bopeval: error: --max-sym-disc-step: 0 rad: must be a positive number");
  ExpectBadInput(eval + " --max-sym-disc-step 1e-9", d,
                 "bopeval: error: --max-sym-disc-step: 1e-09 rad gives ceil(pi / step) = "
                 "3141592654 samples");
  ExpectBadInput("paper --datasets-path " + kGoldenDev.string() + " --results " +
                     kGoldenCsv.string() + " --sym-obj-ids 1,b",
                 d, "bopeval: error: --sym-obj-ids: 'b' is not an integer");
  ExpectBadInput("bop24 --datasets-path " + kGoldenDev.string() + " --results " +
                     kGoldenCsv.string() +
                     " --targets-filename test_targets_bop19.json --obj-ids ,z",
                 d, "bopeval: error: --obj-ids: 'z' is not an integer");
}

TEST(Cli, UnwritableOutputIsAUserError) {
  const TempDir tmp = Fresh("unwritable");
  const fs::path file = tmp / "a_file";
  WriteFileAtomic(file, "x");
  // --out names a file: the output folder cannot be made under it.
  const RunResult r =
      RunBopeval(EvalArgs(kGoldenDev, kGoldenCsv) + " --quiet --out " + file.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("bopeval: error: " + file.string(), 0), 0u) << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
}

// Without --out, `run` names its CSV from --dataset and --split: a split that would lead the
// file out of the working folder is refused before anything runs.
TEST(Cli, RunRefusesASplitThatLeavesTheFolder) {
  const TempDir tmp = Fresh("run_split");
  fs::create_directories(tmp / "work");
  const std::string run = "cd " + (tmp / "work").string() + " && " + BOPEVAL_BINARY +
                          " run --runner csv --quiet --datasets-path " + kGoldenDev.string() +
                          " --dataset icmi --detections " + kGoldenCsv.string() + " --model " +
                          kGoldenCsv.string();
  RunResult r = test_support::RunCommand(run + " --split ../escaped");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err,
            "bopeval: error: --split: '../escaped': a name that becomes part of a file name may "
            "not hold '/', '\\', white space or control characters (or name the file with "
            "--out)\n");
  r = test_support::RunCommand(run + " --split ..");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--split: '..' is not a name"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(tmp / "work"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries += e.path() != tmp / "work";
  EXPECT_EQ(entries, 0);
}

// CLI11's usage errors (a required option missing, a folder where a file is expected) are one
// line in bopeval's format, exit 2, like every other error (they were two lines without it).
TEST(Cli, UsageErrorsAreOneLine) {
  RunResult r = RunBopeval("eval --datasets-path " + kGoldenDev.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: --results is required (see --help)\n");
  r = RunBopeval("eval --datasets-path " + kGoldenDev.string() + " --results " +
                 kGoldenDev.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: --results: File is actually a directory: " +
                       kGoldenDev.string() + " (see --help)\n");
  r = RunBopeval("ablate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: config is required (see --help)\n");
  r = RunBopeval("eval --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--datasets-path"), std::string::npos);
}

// A results file without estimates (empty, or the header only) is refused by every scoring
// command: scored, it would silently give AR 0 (every GT instance missed).
TEST(Cli, ResultsWithoutEstimatesAreRefused) {
  const TempDir tmp = Fresh("no_estimates");
  for (const std::string& text :
       {std::string(""), std::string("scene_id,im_id,obj_id,score,R,t,time\n")}) {
    const fs::path csv = tmp / "empty_icmi-test.csv";
    WriteFileAtomic(csv, text);
    for (const std::string& cmd :
         {EvalArgs(kGoldenDev, csv),
          "paper --datasets-path " + kGoldenDev.string() + " --results " + csv.string(),
          "bop24 --datasets-path " + kGoldenDev.string() + " --results " + csv.string() +
              " --targets-filename test_targets_bop19.json"}) {
      SCOPED_TRACE(cmd + " / " + std::to_string(text.size()) + " bytes");
      const RunResult r = RunBopeval(cmd + " --quiet --out " + (tmp / "out").string());
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_NE(r.err.find("bopeval: error: " + csv.string()), std::string::npos) << r.err;
      if (!text.empty()) {
        EXPECT_NE(r.err.find("no estimates"), std::string::npos) << r.err;
      }
      EXPECT_EQ(CountLines(r.err), 1) << r.err;
      EXPECT_FALSE(fs::exists(tmp / "out" / "empty_icmi-test"));
    }
  }
}

TEST(Cli, MissingAndMalformedFiles) {
  const TempDir tmp = Fresh("missing");
  const fs::path& d = tmp.path();
  {
    const RunResult r = RunBopeval(EvalArgs(kGoldenDev, d / "nope_icmi-test.csv") + " --quiet");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("nope_icmi-test.csv"), std::string::npos) << r.err;
  }
  {  // malformed scene_gt.json
    const TempDir ds_dir = CopyDataset("badjson");
    const fs::path& ds = ds_dir.path();
    const fs::path gt = ds / "icmi/test/000002/scene_gt.json";
    std::string text = ReadFileText(gt);
    const size_t at = text.find("\"cam_R_m2c\"");
    ASSERT_NE(at, std::string::npos);
    text = text.substr(0, at) + std::string(1, '{') + text.substr(at);
    std::ofstream(gt) << text;
    ExpectBadInput(EvalArgs(ds, kGoldenCsv), ds / "out", "000002/scene_gt.json:");
  }
  {  // PLY without faces
    const TempDir ds_dir = CopyDataset("noface");
    const fs::path& ds = ds_dir.path();
    std::ofstream(ds / "icmi/models_eval/obj_000003.ply")
        << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    ExpectBadInput(EvalArgs(ds, kGoldenCsv), ds / "out", "obj_000003.ply");
  }
  {  // missing models_info.json
    const TempDir ds_dir = CopyDataset("noinfo");
    const fs::path& ds = ds_dir.path();
    fs::remove(ds / "icmi/models_eval/models_info.json");
    ExpectBadInput(EvalArgs(ds, kGoldenCsv), ds / "out", "models_info.json");
  }
  {  // wrong result file name
    const fs::path csv = d / "results.csv";
    fs::copy_file(kGoldenCsv, csv);
    ExpectBadInput(EvalArgs(kGoldenDev, csv), d / "out", "METHOD_DATASET-SPLIT");
  }
}

std::map<std::string, std::string> TreeBytes(const fs::path& root) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) m[fs::relative(e.path(), root).string()] = ReadFileText(e.path());
  return m;
}

TEST(Cli, SameBytesForOneAndTwoThreads) {
  const TempDir tmp = Fresh("threads");
  const fs::path& d = tmp.path();
  const std::string args =
      EvalArgs(kGoldenDev, kGoldenCsv, "vsd,mssd,mspd,ad,add,adi") + " --quiet";
  ASSERT_EQ(RunBopeval(args + " --threads 1 --out " + (d / "t1").string()).code, 0);
  ASSERT_EQ(RunBopeval(args + " --threads 2 --out " + (d / "t2").string()).code, 0);
  const auto a = TreeBytes(d / "t1"), b = TreeBytes(d / "t2");
  EXPECT_GT(a.size(), 50u);
  EXPECT_TRUE(a == b);
}

TEST(Cli, ScoresOnBopToolkitTree) {
  const TempDir tmp = Fresh("scores");
  const fs::path& d = tmp.path();
  fs::copy(kGoldenDev / "reference/synth_icmi-test", d / "synth_icmi-test",
           fs::copy_options::recursive);
  const RunResult r = RunBopeval("scores --quiet --datasets-path " + kGoldenDev.string() +
                                 " --result-dir " + (d / "synth_icmi-test").string() +
                                 " --results " + kGoldenCsv.string() + " --errors mssd,mspd");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json ref = LoadJsonFile(kGoldenDev / "reference/scores_bop19.json");
  const Json mine = LoadJsonFile(d / "synth_icmi-test/scores_bop19.json");
  EXPECT_EQ(mine["bop19_average_recall_mssd"], ref["bop19_average_recall_mssd"]);
  EXPECT_EQ(mine["bop19_average_recall_mspd"], ref["bop19_average_recall_mspd"]);
}

TEST(Cli, GtInfoLeavesNothingOnBadInput) {
  const TempDir ds_dir = CopyDataset("gtinfo_bad");
  const fs::path& ds = ds_dir.path();
  std::ofstream(ds / "icmi/test/000003/depth/000002.png") << "not a png";
  const fs::path out = ds / "gt_out";
  const RunResult r = RunBopeval("gt-info --quiet --datasets-path " + ds.string() +
                                 " --dataset icmi --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("000003/depth/000002.png"), std::string::npos) << r.err;
  // Scenes 1 and 2 were computed before the failure, but nothing was moved into place.
  EXPECT_FALSE(fs::exists(out / "icmi/test/000001/scene_gt_info.json"));
  size_t files = 0;
  if (fs::exists(out))
    for (const auto& e : fs::recursive_directory_iterator(out)) files += e.is_regular_file();
  EXPECT_EQ(files, 0u);
}

TEST(Cli, GtInfoMatchesBopToolkitScripts) {
  const TempDir tmp = Fresh("gtinfo");
  const fs::path& d = tmp.path();
  const RunResult r = RunBopeval("gt-info --quiet --datasets-path " + kGoldenDev.string() +
                                 " --dataset icmi --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.err;
  int n = 0;
  double max_dv = 0.0, max_rel = 0.0;
  for (int scene = 1; scene <= 4; ++scene) {
    const std::string sc = fmt::format("{:06d}", scene);
    const Json ref = LoadJsonFile(kGoldenDev / "icmi/test" / sc / "scene_gt_info.json");
    const Json mine = LoadJsonFile(d / "icmi/test" / sc / "scene_gt_info.json");
    ASSERT_EQ(mine.size(), ref.size());
    for (auto it = ref.begin(); it != ref.end(); ++it) {
      const Json& m = mine[it.key()];
      ASSERT_EQ(m.size(), it->size());
      for (size_t g = 0; g < it->size(); ++g, ++n) {
        const Json& a = m[g];
        const Json& b = (*it)[g];
        max_dv = std::max(
            max_dv, std::abs(a["visib_fract"].get<double>() - b["visib_fract"].get<double>()));
        // Measured max 1.93e-4 (as tests/annotate/gt_info_test.cc).
        EXPECT_NEAR(a["visib_fract"].get<double>(), b["visib_fract"].get<double>(), 3.5e-4);
        for (const char* k : {"px_count_all", "px_count_valid", "px_count_visib"}) {
          const double ref_n = b[k].get<double>();
          max_rel = std::max(max_rel, std::abs(a[k].get<double>() - ref_n) / std::max(ref_n, 1.0));
          EXPECT_LE(std::abs(a[k].get<double>() - ref_n), 1e-3 * std::max(ref_n, 1.0))  // 5.7e-4
              << sc << "/" << it.key() << "/" << g << " " << k;
        }
      }
      ASSERT_TRUE(fs::exists(d / "icmi/test" / sc / "mask_visib" /
                             fmt::format("{:06d}_{:06d}.png", std::stoi(it.key()), 0)));
    }
  }
  std::printf("gt-info: max |visib_fract diff| %.3g, max count rel diff %.3g\n", max_dv, max_rel);
  EXPECT_EQ(n, 70);
}

}  // namespace
}  // namespace bopeval

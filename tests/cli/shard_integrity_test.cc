// Issue 26 (second QA sweep), items 3, 4, 10 and 11, through the binary: bad parts folders
// and manifests, parts whose files, units or records are not the run's, `--shard ''`, a
// manifest that names a plugin or another --out, a symbolic link inside --out and `run --out`
// naming its own input. Each is exit 2 with one line naming the file and field, and nothing
// written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <regex>
#include <string>

#include "core/shard.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace shard_integrity {  // named: the unity build puts shard_test.cc beside it

namespace fs = std::filesystem;
const std::string kBin = BOPEVAL_BINARY;

test_support::CommandResult Bopeval(const std::string& args) {
  return test_support::RunCommand(kBin + " " + args);
}

// Exit 2 with one line "bopeval: error: ..." holding `what`.
void ExpectRefused(const test_support::CommandResult& r, const std::string& what,
                   const std::string& tag) {
  EXPECT_EQ(r.code, 2) << tag << ": " << r.err;
  EXPECT_EQ(r.err.rfind("bopeval: error: ", 0), 0u) << tag << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << tag << ": " << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << tag << ": " << r.err;
}

void WriteJson(const fs::path& p, const Json& j) { WriteFileAtomic(p, j.dump(1) + "\n"); }

// Rewrites a part's file and its manifest entry (size, FNV-1a) as a shard would have: the
// record checks, not the checksums, must refuse it.
void RewriteListed(const fs::path& part, const std::string& rel, const std::string& text) {
  WriteFileAtomic(part / rel, text);
  Json m = LoadJsonFile(part / "bopeval_part.json");
  m["files"][rel] = {{"bytes", text.size()}, {"fnv1a64", Fnv1a64Hex(Fnv1a64(text))}};
  WriteJson(part / "bopeval_part.json", m);
}

class ShardIntegrityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new test_support::TempDir("shard_integrity");
    // 2 scenes x 3 images, 4 objects; 2 shards split by scene.
    auto r = Bopeval("synth --out " + (*tmp_ / "d").string() +
                     " --seed 7 --scenes 2 --images 3 --objects 4 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    for (int k = 0; k < 2; ++k) {
      r = Bopeval(ErrorsArgs((*tmp_ / "pristine").string()) + " --shard " + std::to_string(k) +
                  "/2");
      ASSERT_EQ(r.code, 0) << r.err;
      r = Bopeval(RunArgs((*tmp_ / "pristine_run/out.csv").string()) + " --shard " +
                  std::to_string(k) + "/2");
      ASSERT_EQ(r.code, 0) << r.err;
    }
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static std::string Data() { return (*tmp_ / "d").string(); }
  static std::string Csv() { return (*tmp_ / "d/results/synth_synth-test.csv").string(); }
  static std::string Detections() {
    return (*tmp_ / "d/detections/synth_synth-test.json").string();
  }
  static std::string ErrorsArgs(const std::string& out) {
    return "errors --datasets-path " + Data() + " --results " + Csv() +
           " --errors mssd --quiet --out " + out;
  }
  static std::string RunArgs(const std::string& out) {
    return "run --runner csv --datasets-path " + Data() + " --dataset synth --detections " +
           Detections() + " --model " + Csv() + " --quiet --out " + out;
  }
  // A fresh copy of the errors run's parts folder (<dir>/synth_synth-test.parts).
  static fs::path ErrorParts(const test_support::TempDir& dir) {
    const fs::path parts = dir / "synth_synth-test.parts";
    fs::copy(*tmp_ / "pristine/synth_synth-test.parts", parts, fs::copy_options::recursive);
    return parts;
  }
  static fs::path RunParts(const test_support::TempDir& dir) {
    const fs::path parts = dir / "out.csv.parts";
    fs::copy(*tmp_ / "pristine_run/out.csv.parts", parts, fs::copy_options::recursive);
    return parts;
  }
  static test_support::TempDir* tmp_;
};
test_support::TempDir* ShardIntegrityTest::tmp_ = nullptr;

// Item 3: folder names out of range (SIGSEGV on 0-of-0, "internal error: stoi" on the others).
TEST_F(ShardIntegrityTest, BadPartFolderNames) {
  for (const std::string name : {"0-of-0", "99999999999-of-2", "0-of-99999999999", "3-of-2"}) {
    const test_support::TempDir dir("shard_names");
    fs::create_directories(dir / "p.parts" / name);
    const auto r = Bopeval("merge " + (dir / "p.parts").string() + " --quiet");
    ExpectRefused(r, name + ": field 'shard': not a part K-of-N", name);
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "p")) << name;
  }
}

// Item 3: manifest fields of the wrong type (json type_error, exit 3) and `args: []`.
TEST_F(ShardIntegrityTest, ManifestFieldTypes) {
  const std::vector<std::pair<std::function<void(Json*)>, std::string>> cases = {
      {[](Json* m) { (*m)["args"][1] = 5; }, "field 'args[1]': expected a string"},
      {[](Json* m) { (*m)["command"] = 5; }, "field 'command': expected a string"},
      {[](Json* m) { (*m)["cwd"] = 5; }, "field 'cwd': expected a string"},
      {[](Json* m) { (*m)["args"] = Json::array(); }, "field 'args': empty"},
      {[](Json* m) { (*m)["args"] = "errors"; }, "field 'args': expected a list"},
      {[](Json* m) { (*m)["files"] = 1; }, "field 'files': expected an object"},
      {[](Json* m) { (*m)["unit_range"] = {1}; }, "field 'unit_range': expected [begin, end]"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const test_support::TempDir dir("shard_types");
    const fs::path parts = ErrorParts(dir);
    const fs::path mfile = parts / "0-of-2/bopeval_part.json";
    Json m = LoadJsonFile(mfile);
    cases[i].first(&m);
    WriteJson(mfile, m);
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  mfile.string() + ": " + cases[i].second, cases[i].second);
    EXPECT_FALSE(fs::exists(dir / "synth_synth-test")) << cases[i].second;
  }
}

// Item 3: the parts' files against their manifests.
TEST_F(ShardIntegrityTest, PartFilesAreChecked) {
  {  // part 0's errors file copied into part 1
    const test_support::TempDir dir("shard_files");
    const fs::path parts = ErrorParts(dir);
    fs::copy_file(parts / "0-of-2/mssd/errors_000001.json",
                  parts / "1-of-2/mssd/errors_000001.json");
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "1-of-2/mssd/errors_000001.json: field 'files': not one of the files", "copied");
    EXPECT_FALSE(fs::exists(dir / "synth_synth-test"));
  }
  {  // an errors file removed
    const test_support::TempDir dir("shard_files");
    const fs::path parts = ErrorParts(dir);
    fs::remove(parts / "1-of-2/mssd/errors_000002.json");
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "1-of-2/mssd/errors_000002.json: field 'files.mssd/errors_000002.json': missing",
                  "removed");
    EXPECT_FALSE(fs::exists(dir / "synth_synth-test"));
  }
  {  // a run part's rows.csv replaced by the other part's
    const test_support::TempDir dir("shard_files");
    const fs::path parts = RunParts(dir);
    fs::copy_file(parts / "0-of-2/rows.csv", parts / "1-of-2/rows.csv",
                  fs::copy_options::overwrite_existing);
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "1-of-2/rows.csv: field 'files.rows.csv':", "rows replaced");
    EXPECT_FALSE(fs::exists(dir / "out.csv"));
    // ... and with its manifest entry rewritten to match: its rows are not part 1's images.
    RewriteListed(parts / "1-of-2", "rows.csv", ReadFileText(parts / "0-of-2/rows.csv"));
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "1-of-2/rows.csv:2: field 'im_id': scene 1 image 0 is not one of part 1's",
                  "rows replaced, manifest too");
    EXPECT_FALSE(fs::exists(dir / "out.csv"));
  }
}

// Item 3: every record must be one of the run's (est_id 99999, GT 999, im_id 999, obj_id 5,
// value -5 were merged), and the parts must be the run's units.
TEST_F(ShardIntegrityTest, RecordsAndUnitsAreTheRuns) {
  const std::string rel = "mssd/errors_000001.json";
  // Edits of the first record's line (the file's text: JSON with Infinity).
  auto sub = [](const std::string& re, const std::string& to) {
    return [re, to](std::string* line) { *line = std::regex_replace(*line, std::regex(re), to); };
  };
  const std::vector<std::pair<std::function<void(std::string*)>, std::string>> cases = {
      {sub("\"est_id\": [0-9]+", "\"est_id\": 99999"), "field '[0].est_id': estimate 99999"},
      {sub("\\{\"0\":", "{\"999\":"), "field '[0].errors.999': GT 999 is no GT instance"},
      {sub("\"im_id\": [0-9]+", "\"im_id\": 999"), "field '[0].im_id': scene 1 image 999 is not"},
      {sub("\"obj_id\": [0-9]+", "\"obj_id\": 5"),
       "field '[0].obj_id': the results have no row of object 5"},
      {sub("\"errors\": \\{\"0\": \\[[^\\]]*\\]", "\"errors\": {\"0\": [-5]"),
       "field '[0].errors.0': error -5 is not a number >= 0"},
  };
  for (const auto& [edit, what] : cases) {
    const test_support::TempDir dir("shard_records");
    const fs::path parts = ErrorParts(dir);
    const std::string text = ReadFileText(parts / "0-of-2" / rel);
    const size_t b = text.find('\n') + 1, e = text.find('\n', b);
    std::string line = text.substr(b, e - b);
    const std::string before = line;
    edit(&line);
    ASSERT_NE(line, before) << what;
    RewriteListed(parts / "0-of-2", rel, text.substr(0, b) + line + text.substr(e));
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  (parts / "0-of-2" / rel).string() + ": " + what, what);
    EXPECT_FALSE(fs::exists(dir / "synth_synth-test")) << what;
  }
  {  // a record twice
    const test_support::TempDir dir("shard_records");
    const fs::path parts = ErrorParts(dir);
    const std::string text = ReadFileText(parts / "0-of-2" / rel);
    const size_t b = text.find('\n') + 1, e = text.find('\n', b);
    RewriteListed(parts / "0-of-2", rel, text.substr(0, e) + "\n" + text.substr(b));
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "a second record of the same estimate", "twice");
  }
  {  // the unit ranges edited (part 0 claiming both scenes)
    const test_support::TempDir dir("shard_units");
    const fs::path parts = ErrorParts(dir);
    Json m = LoadJsonFile(parts / "0-of-2/bopeval_part.json");
    EXPECT_EQ(m["unit"], "scene");
    EXPECT_EQ(m["unit_range"], Json({0, 1}));
    m["unit_range"] = {0, 2};
    m["units"] = 2;
    WriteJson(parts / "0-of-2/bopeval_part.json", m);
    ExpectRefused(Bopeval("merge " + parts.string() + " --quiet"),
                  "0-of-2/bopeval_part.json: field 'unit_range': units [0,2]", "units");
    EXPECT_FALSE(fs::exists(dir / "synth_synth-test"));
  }
  {  // the pristine copy merges
    const test_support::TempDir dir("shard_ok");
    const fs::path parts = ErrorParts(dir);
    const auto r = Bopeval("merge " + parts.string() + " --quiet");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "synth_synth-test/error=mssd_ntop=-1/errors_000002.json"));
  }
}

// Item 4: `--shard ''` ran the whole job unsharded.
TEST_F(ShardIntegrityTest, EmptyShardIsAnError) {
  const test_support::TempDir dir("shard_empty");
  ExpectRefused(Bopeval(ErrorsArgs(dir.path().string()) + " --shard ''"),
                "--shard: '': expected K/N", "errors");
  ExpectRefused(Bopeval(RunArgs((dir / "o.csv").string()) + " --shard ''"),
                "--shard: '': expected K/N", "run");
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// Item 10: the manifest chooses neither code to load nor where the merge writes.
TEST_F(ShardIntegrityTest, MergeTakesNoPluginNorOutFromTheManifest) {
  const test_support::TempDir dir("shard_trust");
  const fs::path elsewhere = dir / "elsewhere";
  const fs::path marker = dir / "plugin_loaded";
  {  // a run part set whose manifests name a plugin and another --out
    const fs::path parts = RunParts(dir);
    for (const char* k : {"0-of-2", "1-of-2"}) {
      Json m = LoadJsonFile(parts / k / "bopeval_part.json");
      Json& args = m["args"];
      for (size_t i = 0; i + 1 < args.size(); ++i)
        if (args[i] == "--out") args[i + 1] = (elsewhere / "x.csv").string();
      args.push_back("--plugin");
      args.push_back(BOPEVAL_TEST_MARKER_PLUGIN);
      WriteJson(parts / k / "bopeval_part.json", m);
    }
    const auto r = test_support::RunCommand("BOPEVAL_TEST_PLUGIN_MARKER=" + marker.string() + " " +
                                            kBin + " merge " + parts.string() + " --quiet");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(marker)) << "the manifest's plugin was loaded";
    EXPECT_FALSE(fs::exists(elsewhere)) << "merge wrote where the manifest said";
    ASSERT_TRUE(fs::exists(dir / "out.csv"));
    // The rows of the unsharded run.
    const test_support::TempDir whole("shard_trust_whole");
    ASSERT_EQ(Bopeval(RunArgs((whole / "out.csv").string())).code, 0);
    EXPECT_TRUE(ReadFileText(whole / "out.csv") == ReadFileText(dir / "out.csv"));
  }
  {  // an errors part set whose manifests name another --out
    const fs::path parts = ErrorParts(dir);
    for (const char* k : {"0-of-2", "1-of-2"}) {
      Json m = LoadJsonFile(parts / k / "bopeval_part.json");
      Json& args = m["args"];
      for (size_t i = 0; i + 1 < args.size(); ++i)
        if (args[i] == "--out") args[i + 1] = elsewhere.string();
      WriteJson(parts / k / "bopeval_part.json", m);
    }
    const auto r = Bopeval("merge " + parts.string() + " --quiet");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(elsewhere)) << "merge wrote where the manifest said";
    EXPECT_TRUE(fs::exists(dir / "synth_synth-test/error=mssd_ntop=-1/errors_000001.json"));
    // merge's own --out
    const auto r2 =
        Bopeval("merge " + parts.string() + " --out " + (dir / "mine").string() + " --quiet");
    EXPECT_EQ(r2.code, 0) << r2.err;
    EXPECT_TRUE(fs::exists(dir / "mine/synth_synth-test/error=mssd_ntop=-1/errors_000001.json"));
  }
}

// Item 11: a symbolic link to a folder inside --out is not written through.
TEST_F(ShardIntegrityTest, SymlinkedFolderInsideOutIsRefused) {
  const test_support::TempDir dir("shard_link");
  const fs::path outside = dir / "outside", out = dir / "out";
  fs::create_directories(outside);
  fs::create_directories(out);
  fs::create_directory_symlink(outside, out / "synth_synth-test");
  const std::string eval = "eval --datasets-path " + Data() + " --results " + Csv() +
                           " --errors mssd --quiet --out " + out.string();
  ExpectRefused(Bopeval(eval),
                (out / "synth_synth-test").string() + ": a symbolic link inside the output folder",
                "eval");
  ExpectRefused(Bopeval(ErrorsArgs(out.string())), "a symbolic link inside the output folder",
                "errors");
  EXPECT_TRUE(fs::is_empty(outside)) << "written through the link";
  // A parts folder that is a link: the shard does not clear or write through it.
  fs::remove(out / "synth_synth-test");
  fs::create_directories(outside / "0-of-2");
  WriteFileAtomic(outside / "0-of-2/keep.txt", "keep");
  fs::create_directory_symlink(outside, out / "synth_synth-test.parts");
  ExpectRefused(Bopeval(ErrorsArgs(out.string()) + " --shard 0/2"),
                "a symbolic link inside the output folder", "shard");
  EXPECT_TRUE(fs::exists(outside / "0-of-2/keep.txt"));
  EXPECT_FALSE(fs::exists(outside / "0-of-2/bopeval_part.json"));
}

// Item 11: `run --out` naming its own --model CSV (or detections) overwrote the input.
TEST_F(ShardIntegrityTest, RunOutThatIsAnInputIsRefused) {
  const test_support::TempDir dir("shard_runout");
  const fs::path model = dir / "m_synth-test.csv", det = dir / "det.json";
  fs::copy_file(Csv(), model);
  fs::copy_file(Detections(), det);
  const std::string model_text = ReadFileText(model), det_text = ReadFileText(det);
  const std::string base = "run --runner csv --datasets-path " + Data() +
                           " --dataset synth --detections " + det.string() + " --model " +
                           model.string() + " --quiet";
  ExpectRefused(Bopeval(base + " --out " + model.string()),
                "--out: '" + model.string() + "' is the --model file", "model");
  // Another spelling of the same file.
  ExpectRefused(Bopeval(base + " --out " + (dir / "." / model.filename()).string()),
                "is the --model file", "model, other spelling");
  ExpectRefused(Bopeval(base + " --out " + det.string()), "is the --detections file", "det");
  ExpectRefused(Bopeval(base + " --out " + model.string() + " --shard 0/2"), "is the --model",
                "shard");
  EXPECT_EQ(ReadFileText(model), model_text);
  EXPECT_EQ(ReadFileText(det), det_text);
  EXPECT_FALSE(fs::exists(model.string() + ".parts"));
}

}  // namespace shard_integrity
}  // namespace bopeval

// Sharded runs (`--shard K/N`) and `bopeval merge`, end to end through the binary: for 2, 3
// and 7 shards (by scene, by image, with empty shards) the merged outputs of run, errors,
// eval, bop24 and paper equal the unsharded run's byte for byte; bad shards and bad part sets
// exit 2 with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
const std::string kBin = BOPEVAL_BINARY;

// Every file under `dir` (relative path -> bytes), the parts folders left out.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    if (it->is_directory() && it->path().extension() == ".parts") {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file())
      files[fs::relative(it->path(), dir).string()] = ReadFileText(it->path());
  }
  return files;
}

// Expects the same file names and bytes; reports the first differing file.
void ExpectSameTree(const fs::path& want, const fs::path& got, const std::string& what) {
  const auto a = Tree(want), b = Tree(got);
  ASSERT_FALSE(a.empty()) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  for (const auto& [name, text] : a) {
    auto it = b.find(name);
    ASSERT_NE(it, b.end()) << what << ": no " << name;
    EXPECT_TRUE(it->second == text) << what << ": " << name << " differs";
  }
}

test_support::CommandResult Bopeval(const std::string& args) {
  return test_support::RunCommand(kBin + " " + args);
}

class ShardTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new test_support::TempDir("shard");
    // 2 scenes x 3 images: 2 shards split by scene, 3 and 7 by image (7: one empty shard).
    const auto r = Bopeval("synth --out " + (*tmp_ / "d").string() +
                           " --seed 7 --scenes 2 --images 3 --objects 4 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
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

  // Runs `args` unsharded into <dir>/whole and sharded N ways into <dir>/shards, merges, and
  // compares the trees (`sub`: the result folder or file under each).
  void CheckShards(const std::string& tag, const std::string& args, const std::string& sub,
                   bool out_is_file = false) {
    for (int n : {2, 3, 7}) {
      const test_support::TempDir dir("shard_" + tag);
      const fs::path whole = dir / "whole", shards = dir / "shards";
      fs::create_directories(whole);
      fs::create_directories(shards);
      const std::string out_whole = out_is_file ? (whole / sub).string() : whole.string();
      const std::string out_shards = out_is_file ? (shards / sub).string() : shards.string();
      auto r = Bopeval(args + " --out " + out_whole + " --quiet");
      ASSERT_EQ(r.code, 0) << r.err;
      long images = 0;
      size_t next_unit = 0;
      for (int k = 0; k < n; ++k) {
        r = Bopeval(args + " --out " + out_shards + " --shard " + std::to_string(k) + "/" +
                    std::to_string(n) + " --quiet");
        ASSERT_EQ(r.code, 0) << tag << " shard " << k << "/" << n << ": " << r.err;
      }
      const fs::path parts =
          out_is_file ? fs::path(out_shards + ".parts") : shards / (sub + ".parts");
      int empty = 0;
      for (int k = 0; k < n; ++k) {
        const Json m = LoadJsonFile(parts / (std::to_string(k) + "-of-" + std::to_string(n)) /
                                    "bopeval_part.json");
        EXPECT_EQ(m["shard"].get<int>(), k);
        images += m["images"].get<long>();
        if (m["images"].get<long>() == 0) ++empty;
        // 2 scenes: by scene for 2 shards, else by image (data_specs/shard_parts.md).
        EXPECT_EQ(m["unit"], n == 2 ? "scene" : "image") << tag;
        EXPECT_EQ(m["num_units"].get<size_t>(), n == 2 ? 2u : 6u) << tag;
        EXPECT_EQ(m["unit_range"][0].get<size_t>(), next_unit) << tag << " part " << k;
        next_unit = m["unit_range"][1].get<size_t>();
        EXPECT_EQ(m["units"].get<size_t>(), next_unit - m["unit_range"][0].get<size_t>());
        EXPECT_TRUE(m["files"].is_object()) << tag;
      }
      EXPECT_EQ(next_unit, n == 2 ? 2u : 6u) << tag << ": the units covered once, in order";
      EXPECT_EQ(images, 6) << tag << ": the shards cover the 6 images once";
      EXPECT_EQ(empty, n == 7 ? 1 : 0) << tag << ": 6 images over " << n << " shards";
      // Before the merge the result is not there; after it, it is the unsharded one.
      EXPECT_FALSE(fs::exists(shards / sub)) << tag;
      r = Bopeval("merge " + parts.string() + " --quiet");
      ASSERT_EQ(r.code, 0) << tag << " merge of " << n << ": " << r.err;
      if (out_is_file) {
        ASSERT_TRUE(fs::exists(shards / sub)) << tag;
        EXPECT_TRUE(ReadFileText(whole / sub) == ReadFileText(shards / sub))
            << tag << " with " << n << " shards";
      } else {
        ExpectSameTree(whole / sub, shards / sub, tag + " with " + std::to_string(n) + " shards");
      }
    }
  }

  static test_support::TempDir* tmp_;
};
test_support::TempDir* ShardTest::tmp_ = nullptr;

TEST_F(ShardTest, ErrorsMergeExactly) {
  CheckShards("errors",
              "errors --datasets-path " + Data() + " --results " + Csv() +
                  " --errors mssd,mspd,ad,re,te,proj",
              "synth_synth-test");
}

TEST_F(ShardTest, EvalMergesExactly) {
  CheckShards("eval",
              "eval --datasets-path " + Data() + " --results " + Csv() + " --errors vsd,mssd,mspd",
              "synth_synth-test");
}

TEST_F(ShardTest, Bop24MergesExactly) {
  CheckShards("bop24",
              "bop24 --datasets-path " + Data() + " --results " + Csv() +
                  " --targets-filename test_targets_bop19.json",
              "synth_synth-test");
}

TEST_F(ShardTest, PaperMergesExactly) {
  CheckShards("paper", "paper --datasets-path " + Data() + " --results " + Csv() + " --instances",
              "synth_synth-test");
}

TEST_F(ShardTest, RunCsvMergesExactly) {
  // The csv runner passes the CSV's rows and per-image times through: the merged CSV is the
  // unsharded one, times included.
  CheckShards("run",
              "run --runner csv --datasets-path " + Data() + " --dataset synth --detections " +
                  Detections() + " --model " + Csv(),
              "csv_synth-test.csv", true);
}

TEST_F(ShardTest, BadShardsAndPartsExitTwo) {
  const test_support::TempDir dir("shard_bad");
  const std::string base = "errors --datasets-path " + Data() + " --results " + Csv() +
                           " --errors mssd --quiet --out " + dir.path().string();
  for (const char* bad : {"3/2", "0/0", "2/2", "-1/2", "a/b", "1"}) {
    const auto r = Bopeval(base + " --shard " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(r.err.rfind("bopeval: error: --shard: '", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "synth_synth-test.parts"));
  const fs::path parts = dir / "synth_synth-test.parts";
  // A missing part.
  ASSERT_EQ(Bopeval(base + " --shard 0/3").code, 0);
  ASSERT_EQ(Bopeval(base + " --shard 2/3").code, 0);
  auto r = Bopeval("merge " + parts.string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1-of-3/bopeval_part.json: field 'shard': part 1 of 3 is missing"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "synth_synth-test")) << "nothing written";
  // A part of another run (other options) beside them.
  ASSERT_EQ(Bopeval(base + " --n-top 0 --shard 1/3").code, 0);
  r = Bopeval("merge " + parts.string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1-of-3/bopeval_part.json: field 'args': part 1 comes from a different "
                       "run"),
            std::string::npos)
      << r.err;
  // The right part 1: merges; a part of another shard count beside them: refused.
  ASSERT_EQ(Bopeval(base + " --shard 1/3").code, 0);
  r = Bopeval("merge " + parts.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "synth_synth-test/error=mssd_ntop=-1/errors_000001.json"));
  ASSERT_EQ(Bopeval(base + " --shard 0/2").code, 0);
  r = Bopeval("merge " + parts.string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("field 'num_shards'"), std::string::npos) << r.err;
  fs::remove_all(parts / "0-of-2");
  // The results CSV changed since the shards ran.
  const fs::path csv2 = dir / "synth_synth-test.csv";
  fs::copy_file(Csv(), csv2);
  const std::string base2 = "errors --datasets-path " + Data() + " --results " + csv2.string() +
                            " --errors mssd --quiet --out " + (dir / "b").string();
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(Bopeval(base2 + " --shard " + std::to_string(k) + "/2").code, 0);
  {  // one row twice: still a valid CSV, but not the one the shards read
    const std::string text = ReadFileText(csv2);
    const size_t last = text.rfind('\n', text.size() - 2);
    WriteFileAtomic(csv2, text + text.substr(last + 1));
  }
  r = Bopeval("merge " + (dir / "b/synth_synth-test.parts").string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("field 'input_fnv': the shards read another version"), std::string::npos)
      << r.err;
  // Not a parts folder.
  r = Bopeval("merge " + (dir / "nothing").string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a parts folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bopeval

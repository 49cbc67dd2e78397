#include "dataset/json_io.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>

#include "core/input_error.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

TEST(PyFloatRepr, MatchesPythonRepr) {
  EXPECT_EQ(PyFloatRepr(0.1), "0.1");
  EXPECT_EQ(PyFloatRepr(1.0), "1.0");
  EXPECT_EQ(PyFloatRepr(-1.0), "-1.0");
  EXPECT_EQ(PyFloatRepr(0.0), "0.0");
  EXPECT_EQ(PyFloatRepr(1e-05), "1e-05");
  EXPECT_EQ(PyFloatRepr(0.0001), "0.0001");
  EXPECT_EQ(PyFloatRepr(1e16), "1e+16");
  EXPECT_EQ(PyFloatRepr(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(PyFloatRepr(0.05 + 2 * 0.05), "0.15000000000000002");
  EXPECT_EQ(PyFloatRepr(128.98002315658013), "128.98002315658013");
  EXPECT_EQ(PyFloatRepr(1.5e-10), "1.5e-10");
  EXPECT_EQ(PyFloatRepr(123.0), "123.0");
  EXPECT_EQ(PyFloatRepr(std::numeric_limits<double>::infinity()), "Infinity");
  EXPECT_EQ(PyFloatRepr(-std::numeric_limits<double>::infinity()), "-Infinity");
  EXPECT_EQ(PyFloatRepr(std::nan("")), "NaN");
}

TEST(Json, ReadsNonFiniteTokensOutsideStrings) {
  const Json j =
      ParseJsonText(R"({"a": [Infinity, -Infinity, NaN, 1.5], "s": "NaN Infinity"})", "x");
  EXPECT_TRUE(std::isinf(j["a"][0].get<double>()));
  EXPECT_GT(j["a"][0].get<double>(), 0);
  EXPECT_LT(j["a"][1].get<double>(), 0);
  EXPECT_TRUE(std::isnan(j["a"][2].get<double>()));
  EXPECT_EQ(j["a"][3].get<double>(), 1.5);
  EXPECT_EQ(j["s"].get<std::string>(), "NaN Infinity");
}

TEST(Json, MalformedJsonNamesFileAndLine) {
  try {
    ParseJsonText("[\n  {\"a\": 1},\n  {\"a\": }\n]", "f.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.json");
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(Json, DeepNestingIsAnErrorNotACrash) {
  // 2e5 levels overflowed the stack of the recursive readers (SIGSEGV) before the check.
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  try {
    ParseJsonText(deep, "deep.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "deep.json");
    EXPECT_NE(std::string(e.what()).find("nested deeper than 256 levels"), std::string::npos)
        << e.what();
  }
  // Brackets inside strings do not count; 256 levels are accepted.
  EXPECT_NO_THROW(ParseJsonText("[\"" + std::string(1000, '[') + "\"]", "s.json"));
  EXPECT_NO_THROW(ParseJsonText(std::string(256, '[') + std::string(256, ']'), "ok.json"));
  EXPECT_THROW(ParseJsonText(std::string(257, '[') + std::string(257, ']'), "no.json"), InputError);
}

TEST(Json, NumberBeyondTheDoubleRangeIsAnInputError) {
  try {
    ParseJsonText("{\"a\": 1e999}", "big.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "big.json");
    EXPECT_NE(std::string(e.what()).find("1e999"), std::string::npos) << e.what();
  }
}

TEST(Json, IntegersOutsideTheIntRangeAreRejected) {
  const Json j = ParseJsonText("[4294967297, -2147483649, 2147483647, -2147483648, 3.0]", "i");
  EXPECT_THROW(JsonInt(j[0], "i", "[0]"), InputError);  // wrapped to 1 before
  EXPECT_THROW(JsonInt(j[1], "i", "[1]"), InputError);
  EXPECT_EQ(JsonInt(j[2], "i", "[2]"), 2147483647);
  EXPECT_EQ(JsonInt(j[3], "i", "[3]"), -2147483648);
  EXPECT_EQ(JsonInt(j[4], "i", "[4]"), 3);
}

TEST(Json, BopLayoutSortsIntKeysNumerically) {
  Json d = Json::object();
  d["10"] = 1.0;
  d["2"] = 0.5;
  EXPECT_EQ(PyDumps(d), R"({"2": 0.5, "10": 1.0})");
  Json top = Json::object();
  top["b"] = 1;
  top["a"] = Json::array({1.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(BopJsonText(top), "{\n  \"a\": [1.0, Infinity],\n  \"b\": 1\n}");
  Json list = Json::array({d, d});
  EXPECT_EQ(BopJsonText(list), "[\n  {\"2\": 0.5, \"10\": 1.0},\n  {\"2\": 0.5, \"10\": 1.0}\n]");
  EXPECT_EQ(BopJsonText(Json::array()), "[\n]");
}

std::string ReadAll(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  std::string s;
  if (!f) return s;
  char buf[256];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

// Another user of a shared output folder plants symlinks at the temporary names a run would
// use next: the write goes around them (O_EXCL), the file they point to is untouched, and no
// temporary is left.
TEST(WriteFileAtomic, NeverFollowsALinkPlantedAtItsTemporaryName) {
  namespace fs = std::filesystem;
  const test_support::TempDir tmp("atomic_link");
  const fs::path victim = tmp.path() / "victim.txt";
  WriteFileAtomic(victim, "precious");
  const fs::path target = tmp.path() / "scores.json";
  for (int n = 0; n < 200; ++n)
    fs::create_symlink(
        victim, target.string() + ".tmp" + std::to_string(::getpid()) + "." + std::to_string(n));
  WriteFileAtomic(target, "new scores");
  WriteFileAtomic(target, "newer scores");
  EXPECT_EQ(ReadAll(victim), "precious");
  EXPECT_EQ(ReadAll(target), "newer scores");
  EXPECT_FALSE(fs::is_symlink(target));
  int links = 0, others = 0;
  for (const auto& e : fs::directory_iterator(tmp.path()))
    (fs::is_symlink(e.symlink_status()) ? links : others)++;
  EXPECT_EQ(links, 200);
  EXPECT_EQ(others, 2);  // victim.txt and scores.json: no temporary left
}

// A target that cannot be replaced (here a folder): an error naming the path, and the
// temporary is gone.
TEST(WriteFileAtomic, FailedRenameLeavesNoTemporary) {
  namespace fs = std::filesystem;
  const test_support::TempDir tmp("atomic_fail");
  fs::create_directories(tmp.path() / "scores.json" / "inside");
  try {
    WriteFileAtomic(tmp.path() / "scores.json", "x");
    FAIL() << "no error";
  } catch (const fs::filesystem_error& e) {
    EXPECT_EQ(e.path1(), tmp.path() / "scores.json");
  }
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) entries += e.is_directory() ? 0 : 1;
  EXPECT_EQ(entries, 0);
}

}  // namespace
}  // namespace bopeval

namespace bopeval {
namespace {

// A pid that names no process: a child that has exited and been reaped.
long DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return static_cast<long>(pid);
}

// What a killed run left (a staging folder, a temporary) goes; a live process's stays, and so
// does a fresh temporary (it may be another machine's with the same pid).
TEST(RemoveStaleTemporaries, RemovesWhatKilledRunsLeft) {
  namespace fs = std::filesystem;
  const test_support::TempDir tmp("stale");
  const long dead = DeadPid();
  const std::string mine = StagingFolderName(5);  // this (live) process
  std::string theirs = mine;
  theirs.replace(theirs.rfind(std::to_string(::getpid()) + "-5"), std::to_string(::getpid()).size(),
                 std::to_string(dead));
  fs::create_directories(tmp / mine / "sub");
  fs::create_directories(tmp / theirs / "sub");
  WriteFileAtomic(tmp / theirs / "sub/0", "partial");
  const auto old = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (const std::string& n : {"scores.json.tmp" + std::to_string(dead) + ".0",
                               "scores.json.tmp" + std::to_string(dead) + ".1",
                               "scores.json.tmp" + std::to_string(::getpid()) + ".0"}) {
    WriteFileAtomic(tmp / n, "x");
    fs::last_write_time(tmp / n, old);
  }
  WriteFileAtomic(tmp / ("fresh.json.tmp" + std::to_string(dead) + ".0"), "x");
  WriteFileAtomic(tmp / "scores.json", "kept");
  EXPECT_EQ(RemoveStaleTemporaries(tmp.path()), 3);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path())) left.insert(e.path().filename());
  EXPECT_EQ(left, (std::set<std::string>{mine, "scores.json",
                                         "scores.json.tmp" + std::to_string(::getpid()) + ".0",
                                         "fresh.json.tmp" + std::to_string(dead) + ".0"}));
  EXPECT_EQ(RemoveStaleTemporaries(tmp / "missing"), 0);
}

}  // namespace
}  // namespace bopeval

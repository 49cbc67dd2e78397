// Test helpers shared by the test binaries: the test data paths, a self-removing temporary
// folder, a shell command runner that captures exit code, stdout and stderr, and a gzip file
// reader (the binaries that call it link ZLIB::ZLIB).
#pragma once

#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "dataset/json_io.h"

namespace bopeval::test_support {

// tests/data (BOPEVAL_TEST_DATA, set by bopeval_add_test) and the cases that several test files
// read.
inline const std::filesystem::path kTestData = std::filesystem::path(BOPEVAL_TEST_DATA);
inline const std::filesystem::path kGoldenDev = kTestData / "golden/dev";
inline const std::filesystem::path kGoldenIcmi = kGoldenDev / "icmi";
inline const std::filesystem::path kGoldenCsv = kGoldenDev / "results/synth_icmi-test.csv";
inline const std::filesystem::path kYcbvSlice = kTestData / "ycbv_slice";
inline const std::filesystem::path kYcbvSliceCsv =
    kYcbvSlice / "results/cnos-fastsammegapose_ycbv-test_slice.csv";
inline const std::filesystem::path kMrcnetFixture = kTestData / "mrcnet_fixture";
inline const std::filesystem::path kCocoData = kTestData / "coco";

// A fresh empty folder std::filesystem::temp_directory_path() / "bopeval_<tag>_<pid>_<n>",
// n counting the TempDirs of this process: unique per process and call (ctest runs the tests
// of one binary as parallel processes). Created by the constructor; the destructor removes it
// with everything in it, also when a failed ASSERT ends the test early. Set
// BOPEVAL_KEEP_TEST_OUTPUT to keep the folders for debugging.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<unsigned> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("bopeval_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);  // left by an earlier process with the same pid
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (path_.empty() || std::getenv("BOPEVAL_KEEP_TEST_OUTPUT")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(TempDir&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir& operator=(TempDir&&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& p) const { return path_ / p; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int code = -1;
  std::string out, err;
};

// stderr goes through a file in a TempDir of its own.
inline CommandResult RunCommand(const std::string& command_line) {
  const TempDir tmp("stderr");
  const std::filesystem::path err_file = tmp / "stderr.txt";
  const std::string cmd = command_line + " 2>" + err_file.string();
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadFileText(err_file);
  return r;
}

// The decompressed text of a gzip file (compressed test data in tests/data).
inline std::string ReadGzFile(const std::filesystem::path& p) {
  gzFile f = gzopen(p.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + p.string());
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof(buf))) > 0) out.append(buf, n);
  gzclose(f);
  return out;
}

// Replaces the first occurrence of `from` in file p by `to` (throws when it is not there).
inline void ReplaceInFile(const std::filesystem::path& p, const std::string& from,
                          const std::string& to) {
  std::string s = ReadFileText(p);
  const size_t pos = s.find(from);
  if (pos == std::string::npos) throw std::runtime_error(p.string() + ": no '" + from + "'");
  s.replace(pos, from.size(), to);
  WriteFileAtomic(p, s);
}

}  // namespace bopeval::test_support

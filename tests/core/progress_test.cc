// core/progress.h: with stderr not a terminal (a file here, a log in CI) progress is plain
// lines, no carriage returns, ending with the final count; quiet prints nothing.
#include "core/progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

// Runs f with stderr redirected to a file; returns what it wrote.
template <typename F>
std::string CaptureStderr(F f) {
  const test_support::TempDir tmp("progress");
  const std::filesystem::path file = tmp.path() / "stderr.txt";
  std::fflush(stderr);
  const int saved = dup(fileno(stderr));
  FILE* out = std::fopen(file.c_str(), "w");
  dup2(fileno(out), fileno(stderr));
  f();
  std::fflush(stderr);
  dup2(saved, fileno(stderr));
  close(saved);
  std::fclose(out);
  return ReadFileText(file);
}

TEST(Progress, PlainLinesWhenStderrIsNotATerminal) {
  const std::string text = CaptureStderr([] {
    Progress p("work items", 3, false);
    for (int i = 0; i < 3; ++i) p.Add();
    p.Finish();
  });
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  EXPECT_EQ(text.rfind("work items 3/3 (", 0), 0u) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_FALSE(ProgressLineOpen());
  EXPECT_EQ(CaptureStderr([] {
              Progress p("quiet", 2, true);
              p.Add(2);
            }),
            "");
}

}  // namespace
}  // namespace bopeval

// Runs a shell command line in a test and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "dataset/json_io.h"

namespace bopeval::test_support {

struct CommandResult {
  int code = -1;
  std::string out, err;
};

// stderr goes through a temporary file, unique per process and call (ctest runs the tests
// of a binary in parallel processes).
inline CommandResult RunCommand(const std::string& command_line) {
  static int counter = 0;
  const std::filesystem::path err_file = std::filesystem::temp_directory_path() /
                                         ("bopeval_test_stderr_" + std::to_string(::getpid()) +
                                          "_" + std::to_string(counter++) + ".txt");
  const std::string cmd = command_line + " 2>" + err_file.string();
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadFileText(err_file);
  std::filesystem::remove(err_file);
  return r;
}

}  // namespace bopeval::test_support

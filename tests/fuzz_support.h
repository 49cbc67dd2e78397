// Shared by the libFuzzer harnesses (tests/dataset/fuzz_readers.cc,
// tests/ablation/fuzz_ablation_config.cc).
#pragma once

#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace bopeval::fuzz_support {

// A new private folder under $TMPDIR for the harness's input files, removed when the process
// exits normally (run_fuzz.sh removes its parent folder after a crash or a timeout).
inline const std::filesystem::path& PrivateDir() {
  // Never destroyed: the exit handler below runs after static destructors registered later.
  static const std::filesystem::path* const dir = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "bopeval-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) std::abort();
    return new std::filesystem::path(tmpl);
  }();
  static const bool removed_at_exit = [] {
    return std::atexit([] {
             std::error_code ec;
             std::filesystem::remove_all(*dir, ec);
           }) == 0;
  }();
  (void)removed_at_exit;
  return *dir;
}

}  // namespace bopeval::fuzz_support

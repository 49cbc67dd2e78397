// libFuzzer harness for the ablation config reader (ablation/ablation.h): the bytes as a
// config.json in a private empty folder (its relative paths anchor there and find nothing).
// Built with -DBOPEVAL_FUZZ=ON (clang, -fsanitize=fuzzer,address,undefined); run by
// tests/dataset/run_fuzz.sh as the ablation_config target when this folder is built.
//
// ParseJsonText + ParseAblationConfig must either return or throw InputError.
#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ablation/ablation.h"
#include "core/input_error.h"
#include "dataset/json_io.h"

namespace {

std::filesystem::path g_dir;  // the config's folder: empty

void RemoveDir() {
  std::error_code ec;
  if (!g_dir.empty()) std::filesystem::remove_all(g_dir, ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "bopeval-fuzz-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) std::abort();
  g_dir = tmpl;
  std::atexit(RemoveDir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const bopeval::Json j = bopeval::ParseJsonText(bytes, (g_dir / "config.json").string());
    bopeval::ParseAblationConfig(j, g_dir / "config.json", g_dir);
  } catch (const bopeval::InputError&) {
    // The promised outcome for bad input.
  }
  return 0;
}

// libFuzzer harness for the ablation config reader (ablation/ablation.h): the bytes as a
// config.json in a private empty folder (its relative paths anchor there and find nothing).
// Built with -DBOPEVAL_FUZZ=ON (clang, -fsanitize=fuzzer,address,undefined); run by
// tests/dataset/run_fuzz.sh as the ablation_config target when this folder is built.
//
// ParseJsonText + ParseAblationConfig must either return or throw InputError.
#include <cstdint>
#include <filesystem>
#include <string>

#include "ablation/ablation.h"
#include "core/input_error.h"
#include "dataset/json_io.h"
#include "tests/fuzz_support.h"

namespace {
std::filesystem::path g_dir;  // the config's folder: empty
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = bopeval::fuzz_support::PrivateDir();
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

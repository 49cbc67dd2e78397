// Shared test fixtures of the report tests: eval folders of the golden CSV and of a noisy copy.
//
// ctest runs every test in its own process, so the fixtures are built once per test binary
// (under a file lock) in a cache folder keyed by the binary's time stamp and size, in the
// build tree: a rebuild never reuses outputs of older code.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "tests/test_support.h"

namespace bopeval::testing {

struct EvalFixture {
  std::filesystem::path datasets_path;  // tests/data/golden/dev
  std::filesystem::path synth_csv, noisy_csv;
  std::filesystem::path synth_dir, noisy_dir;  // eval/<result_name>
};

// `bopeval eval` (vsd, mssd, mspd, ad) of the golden CSV and of a copy whose poses are
// perturbed (6 deg about a random axis, 15 mm, fixed seed): noisy_icmi-test.
const EvalFixture& Fixture();

// tests/data/golden/dev, without building anything.
std::filesystem::path GoldenDatasets();

// A folder of the shared cache filled once by build(folder); read-only for the tests. build
// must not call Cached (nor a first Fixture()).
std::filesystem::path Cached(const std::string& name,
                             const std::function<void(const std::filesystem::path&)>& build);

// A fresh empty folder of this process (removed at exit unless BOPEVAL_KEEP_TEST_OUTPUT is
// set).
std::filesystem::path FreshDir(const std::string& name);

// Runs a command line; returns the exit code, stdout and stderr.
using test_support::CommandResult;
using test_support::RunCommand;

}  // namespace bopeval::testing

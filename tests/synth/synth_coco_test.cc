// WriteSynthCocoResults on the stored synth case (its GT files and masks): the same bytes as
// the results file bop_toolkit was run on (tests/data/coco/synth_case/results).
#include <gtest/gtest.h>

#include "dataset/coco.h"
#include "dataset/json_io.h"
#include "synth/synth.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
const fs::path kCase = fs::path(BOPEVAL_TEST_DATA) / "coco/synth_case";

TEST(SynthCoco, SameBytesAsTheStoredResults) {
  const test_support::TempDir tmp("synth_coco");
  const SynthCocoFile f = WriteSynthCocoResults(kCase, "synth", tmp.path());
  EXPECT_EQ(f.path.filename(), "synth_synth-test_coco.json");
  EXPECT_EQ(ReadFileText(f.path), ReadFileText(kCase / "results/synth_synth-test_coco.json"));
  EXPECT_GT(f.num_duplicates, 0);
  EXPECT_GT(f.num_false, 0);
  // A valid results file for both annotation types.
  EXPECT_TRUE(CheckCocoResults(f.path, {1, 2, 3, 4, 5, 6}, CocoAnnType::kSegm).empty());
  EXPECT_TRUE(CheckCocoResults(f.path, {1, 2, 3, 4, 5, 6}, CocoAnnType::kBbox).empty());
}

}  // namespace
}  // namespace bopeval

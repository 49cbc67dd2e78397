// `bopeval coco` end to end: bop_toolkit's scores file byte for byte, and bad input as one
// line, exit 2, nothing written.
#include <gtest/gtest.h>

#include <fstream>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kCocoData;

test_support::CommandResult Coco(const std::string& args) {
  return test_support::RunCommand(std::string(BOPEVAL_BINARY) + " coco " + args);
}

TEST(CocoCommand, WritesEvalBop22CocoScoresFile) {
  const test_support::TempDir tmp("coco_cli");
  const fs::path ds = kCocoData / "crowd_case";
  for (const std::string type : {"bbox", "segm"}) {
    const auto r = Coco("--datasets-path " + ds.string() + " --results " +
                        (ds / "results/hand_synth-test.json").string() +
                        " --obj-ids 1,2,3,4 --ann-type " + type + " --out " + tmp.path().string());
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string name = "scores_bop22_coco_" + type + ".json";
    EXPECT_EQ(ReadFileText(tmp / "hand_synth-test" / name), ReadFileText(ds / "reference" / name));
    EXPECT_NE(r.out.find("AR_large"), std::string::npos) << r.out;
  }
}

TEST(CocoCommand, BadResultsOneLineExit2NothingWritten) {
  const test_support::TempDir tmp("coco_cli_bad");
  const fs::path ds = kCocoData / "crowd_case";
  const fs::path bad = tmp / "hand_synth-test.json";
  std::ofstream(bad) << R"([{"scene_id": 1, "image_id": 0, "category_id": 7, "score": 0.5,
    "bbox": [1, 2, 3, 4]}, {"scene_id": 1}])";
  const auto r = Coco("--datasets-path " + ds.string() + " --results " + bad.string() +
                      " --obj-ids 1,2,3,4 --ann-type bbox --out " + (tmp / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: " + bad.string() +
                       ": field '/0/category_id': object 7 is not in the dataset\n");
  EXPECT_FALSE(fs::exists(tmp / "out"));
  const auto t = Coco("--datasets-path " + ds.string() + " --results " +
                      (ds / "results/hand_synth-test.json").string() + " --ann-type mask");
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.err.find("--ann-type: 'mask' is not bbox or segm"), std::string::npos) << t.err;
}

}  // namespace
}  // namespace bopeval

// The COCO RLE codec against pycocotools' own strings (tests/data/coco/rle_pycocotools.json,
// made by pycocotools' mask.encode / area / toBbox; its iou in tests/eval/coco_eval_test.cc) and
// the problems of bad results files.
#include "dataset/coco.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/input_error.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kCocoData;

Mask MaskOf(const Json& e) {
  if (e.contains("file")) return LoadMask(kCocoData / "synth_case" / e["file"].get<std::string>());
  Mask m;
  m.height = static_cast<int>(e["rows"].size());
  m.width = static_cast<int>(e["rows"][0].get<std::string>().size());
  for (const auto& row : e["rows"])
    for (char c : row.get<std::string>()) m.data.push_back(c == '1');
  return m;
}

TEST(CocoRle, EncodeDecodeMatchPycocotoolsStrings) {
  const Json ref = LoadJsonFile(kCocoData / "rle_pycocotools.json");
  int n = 0;
  for (const auto& e : ref["masks"]) {
    const std::string counts = e["counts"].get<std::string>();
    const int h = e["size"][0].get<int>(), w = e["size"][1].get<int>();
    auto decoded = RleFromString(counts, h, w);
    ASSERT_TRUE(decoded) << counts;
    EXPECT_EQ(RleLength(*decoded), long(h) * w);
    EXPECT_EQ(RleToString(*decoded), counts);  // string -> counts -> string
    EXPECT_EQ(RleArea(*decoded), e["area"].get<long>());
    const auto box = RleToBbox(*decoded);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(box[k], e["bbox"][k].get<double>()) << counts;
    if (e.contains("file") || e.contains("rows")) {
      const Mask m = MaskOf(e);
      const CocoRle enc = MaskToCocoRle(m);
      EXPECT_EQ(RleToString(enc), counts);  // mask -> string
      EXPECT_EQ(enc.counts, decoded->counts);
      EXPECT_EQ(CocoRleToMask(*decoded).data, m.data);  // string -> mask
      ++n;
    }
  }
  EXPECT_EQ(n, 11);
}

TEST(CocoRle, MalformedStrings) {
  EXPECT_FALSE(RleFromString("ab\x7f", 2, 2));  // outside '0'..'o'
  EXPECT_FALSE(RleFromString("P", 2, 2));       // 'P' has the continuation bit: cut
  EXPECT_TRUE(RleFromString("", 0, 0));
}

TEST(CocoResults, EveryProblemListed) {
  const test_support::TempDir tmp("coco_bad");
  const fs::path p = tmp / "bad_lmo-test.json";
  std::ofstream(p) << R"([
 {"scene_id": 1, "image_id": 0, "category_id": 1, "score": 0.5, "bbox": [1, 2, 3, 4], "time": 0.1},
 {"scene_id": "1", "image_id": 0.5, "category_id": 9, "score": "x", "bbox": [1, 2, 3]},
 {"scene_id": 1, "image_id": 0, "category_id": 2, "score": 0.5, "bbox": [1, 2, -3, 4], "time": 0.3},
 {"scene_id": 1, "image_id": 1, "category_id": 1, "score": 0.5,
  "segmentation": {"counts": "0", "size": [2, 2]}},
 {"scene_id": 1, "image_id": 1, "category_id": 1, "score": 0.5,
  "segmentation": {"counts": [1, 2], "size": [2]}},
 7,
 {"image_id": 1, "category_id": 1, "score": 0.5, "bbox": [0, 0, 1, 1], "time": "slow"}
])";
  const auto problems = CheckCocoResults(p, {1, 2, 3}, CocoAnnType::kBbox);
  std::vector<std::string> got;
  for (const auto& q : problems) got.push_back(q.Pointer() + ": " + q.message);
  const std::vector<std::string> want = {
      "/1/scene_id: not an integer",
      "/1/image_id: not an integer",
      "/1/category_id: object 9 is not in the dataset",
      "/1/score: not a finite number",
      "/1/bbox: not [x, y, w, h] with finite numbers and w, h >= 0",
      "/2/bbox: not [x, y, w, h] with finite numbers and w, h >= 0",
      "/2/time: 0.3 differs from 0.1 of element 0 (scene 1, image 0): the time must be the same "
      "for all results of an image",
      "/3/bbox: missing (needed for ann_type bbox)",
      "/3/segmentation/counts: the runs cover 0 pixels, size 2x2 has 4",
      "/4/bbox: missing (needed for ann_type bbox)",
      "/4/segmentation/size: not [height, width] with positive integers",
      "/5: not an object",
      "/6/scene_id: missing",
      "/6/time: not a finite number",
  };
  EXPECT_EQ(got, want);
  for (const auto& q : problems) EXPECT_EQ(q.file, p.string());
  // The reader stops at the first, as a one-line InputError.
  try {
    LoadCocoResults(p, {1, 2, 3}, CocoAnnType::kBbox);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": field '/1/scene_id': not an integer");
  }
}

TEST(CocoResults, WholeFileProblems) {
  const test_support::TempDir tmp("coco_bad2");
  std::ofstream(tmp / "a.json") << "[]";
  std::ofstream(tmp / "b.json") << "{\"a\": 1}";
  std::ofstream(tmp / "c.json") << "[\n{\"scene_id\": 1,,}]";
  EXPECT_EQ(CheckCocoResults(tmp / "a.json", {}).at(0).message, "empty results");
  EXPECT_EQ(CheckCocoResults(tmp / "b.json", {}).at(0).message, "not a JSON list of results");
  const auto c = CheckCocoResults(tmp / "c.json", {});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].line, 2);
  EXPECT_EQ(CheckCocoResults(tmp / "missing.json", {}).size(), 1u);
  // A valid file: nothing.
  std::ofstream(tmp / "d.json")
      << R"([{"scene_id": 1, "image_id": 0, "category_id": 1, "score": 1, "bbox": [0, 0, 1, 1],
  "segmentation": {"counts": "04", "size": [2, 2]}, "time": 0.5}])";
  EXPECT_TRUE(CheckCocoResults(tmp / "d.json", {1}, CocoAnnType::kSegm).empty());
}

}  // namespace
}  // namespace bopeval

// `bopeval coco` end to end: bop_toolkit's scores file byte for byte, and bad input as one
// line, exit 2, nothing written.
#include <gtest/gtest.h>

#include <fstream>

#include "dataset/image.h"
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

// A mask of another size than the dataset's images (QA: a 320x240 mask_visib in a 640x480
// dataset moved AP from 0.6121 to 0.5977), or a header asking for gigabytes (an RGB mask PNG
// saying 32768 x 32768 took 8.4 GB and 23 s): one line naming the file and the field, exit 2,
// from the header before any pixels are read.
TEST(CocoCommand, MaskOfAnotherSizeOneLineExit2) {
  const test_support::TempDir tmp("coco_cli_mask_size");
  const fs::path ds = tmp / "ds";
  fs::copy(kCocoData / "synth_case", ds, fs::copy_options::recursive);
  const fs::path mask = ds / "synth/test/000001/mask_visib/000000_000000.png";
  ASSERT_TRUE(fs::exists(mask));
  const std::string run = "--datasets-path " + ds.string() + " --results " +
                          (ds / "results/synth_synth-test_coco.json").string() +
                          " --ann-type segm --out " + (tmp / "out").string();
  Mask small{320, 240, std::vector<std::uint8_t>(320 * 240, 0)};
  small.data[5000] = 1;
  SaveMaskPng(mask, small);
  auto r = Coco(run);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: " + mask.string() +
                       ": field 'width': mask image header says 320x240: width is not the "
                       "dataset's image size 640x480\n");
  // An RGB PNG of a header only, saying 32768 x 32768 (45 bytes).
  const unsigned char huge[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0,   0, 0,    13,
                                'I',  'H', 'D', 'R', 0,    0,    0x80, 0,    0,   0, 0x80, 0,
                                8,    2,   0,   0,   0,    0,    0,    0,    0,   0, 0,    0,
                                0,    'I', 'E', 'N', 'D',  0xae, 0x42, 0x60, 0x82};
  std::string bytes(reinterpret_cast<const char*>(huge), sizeof huge);
  const std::string ihdr = bytes.substr(12, 17);
  std::uint32_t crc = 0xFFFFFFFFu;  // the IHDR chunk's CRC-32
  for (unsigned char b : ihdr) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc = ~crc;
  for (int i = 0; i < 4; ++i) bytes[29 + i] = static_cast<char>(crc >> (24 - 8 * i));
  WriteFileAtomic(mask, bytes);
  r = Coco(run);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bopeval: error: " + mask.string() +
                       ": field 'width': mask image header says 32768x32768: width is not the "
                       "dataset's image size 640x480\n");
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

}  // namespace
}  // namespace bopeval

// `bopeval check` (cli/check_command.cc) in-process through BopevalMain.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/command.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kTestData;

TEST(CheckCommand, RealSubmissionsPass) {
  for (const char* f : {"real_csv/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-"
                        "d42fc7f875d2.csv",
                        "golden/dev/results/synth_icmi-test.csv"}) {
    testing::internal::CaptureStdout();
    EXPECT_EQ(BopevalMain({"check", (kTestData / f).string()}), 0) << f;
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_NE(out.find(": OK: "), std::string::npos) << out;
  }
}

TEST(CheckCommand, ListsEveryProblemWithoutADatasetFolder) {
  const test_support::TempDir tmp("cli_check");
  const fs::path csv = tmp / "m_lmo-test.csv";
  std::ofstream(csv) << "scene_id,im_id,obj_id,score,R,t,time\n"
                     << "2,1,2,0.9,1 0 0 0 1 0 0 0 1,1 2 300,0.5\n"   // LM-O has no object 2
                     << "5,1,1,0.9,1 0 0 0 1 0 0 0 1,1 2 300,0.5\n"   // test scene is 2
                     << "2,3,1,0.9,0 0 0 0 1 0 0 0 1,1 2 300,0.5\n";  // not a rotation
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"check", csv.string()}), 2);
  std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find(":2: field 'obj_id': unknown object 2 (dataset 'lmo' has objects "
                     "1,5,6,8,9,10,11,12)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(":3: field 'scene_id': scene 5 is not in the split (scenes 2)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(":4: field 'R': not a rotation matrix"), std::string::npos) << out;
  EXPECT_NE(out.find("3 problems in 3 rows"), std::string::npos) << out;
  // --obj-ids replaces the table's list; --dataset another name flags the file name.
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"check", csv.string(), "--obj-ids", "1,2", "--dataset", "lm", "-q"}), 2);
  out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("names dataset 'lmo', not 'lm'"), std::string::npos) << out;
  EXPECT_EQ(out.find("unknown object"), std::string::npos) << out;
  EXPECT_EQ(out.find("problems in"), std::string::npos) << out;  // -q: the problems only
}

}  // namespace
}  // namespace bopeval

namespace bopeval {
namespace {

TEST(CheckCommand, CocoResultsEveryProblemListed) {
  const test_support::TempDir tmp("cli_check_coco");
  const fs::path good = tmp / "m_lmo-test.json";
  std::ofstream(good) << R"([{"scene_id": 2, "image_id": 3, "category_id": 1, "score": 0.9,
    "bbox": [1, 2, 30, 40], "time": 0.5}])";
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"check", good.string(), "--ann-type", "bbox"}), 0);
  std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("m_lmo-test.json: OK: 1 estimates, 1 images"), std::string::npos) << out;

  const fs::path bad = tmp / "m_lmo-test_bad.json";
  std::ofstream(bad) << R"([{"scene_id": 2, "image_id": 3, "category_id": 2, "score": 0.9,
    "bbox": [1, 2, -30, 40], "time": 0.5},
   {"scene_id": "2", "image_id": 3, "category_id": 1, "bbox": [1, 2, 3]}])";
  testing::internal::CaptureStdout();
  EXPECT_EQ(BopevalMain({"check", bad.string(), "--ann-type", "bbox", "-q"}), 2);
  out = testing::internal::GetCapturedStdout();
  // Object 2 is not LM-O's, a negative width, a string id, no score, three bbox values.
  for (const char* want : {"field '/0/category_id'", "field '/0/bbox'", "field '/1/scene_id'",
                           "field '/1/score'", "field '/1/bbox'"})
    EXPECT_NE(out.find(want), std::string::npos) << want << "\n" << out;
}

}  // namespace
}  // namespace bopeval

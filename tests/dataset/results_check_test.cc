#include "dataset/results_check.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace bopeval {
namespace {

const std::string kHeader = "scene_id,im_id,obj_id,score,R,t,time\n";
const std::string kI = "1 0 0 0 1 0 0 0 1";

std::vector<std::string> Lines(const ResultsCheckReport& r) {
  std::vector<std::string> out;
  for (const InputError& e : r.problems) out.push_back(e.what());
  return out;
}

TEST(ResultsCheck, ListsEveryProblemInLineOrder) {
  const std::string text = kHeader +                                    //
                           "2,1,1,0.9," + kI + ",1 2 300,0.5\n" +       // 2: fine
                           "2,1,1,0.9," + kI + ",1 2 300,0.5\n" +       // 3: repeats 2
                           "2,1,3,0.9," + kI + ",1 2 300,0.7\n" +       // 4: object, time
                           "x,1,nan,0.9,1 0 0 0 2 0 0 0 1,1 2,0.5\n" +  // 5: four fields
                           "3,4,5,0.5," + kI + ",1 2 3\n" +             // 6: six fields
                           "\n" +                                       // 7: blank
                           "2,-1,1,0.5," + kI + ",1 2 3,0.2\n";         // 8: negative im_id
  ResultsCheckOptions o;
  o.obj_ids = std::vector<int>{1, 5, 6, 8, 9, 10, 11, 12};
  o.scene_ids = std::vector<int>{2};
  o.dataset = "lmo";
  const ResultsCheckReport r = CheckResultsCsvText(text, "m_lmo-test.csv", o);
  const std::vector<std::string> expected = {
      "m_lmo-test.csv:3: repeats line 2 (the same scene, image, object and pose)",
      "m_lmo-test.csv:4: field 'obj_id': unknown object 3 (dataset 'lmo' has objects "
      "1,5,6,8,9,10,11,12)",
      "m_lmo-test.csv:4: field 'time': 0.7 s for scene 2 image 1, but line 2 gives 0.5 s (the "
      "time is per image; bop_toolkit allows 0.001 s)",
      "m_lmo-test.csv:5: field 'scene_id': 'x' is not an integer",
      "m_lmo-test.csv:5: field 'obj_id': 'nan' is not an integer",
      "m_lmo-test.csv:5: field 't': expected 3 space-separated numbers, found 2",
      "m_lmo-test.csv:5: field 'R': not a rotation matrix: max|R^T R - I| = 3, det = 2 "
      "(tolerance 0.02)",
      "m_lmo-test.csv:6: expected 7 comma-separated fields (scene_id,im_id,obj_id,score,R,t,time), "
      "found 6",
      "m_lmo-test.csv:7: blank line (bop_toolkit rejects the file)",
      "m_lmo-test.csv:8: field 'im_id': negative id -1",
  };
  EXPECT_EQ(Lines(r), expected);
  EXPECT_EQ(r.rows, 7);
  EXPECT_EQ(r.estimates, 1);  // only line 2
  EXPECT_EQ(r.images, 2);     // (2, 1) and (2, -1) among the parsed rows
}

TEST(ResultsCheck, FileNameSceneAndEmptyFile) {
  ResultsCheckOptions o;
  o.scene_ids = std::vector<int>{2};
  o.dataset = "lmo";
  const ResultsCheckReport r =
      CheckResultsCsvText(kHeader + "7,1,1,0.9," + kI + ",1 2 300,-1\n", "results.csv", o);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_EQ(r.problems[0].line(), 0);
  EXPECT_EQ(r.problems[0].field(), "file name");
  EXPECT_EQ(std::string(r.problems[1].what()),
            "results.csv:2: field 'scene_id': scene 7 is not in the split (scenes 2)");
  ASSERT_EQ(r.notes.size(), 1u);  // no times
  EXPECT_NE(r.notes[0].find("no row has a time"), std::string::npos);

  const ResultsCheckReport other = CheckResultsCsvText(kHeader, "m_ycbv-test.csv", o);
  EXPECT_EQ(Lines(other), (std::vector<std::string>{
                              "m_ycbv-test.csv: field 'file name': names dataset 'ycbv', not "
                              "'lmo' (--dataset)",
                              "m_ycbv-test.csv:1: no estimates (an empty or header-only results "
                              "file)"}));
}

TEST(ResultsCheck, AGoodFileHasNoProblems) {
  const ResultsCheckReport r = CheckResultsCsvText(
      kHeader + "2,1,1,0.9," + kI + ",1 2 300,0.5\n2,1,5,0.8," + kI + ",1 2 300,0.5004\n",
      "m_lmo-test.csv");
  EXPECT_TRUE(r.problems.empty()) << Lines(r).front();
  EXPECT_EQ(r.estimates, 2);
  EXPECT_EQ(r.images, 1);
  EXPECT_TRUE(r.notes.empty());
}

}  // namespace
}  // namespace bopeval

#include "eval/scores_stage.h"

#include <gtest/gtest.h>

namespace bopeval {
namespace {

// One image with two GT of object 1 (visib 0.9 and 0.5) and one of object 2.
DatasetData TinyDataset(int inst_count_obj1) {
  DatasetData d;
  d.params.name = "tiny";
  d.params.obj_ids = {1, 2};
  d.params.scene_ids = {1};
  d.models_info[1].diameter = 100;
  d.models_info[2].diameter = 50;
  SceneData sd;
  GtInstance g1, g2, g3;
  g1.obj_id = 1;
  g2.obj_id = 1;
  g3.obj_id = 2;
  sd.gt[0] = {g1, g2, g3};
  GtInfo i1, i2, i3;
  i1.visib_fract = 0.5;
  i2.visib_fract = 0.9;
  i3.visib_fract = 0.0;
  sd.gt_info[0] = {i1, i2, i3};
  d.scenes[1] = sd;
  d.targets = {{1, {{0, {{1, 0, 1, inst_count_obj1}, {1, 0, 2, 1}}}}}};
  return d;
}

TEST(GtValidity, MostVisibleInstCountPerObject) {
  const auto v = ComputeGtValidity(TinyDataset(1), {});
  EXPECT_EQ(v.at(1).at(0), (std::vector<bool>{false, true, true}));
  ScoresOptions o;
  o.visib_gt_min = 0.1;
  EXPECT_EQ(ComputeGtValidity(TinyDataset(1), o).at(1).at(0),
            (std::vector<bool>{true, true, false}));
}

TEST(Matching, GreedyByScoreLowestErrorStrict) {
  const DatasetData d = TinyDataset(2);
  const auto valid = ComputeGtValidity(d, {});
  ErrorSet set;
  set.type = ErrorType::kTe;  // no normalisation
  set.scene_order = {1};
  // Estimate A (score 0.9): errors 3 (gt0), 2 (gt1) -> takes gt1.
  // Estimate B (score 0.8): errors 4 (gt0), 1 (gt1) -> gt1 taken, gets gt0.
  // Estimate C (score 0.95) for obj 2: error exactly at threshold -> no match.
  set.scenes[1] = {
      {1, 0, 1, 0, 0.9, {{0, {3.0}, 0.5}, {1, {2.0}, 0.9}}},
      {1, 0, 1, 1, 0.8, {{0, {4.0}, 0.5}, {1, {1.0}, 0.9}}},
      {1, 0, 2, 0, 0.95, {{2, {5.0}, 0.0}}},
  };
  const auto m = MatchErrors(set, d, valid, {5.0}, -1);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[1].est_id, 0);
  EXPECT_EQ(m[0].est_id, 1);
  EXPECT_EQ(m[2].est_id, -1);
  EXPECT_DOUBLE_EQ(m[0].error_norm[0], 4.0 / 5.0);
  const auto s = CalcLocalizationScores(m, d, -1);
  EXPECT_EQ(s.targets_count, 3);
  EXPECT_EQ(s.tp_count, 2);
  EXPECT_DOUBLE_EQ(s.recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.obj_recalls.at(1), 1.0);
  EXPECT_DOUBLE_EQ(s.obj_recalls.at(2), 0.0);
}

}  // namespace
}  // namespace bopeval

#include "dataset/targets.h"

#include <gtest/gtest.h>

namespace bopeval {
namespace {

TEST(Targets, OrganizedInFirstAppearanceOrderWithOverwrite) {
  std::vector<Target> t = {{2, 5, 1, 1}, {1, 3, 4, 2}, {2, 5, 3, 1}, {2, 4, 1, 1}, {2, 5, 1, 3}};
  const auto org = OrganizeTargets(t);
  ASSERT_EQ(org.size(), 2u);
  EXPECT_EQ(org[0].scene_id, 2);
  ASSERT_EQ(org[0].images.size(), 2u);
  EXPECT_EQ(org[0].images[0].im_id, 5);
  ASSERT_EQ(org[0].images[0].objects.size(), 2u);
  EXPECT_EQ(org[0].images[0].objects[0].obj_id, 1);
  EXPECT_EQ(org[0].images[0].objects[0].inst_count, 3);  // later entry overwrote
  EXPECT_EQ(org[1].scene_id, 1);
}

}  // namespace
}  // namespace bopeval

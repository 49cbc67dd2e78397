#include "core/numeric.h"

#include <gtest/gtest.h>

namespace bopeval {
namespace {

TEST(NumpyPairwiseSum, BlockStructure) {
  // n < 8: sequential.
  std::vector<double> a = {1e16, 1.0, -1e16};
  EXPECT_EQ(NumpyPairwiseSum(a.data(), a.size()), 0.0);
  // 8 <= n: eight interleaved partial sums, so 1e16 + 1.0 pairs differently.
  std::vector<double> b = {1e16, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1e16};
  // s0 = 1e16, s1..s7 = 1; ((s0+s1)+(s2+s3)) = 1e16+2 ; ((s4+s5)+(s6+s7)) = 4
  // -> 1e16 + 6 (exact: 1e16 + 2 is representable), then -1e16 -> 6.
  EXPECT_EQ(NumpyPairwiseSum(b.data(), b.size()), 6.0);
  // Sequential would give 1e16+1 = 1e16 (rounded) ... -> 6 only pairwise.
  std::vector<double> tenth(10, 0.1);
  EXPECT_EQ(NumpyMean(tenth), 0.1);  // np.mean([0.1] * 10); Python sum gives 0.999.../10
}

}  // namespace
}  // namespace bopeval

#include "core/numeric.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

TEST(NumpySum, BlocksOf8192FromZero) {
  // numpy 1.24: np.sum(np.full(10000, 0.1)) == 1000.0000000000002 (np.mean 0.10000000000000002):
  // 0.0 + pairwise(first 8192) + pairwise(last 1808). The whole-array pairwise split that
  // bopeval used before (halves of 5000) gives 999.9999999999999.
  const std::vector<double> tenth(10000, 0.1);
  EXPECT_EQ(NumpySum(tenth.data(), tenth.size()), 1000.0000000000002);
  EXPECT_EQ(NumpyMean(tenth), 0.10000000000000002);
  EXPECT_EQ(NumpyPairwiseSum(tenth.data(), tenth.size()), 999.9999999999999);
  EXPECT_EQ(NumpySum(tenth.data(), tenth.size()), (0.0 + NumpyPairwiseSum(tenth.data(), 8192)) +
                                                      NumpyPairwiseSum(tenth.data() + 8192, 1808));
  // Up to 8192 values np.sum is the pairwise kernel itself; nothing is empty-summed to -0.0.
  for (std::size_t n : {1u, 7u, 8u, 128u, 129u, 8191u, 8192u})
    EXPECT_EQ(NumpySum(tenth.data(), n), NumpyPairwiseSum(tenth.data(), n)) << n;
  EXPECT_EQ(NumpySum(tenth.data(), 0), 0.0);
  EXPECT_FALSE(std::signbit(NumpySum(tenth.data(), 0)));
  const std::vector<double> negative_zeros(9000, -0.0);
  EXPECT_FALSE(std::signbit(NumpySum(negative_zeros.data(), negative_zeros.size())));  // numpy: 0.0
  EXPECT_TRUE(std::isnan(NumpyMean({})));
}

// The generator of tests/data/numpy_sum/generate.py: splitmix64(seed), u in [0, 1) from the
// top 53 bits, times one of eight scales (mixed magnitudes and signs).
std::vector<double> Gen(std::uint64_t seed, std::size_t n) {
  static const double kScales[8] = {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3, -1.0};
  std::vector<double> out;
  out.reserve(n);
  std::uint64_t s = seed;
  for (std::size_t i = 0; i < n; ++i) {
    s += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    out.push_back(static_cast<double>(z >> 11) * 0x1p-53 * kScales[z & 7]);
  }
  return out;
}

// tests/data/numpy_sum/sums.txt: numpy 1.24.2's np.sum and np.mean (hex floats) of
// contiguous, strided (a[::2]) and boolean-masked (a[a > 0]) float64 arrays of 1 ... 100000
// values, around 8, 128, 8192, 8193, 16385 and 100000. Column 6 marks the cases where
// bopeval's former NumpyMean (whole-array pairwise split, no 8192-value blocks) differed
// from numpy, e.g. "contiguous 9000": numpy 0x1.34910293e4b69p+19; "strided 13130" (the size
// of pycocotools' 13,130-value precision array that put COCO AP_medium 1 ulp off).
TEST(NumpySum, EqualsNumpyOnContiguousStridedAndMaskedArrays) {
  std::ifstream in(std::string(BOPEVAL_TEST_DATA) + "/numpy_sum/sums.txt");
  ASSERT_TRUE(in.good());
  std::string line;
  int cases = 0, old_differs = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string kind, sum_hex, mean_hex;
    std::size_t n = 0, n_summed = 0;
    int old = 0;
    ASSERT_TRUE(ls >> kind >> n >> n_summed >> sum_hex >> mean_hex >> old) << line;
    std::vector<double> a;
    if (kind == "contiguous") {
      a = Gen(1, n);
    } else if (kind == "strided") {
      const std::vector<double> x = Gen(2, 2 * n);
      for (std::size_t i = 0; i < x.size(); i += 2) a.push_back(x[i]);
    } else if (kind == "masked") {
      for (double x : Gen(3, n))
        if (x > 0) a.push_back(x);
    } else {
      FAIL() << "unknown kind: " << line;
    }
    ASSERT_EQ(a.size(), n_summed) << line;
    const double sum = std::strtod(sum_hex.c_str(), nullptr);
    const double mean = std::strtod(mean_hex.c_str(), nullptr);
    EXPECT_EQ(NumpySum(a.data(), a.size()), sum) << line;
    EXPECT_EQ(NumpyMean(a), mean) << line;
    // The old order really differs there: the data can tell the two apart.
    if (old) {
      EXPECT_NE(NumpyPairwiseSum(a.data(), a.size()), sum) << line;
      ++old_differs;
    } else {
      EXPECT_EQ(NumpyPairwiseSum(a.data(), a.size()), sum) << line;
    }
    ++cases;
  }
  EXPECT_EQ(cases, 96);
  EXPECT_GE(old_differs, 10);
}

}  // namespace
}  // namespace bopeval

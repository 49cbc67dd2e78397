// numpy-compatible reductions, for bit-exact means (spec §5.6).
#pragma once

#include <cstddef>
#include <vector>

namespace bopeval {

// numpy's pairwise summation of a contiguous float64 array.
double NumpyPairwiseSum(const double* a, std::size_t n);
// np.mean: pairwise sum / n (NaN for n = 0, as numpy).
double NumpyMean(const std::vector<double>& v);

}  // namespace bopeval

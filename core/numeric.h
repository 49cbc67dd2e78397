// numpy-compatible reductions, for bit-exact means (spec §5.6).
#pragma once

#include <cstddef>
#include <vector>

namespace bopeval {

// numpy's pairwise_sum kernel (loops_utils.h.src) over n float64 values: < 8 values
// sequentially from 0.0, <= 128 with 8 accumulators, above that split in halves (multiples
// of 8). It equals np.sum only for n <= 8192: use NumpySum for np.sum / np.add.reduce.
double NumpyPairwiseSum(const double* a, std::size_t n);
// np.sum / np.add.reduce of a 1-D float64 array, bit for bit (numpy 1.24, default
// np.getbufsize() = 8192): the result starts at add's identity 0.0 (not a copy of a[0]) and
// the iterator hands the add loop blocks of at most 8192 values, each pairwise-summed and
// added to the result in order: ((0.0 + pw(a[0:8192])) + pw(a[8192:16384])) + ...
// Contiguous, strided (a[::2]) and boolean-masked (a[mask], a copy) arrays all reduce this
// way; pass the selected values in order.
double NumpySum(const double* a, std::size_t n);
// np.mean: NumpySum / n (NaN for n = 0, as numpy).
double NumpyMean(const std::vector<double>& v);

}  // namespace bopeval

#include "core/numeric.h"

#include <algorithm>
#include <limits>

namespace bopeval {

namespace {
// numpy's reduction buffer (NPY_BUFSIZE, np.getbufsize()): the most values one call of the
// add loop, and so one pairwise sum, sees.
constexpr std::size_t kNumpyBufferSize = 8192;
}  // namespace

double NumpyPairwiseSum(const double* a, std::size_t n) {
  if (n < 8) {
    double res = 0.0;  // numpy starts from -0.0 only for empty reductions; 0.0 is equal here
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    }
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return NumpyPairwiseSum(a, n2) + NumpyPairwiseSum(a + n2, n - n2);
}

double NumpySum(const double* a, std::size_t n) {
  double out = 0.0;  // add's identity, as np.add.reduce without initial= (-0.0 sums to 0.0)
  for (std::size_t i = 0; i < n; i += kNumpyBufferSize)
    out += NumpyPairwiseSum(a + i, std::min(kNumpyBufferSize, n - i));
  return out;
}

double NumpyMean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return NumpySum(v.data(), v.size()) / static_cast<double>(v.size());
}

}  // namespace bopeval

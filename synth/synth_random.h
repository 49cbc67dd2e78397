// Portable random numbers for the synthetic dataset generator.
//
// std::mt19937_64 is fully specified by the standard, but the standard distributions
// (std::uniform_real_distribution, std::normal_distribution, std::shuffle, ...) are
// implementation-defined. SynthRng builds every variate from the raw 64-bit words with fixed
// formulas (uniform from the top 53 bits, integers by rejection, normals by Box-Muller), so a
// seed gives the same numbers with every standard library. (Box-Muller calls std::log,
// std::cos and std::sin; glibc's are correctly rounded in practice.)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

namespace bopeval {

// Shared by the generator's files.
inline constexpr double kSynthMinVisibFract = 0.1;  // BOP'19 targets: at least 10 % visible

// Stream tags of StreamSeed, one list for every generator file so that no two streams share a
// tag.
enum SynthStreamTag : std::uint64_t {
  kSceneStream = 1,
  kLayoutStream = 2,
  kDepthNoiseStream = 3,
  kAppearanceStream = 4,
  kTableStream = 5,
  kPredictionStream = 11,
  kShuffleStream = 12,
  kDetectionStream = 13,
};

// Rounding to a fixed number of decimals, as the generator writes its numbers.
inline double RoundDecimals6(double v) { return std::round(v * 1e6) / 1e6; }

// splitmix64 finaliser: a well-mixed 64-bit function of x.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Seed of an independent stream: a hash of the base seed and up to three integers
// (e.g. a stream tag, scene id and image id).
inline std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                                std::uint64_t c = 0) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ SplitMix64(a + 0x1234567ull));
  h = SplitMix64(h ^ SplitMix64(b + 0x89ABCDEull));
  h = SplitMix64(h ^ SplitMix64(c + 0xF012345ull));
  return h;
}

class SynthRng {
 public:
  explicit SynthRng(std::uint64_t seed) : gen_(seed) {}

  std::uint64_t Bits() { return gen_(); }

  // [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  bool Bernoulli(double p) { return Uniform() < p; }

  // Integer in [lo, hi] (inclusive), unbiased (rejection sampling).
  int UniformInt(int lo, int hi) {
    if (hi <= lo) return lo;
    const std::uint64_t range = static_cast<std::uint64_t>(hi - lo) + 1;
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    std::uint64_t x;
    do {
      x = gen_();
    } while (x >= limit);
    return lo + static_cast<int>(x % range);
  }

  // Standard normal, Box-Muller (the second value of each pair is kept for the next call).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // (Uniform(x_lo, x_hi), Uniform(y_lo, y_hi), Uniform(z_lo, z_hi)), z drawn first, then y,
  // then x. C++ leaves the order of function arguments unspecified; the generator's streams
  // were fixed by GCC's order (right to left) and are drawn that way explicitly, in separate
  // statements, so that every compiler gives the same dataset.
  Eigen::Vector3d Vector3dRightToLeft(double x_lo, double x_hi, double y_lo, double y_hi,
                                      double z_lo, double z_hi) {
    const double z = Uniform(z_lo, z_hi);
    const double y = Uniform(y_lo, y_hi);
    const double x = Uniform(x_lo, x_hi);
    return Eigen::Vector3d(x, y, z);
  }

  // Uniform direction on the unit sphere.
  Eigen::Vector3d UnitVector() {
    while (true) {
      const double z = Normal(), y = Normal(), x = Normal();  // z first: see Vector3dRightToLeft
      const Eigen::Vector3d v(x, y, z);
      const double n = v.norm();
      if (n > 1e-9) return v / n;
    }
  }

  // Uniformly distributed rotation (normalised Gaussian quaternion).
  Eigen::Matrix3d Rotation() {
    while (true) {
      const double z = Normal(), y = Normal(), x = Normal(), w = Normal();  // z first, as above
      Eigen::Quaterniond q(w, x, y, z);
      const double n = q.norm();
      if (n > 1e-9) {
        q.coeffs() /= n;
        return q.toRotationMatrix();
      }
    }
  }

  // Fisher-Yates shuffle with UniformInt.
  template <typename T>
  void Shuffle(std::vector<T>* v) {
    for (int i = static_cast<int>(v->size()) - 1; i > 0; --i) {
      const int j = UniformInt(0, i);
      std::swap((*v)[i], (*v)[j]);
    }
  }

  // Index drawn with probability proportional to weights[i] (weights >= 0, sum > 0).
  int Choose(const std::vector<double>& weights) {
    double total = 0.0;
    for (double w : weights) total += w;
    double u = Uniform() * total;
    for (size_t i = 0; i < weights.size(); ++i) {
      if (u < weights[i]) return static_cast<int>(i);
      u -= weights[i];
    }
    return static_cast<int>(weights.size()) - 1;
  }

 private:
  std::mt19937_64 gen_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace bopeval

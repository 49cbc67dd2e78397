#include "model_runner/mrcnet/so3_grid.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bopeval {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;

int InplaneCount(int n_side) {
  const int npix = 12 * n_side * n_side;
  return static_cast<int>(std::floor(std::sqrt(kPi * npix)));
}

}  // namespace

So3Grid::So3Grid(int n_side) : n_side_(n_side), num_inplane_(InplaneCount(n_side)) {
  if (n_side < 1) throw std::invalid_argument("So3Grid: n_side must be >= 1");
  const double ns = n_side;
  std::vector<double> cap_theta, cap_phi, belt_theta, belt_phi;
  // North polar cap, rings i = 1 .. Nside - 1, 4 i pixels each.
  for (int i = 1; i < n_side; ++i) {
    const double z = 1.0 - static_cast<double>(i) * i / (3.0 * ns * ns);
    for (int j = 1; j <= 4 * i; ++j) {
      cap_theta.push_back(std::acos(z));
      cap_phi.push_back(kPi / (2.0 * i) * (j - 0.5));
    }
  }
  // North belt, rings i = Nside .. 2 Nside - 1, 4 Nside pixels each.
  for (int i = n_side; i < 2 * n_side; ++i) {
    const double z = 4.0 / 3.0 - 2.0 * i / (3.0 * ns);
    const int s = (i - n_side + 1) % 2;
    for (int j = 1; j <= 4 * n_side; ++j) {
      belt_theta.push_back(std::acos(z));
      belt_phi.push_back(kPi / (2.0 * ns) * (j - s / 2.0));
    }
  }
  auto append = [&](const std::vector<double>& th, const std::vector<double>& ph, bool mirror) {
    for (size_t q = 0; q < th.size(); ++q) {
      theta_.push_back(mirror ? kPi - th[q] : th[q]);
      phi_.push_back(ph[q]);
    }
  };
  append(cap_theta, cap_phi, false);
  append(cap_theta, cap_phi, true);
  append(belt_theta, belt_phi, false);
  append(belt_theta, belt_phi, true);
  // Equator ring i = 2 Nside.
  const int s0 = (n_side + 1) % 2;
  for (int j = 1; j <= 4 * n_side; ++j) {
    theta_.push_back(kPi / 2.0);
    phi_.push_back(kPi / (2.0 * ns) * (j - s0 / 2.0));
  }
}

int So3Grid::NsideForBins(int num_bins) {
  for (int n = 1; n <= 64; ++n) {
    const long k = 12L * n * n * InplaneCount(n);
    if (k == num_bins) return n;
    if (k > num_bins) break;
  }
  throw std::invalid_argument("no HEALPix x Hopf grid has " + std::to_string(num_bins) +
                              " rotation bins (MRC-Net uses 576, 1944 or 4608)");
}

double So3Grid::psi(int m) const { return m * 2.0 * kPi / num_inplane_; }

Eigen::Vector4d So3Grid::Quaternion(int k) const {
  if (k < 0 || k >= num_bins()) throw std::out_of_range("So3Grid: bin out of range");
  const int npix = num_sphere_points();
  const int m = k / npix, p = k % npix;
  const double th = theta_[p], ph = phi_[p], ps = psi(m);
  Eigen::Vector4d q(std::cos(th / 2) * std::cos(ps / 2), std::sin(th / 2) * std::sin(ph - ps / 2),
                    std::sin(th / 2) * std::cos(ph - ps / 2), std::cos(th / 2) * std::sin(ps / 2));
  return q / q.norm();
}

Eigen::Matrix3d So3Grid::Rotation(int k) const { return QuaternionToRotation(Quaternion(k)); }

Eigen::Matrix3d QuaternionToRotation(const Eigen::Vector4d& wxyz) {
  const Eigen::Vector4d q = wxyz / wxyz.norm();
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

}  // namespace bopeval

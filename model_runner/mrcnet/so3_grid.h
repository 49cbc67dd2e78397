// The SO(3) rotation bins of MRC-Net (spec data_specs/mrcnet_inference.md §4): HEALPix
// sphere points x Hopf-fibration in-plane angles (Yershova et al. 2010), in the official bin
// order (in-plane angle outer, sphere point inner; custom HEALPix ring order with mirrored
// halves).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace bopeval {

class So3Grid {
 public:
  // n_side >= 1. Nside 2, 3, 4 give K = 576, 1944, 4608.
  explicit So3Grid(int n_side);

  // Nside for a bin count (576 -> 2, 1944 -> 3, 4608 -> 4, any 12 Nside^2 floor(sqrt(pi 12
  // Nside^2))); throws std::invalid_argument when no Nside in [1, 64] gives num_bins.
  static int NsideForBins(int num_bins);

  int n_side() const { return n_side_; }
  int num_sphere_points() const { return static_cast<int>(theta_.size()); }  // Npix
  int num_inplane() const { return num_inplane_; }                           // n1
  int num_bins() const { return num_sphere_points() * num_inplane_; }        // K

  // Sphere point p (HEALPix RING pixel centre, official order): polar angle theta, azimuth phi.
  double theta(int p) const { return theta_[p]; }
  double phi(int p) const { return phi_[p]; }
  // In-plane angle psi_m = m 2 pi / n1.
  double psi(int m) const;

  // Unit quaternion (w, x, y, z) of bin k = m Npix + p.
  Eigen::Vector4d Quaternion(int k) const;
  // Rotation matrix (Hamilton convention) of bin k.
  Eigen::Matrix3d Rotation(int k) const;

 private:
  int n_side_;
  int num_inplane_;
  std::vector<double> theta_, phi_;
};

// Hamilton rotation matrix of a quaternion (w, x, y, z); normalised first.
Eigen::Matrix3d QuaternionToRotation(const Eigen::Vector4d& wxyz);

}  // namespace bopeval

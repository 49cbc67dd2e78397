// Geometry pieces of the MRC-Net runner against hand-computed values (spec §2, §4, §5, §6).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "dataset/json_io.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/rotation6d.h"
#include "model_runner/mrcnet/site.h"
#include "model_runner/mrcnet/so3_grid.h"

namespace bopeval {
namespace {

constexpr double kPi = 3.141592653589793;

double AngleDeg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const double c = std::clamp(((A.transpose() * B).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

TEST(So3Grid, BinCounts) {
  EXPECT_EQ(So3Grid(2).num_bins(), 576);
  EXPECT_EQ(So3Grid(3).num_bins(), 1944);
  EXPECT_EQ(So3Grid(4).num_bins(), 4608);
  EXPECT_EQ(So3Grid(2).num_sphere_points(), 48);
  EXPECT_EQ(So3Grid(2).num_inplane(), 12);
  EXPECT_EQ(So3Grid(3).num_inplane(), 18);
  EXPECT_EQ(So3Grid(4).num_inplane(), 24);
  EXPECT_EQ(So3Grid::NsideForBins(576), 2);
  EXPECT_EQ(So3Grid::NsideForBins(1944), 3);
  EXPECT_EQ(So3Grid::NsideForBins(4608), 4);
  EXPECT_THROW(So3Grid::NsideForBins(1000), std::invalid_argument);
}

TEST(So3Grid, OfficialOrderFirstBins) {
  const So3Grid g(4);
  // Bin 0: first north-cap pixel (i = 1, j = 1): z = 1 - 1/48, phi = pi/4; psi = 0.
  const double th = std::acos(1.0 - 1.0 / 48.0), ph = kPi / 4;
  EXPECT_NEAR(g.theta(0), th, 1e-15);
  EXPECT_NEAR(g.phi(0), ph, 1e-15);
  const Eigen::Vector4d q0 = g.Quaternion(0);
  EXPECT_NEAR(q0[0], std::cos(th / 2), 1e-15);
  EXPECT_NEAR(q0[1], std::sin(th / 2) * std::sin(ph), 1e-15);
  EXPECT_NEAR(q0[2], std::sin(th / 2) * std::cos(ph), 1e-15);
  EXPECT_NEAR(q0[3], 0.0, 1e-15);
  // Cap has 4 (1 + 2 + 3) = 24 pixels; pixel 24 is pixel 0 mirrored to the south.
  EXPECT_NEAR(g.theta(24), kPi - th, 1e-15);
  EXPECT_NEAR(g.phi(24), ph, 1e-15);
  // North belt starts at 48: ring i = 4: z = 4/3 - 8/12 = 2/3, s = 1: phi = pi/8 (1 - 1/2).
  EXPECT_NEAR(std::cos(g.theta(48)), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(g.phi(48), kPi / 8 * 0.5, 1e-15);
  // Ring i = 5 (s = 0): phi = pi/8 j.
  EXPECT_NEAR(g.phi(48 + 16), kPi / 8, 1e-15);
  // Equator last: 16 pixels, s = (4 + 1) % 2 = 1.
  EXPECT_NEAR(g.theta(191), kPi / 2, 1e-15);
  EXPECT_NEAR(g.phi(176), kPi / 8 * 0.5, 1e-15);
  // k = m Npix + p: bin 192 = point 0 with psi = 15 deg.
  const Eigen::Vector4d q = g.Quaternion(192);
  const double ps = 2 * kPi / 24;
  EXPECT_NEAR(q[0], std::cos(th / 2) * std::cos(ps / 2), 1e-15);
  EXPECT_NEAR(q[3], std::cos(th / 2) * std::sin(ps / 2), 1e-15);
  EXPECT_NEAR(q[1], std::sin(th / 2) * std::sin(ph - ps / 2), 1e-15);
}

TEST(So3Grid, SpherePointsAreHealpixRingCentres) {
  for (int ns : {2, 3, 4}) {
    const So3Grid g(ns);
    std::multiset<long> zs;
    for (int p = 0; p < g.num_sphere_points(); ++p)
      zs.insert(std::lround(std::cos(g.theta(p)) * 3 * ns * ns * 1000));
    // HEALPix RING: rings of 4i (cap) / 4 Nside (belt) pixels at the ring z values.
    for (int i = 1; i < 4 * ns; ++i) {
      const int count = i < ns ? 4 * i : i > 3 * ns ? 4 * (4 * ns - i) : 4 * ns;
      double z = i < ns       ? 1.0 - double(i) * i / (3.0 * ns * ns)
                 : i > 3 * ns ? -(1.0 - double(4 * ns - i) * (4 * ns - i) / (3.0 * ns * ns))
                              : 4.0 / 3.0 - 2.0 * i / (3.0 * ns);
      EXPECT_EQ(zs.count(std::lround(z * 3 * ns * ns * 1000)), static_cast<size_t>(count))
          << "Nside " << ns << " ring " << i;
    }
  }
}

TEST(So3Grid, NearestNeighbourSpacing) {
  // In-plane neighbours are exactly 360 / n1 apart: 30, 20, 15 degrees.
  for (auto [ns, deg] : {std::pair{2, 30.0}, {3, 20.0}, {4, 15.0}}) {
    const So3Grid g(ns);
    const int npix = g.num_sphere_points();
    for (int p : {0, 5, npix - 1}) {
      EXPECT_NEAR(AngleDeg(g.Rotation(p), g.Rotation(npix + p)), deg, 1e-9);
      EXPECT_NEAR(AngleDeg(g.Rotation(p), g.Rotation(npix * (g.num_inplane() - 1) + p)), deg, 1e-9);
    }
  }
  // Every rotation appears once (no duplicate bins).
  const So3Grid g(2);
  for (int a = 0; a < g.num_bins(); a += 7)
    for (int b = a + 1; b < g.num_bins(); ++b) ASSERT_GT(AngleDeg(g.Rotation(a), g.Rotation(b)), 1);
}

TEST(So3Grid, RotationsAreRotations) {
  const So3Grid g(3);
  for (int k = 0; k < g.num_bins(); k += 97) {
    const Eigen::Matrix3d R = g.Rotation(k);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    const Eigen::Vector4d q = g.Quaternion(k);
    const Eigen::Quaterniond e(q[0], q[1], q[2], q[3]);
    EXPECT_LT((e.toRotationMatrix() - R).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(So3Grid, MatchesPythonGrid) {
  // export_mrcnet.py --fixture: bins 0, 1, Npix, Npix + 5, K - 1 of the Python grid.
  const Json j =
      LoadJsonFile(std::string(BOPEVAL_TEST_DATA) + "/mrcnet_fixture/so3_grid_samples.json");
  for (int ns : {2, 3, 4}) {
    const So3Grid g(ns);
    const int npix = g.num_sphere_points();
    const int bins[] = {0, 1, npix, npix + 5, g.num_bins() - 1};
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector4d q = g.Quaternion(bins[i]);
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(q[c], j[std::to_string(ns)][i][c].get<double>(), 1e-12) << ns << " " << i;
    }
  }
}

TEST(Site, DepthRangesAndBins) {
  EXPECT_DOUBLE_EQ(DepthRangeForDataset("tless").near, 0.05);
  EXPECT_DOUBLE_EQ(DepthRangeForDataset("tless").far, 1.70);
  EXPECT_DOUBLE_EQ(DepthRangeForDataset("itodd").far, 1.85);
  EXPECT_DOUBLE_EQ(DepthRangeForDataset("ycbv").near, 0.03);
  EXPECT_DOUBLE_EQ(DepthRangeForDataset("lmo").far, 2.15);
  EXPECT_THROW(DepthRangeForDataset("hb"), std::invalid_argument);
  const DepthRange lmo = DepthRangeForDataset("lmo");
  EXPECT_NEAR(DepthBinCentre(0, lmo), 0.01 + 0.5 * 2.14 / 1000, 1e-15);
  EXPECT_NEAR(DepthBinCentre(999, lmo), 2.15 - 0.5 * 2.14 / 1000, 1e-15);
  EXPECT_NEAR(XyCellCentre(0).x(), -0.5 + 0.5 / 64, 1e-15);
  EXPECT_NEAR(XyCellCentre(0).y(), -0.5 + 0.5 / 64, 1e-15);
  // Cell 64 * 10 + 3: row 10, col 3.
  EXPECT_NEAR(XyCellCentre(643).x(), 3.5 / 64 - 0.5, 1e-15);
  EXPECT_NEAR(XyCellCentre(643).y(), 10.5 / 64 - 0.5, 1e-15);
}

TEST(Site, EncodeDecode) {
  Eigen::Matrix3d K_roi;
  K_roi << 1000, 0, 120, 0, 1010, 140, 0, 0, 1;
  const Eigen::Vector3d t(30, -20, 800);
  const Eigen::Vector3d tau = EncodeSite(t, K_roi);
  // u = 1000 * 30 / 800 + 120 = 157.5; tau_x = (157.5 - 128) / 256.
  EXPECT_NEAR(tau.x(), (157.5 - 128) / 256, 1e-15);
  EXPECT_NEAR(tau.y(), (1010 * -20.0 / 800 + 140 - 128) / 256, 1e-15);
  EXPECT_NEAR(tau.z(), 0.8, 1e-15);  // t_z / fx_roi
  EXPECT_LT((DecodeSite(tau, K_roi) - t).norm(), 1e-12);
}

TEST(Crop, BoxAndSquareBoxMapExample) {
  // bbox [100.7, 50.2, 60.9, 60.3]: x1 = 100, x2 = int(161.6) = 161, y1 = 50, y2 = 110.
  const CropBox b = MakeCropBox({100.7, 50.2, 60.9, 60.3}, 640, 480);
  EXPECT_DOUBLE_EQ(b.centre.x(), 130.5);
  EXPECT_DOUBLE_EQ(b.centre.y(), 80.0);
  EXPECT_DOUBLE_EQ(b.side, 1.5 * 61);
  EXPECT_NEAR(b.box_loc[0], 0.5 - 61 / (2 * 91.5), 1e-15);
  EXPECT_NEAR(b.box_loc[3], 0.5 + 60 / (2 * 91.5), 1e-15);
  // Spec §2.4 example: a square box -> box_loc long side [1/6, 5/6] -> dilated [1/12, 11/12]
  // -> pixels [21, 235).
  const CropBox sq = MakeCropBox({10, 10, 60, 60}, 640, 480);
  EXPECT_NEAR(sq.box_loc[0], 1.0 / 6, 1e-15);
  EXPECT_NEAR(sq.box_loc[2], 5.0 / 6, 1e-15);
  const BoxMapRect r = BoxMapFromNormalisedBox(sq.box_loc);
  EXPECT_EQ(r.x0, 21);
  EXPECT_EQ(r.x1, 235);
  EXPECT_EQ(r.y0, 21);
  EXPECT_EQ(r.y1, 235);
  const std::vector<float> map = RasterizeBoxMap(r);
  EXPECT_EQ(map[21 * 256 + 21], 1.0f);
  EXPECT_EQ(map[234 * 256 + 234], 1.0f);
  EXPECT_EQ(map[235 * 256 + 100], 0.0f);
  EXPECT_EQ(map[100 * 256 + 20], 0.0f);
  // All negative -> empty.
  EXPECT_TRUE(BoxMapFromNormalisedBox({-1, -1, -1, -1}).empty());
  // Crop side is not clamped to the image.
  EXPECT_DOUBLE_EQ(MakeCropBox({0, 0, 600, 100}, 640, 480).side, 900.0);
}

TEST(Crop, RotatedBoxSwapsWidthAndHeight) {
  const std::array<double, 4> loc{0.3, 0.4, 0.7, 0.6};  // w 0.4, h 0.2
  const auto r1 = RotateBoxLoc(loc, InplaneRotation(1));
  EXPECT_NEAR(r1[0], 0.4, 1e-7);
  EXPECT_NEAR(r1[2], 0.6, 1e-7);
  EXPECT_NEAR(r1[1], 0.3, 1e-7);
  EXPECT_NEAR(r1[3], 0.7, 1e-7);
  const auto r2 = RotateBoxLoc(loc, InplaneRotation(2));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r2[i], loc[i], 1e-7);
  // Dilation uses the size before dilation: x 0.3 - 0.125 * 0.4 = 0.25 -> 64.
  const BoxMapRect m = BoxMapFromNormalisedBox(loc);
  EXPECT_EQ(m.x0, 64);
  EXPECT_EQ(m.x1, 192);
  EXPECT_EQ(m.y0, static_cast<int>(std::nearbyint(256 * (0.4 - 0.025))));
  // Ties round to even: 0.5 * 256 ... x = 2.5 / 256 -> 2.
  EXPECT_EQ(BoxMapFromNormalisedBox({2.5 / 256, 0, 2.5 / 256 + 1e-9, 0.5}, 0.0).x0, 2);
}

TEST(Crop, SilhouetteBox) {
  std::vector<std::uint8_t> mask(256 * 256, 0);
  mask[100 * 256 + 50] = 1;
  mask[140 * 256 + 90] = 1;
  const BoxMapRect r = BoxMapFromSilhouette(mask);
  // (50/256, 100/256, 90/256, 140/256), dilated by 0.125 * 40/256 -> 45, 95, 95, 145.
  EXPECT_EQ(r.x0, 45);
  EXPECT_EQ(r.y0, 95);
  EXPECT_EQ(r.x1, 95);
  EXPECT_EQ(r.y1, 145);
  EXPECT_TRUE(BoxMapFromSilhouette(std::vector<std::uint8_t>(256 * 256, 0)).empty());
}

TEST(Crop, GeometryAndIntrinsics) {
  Eigen::Matrix3d K;
  K << 572.4114, 0, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  const CropBox b = MakeCropBox({300.7, 200.2, 71.9, 52.4}, 640, 480);
  const CropGeometry g0 = MakeCropGeometry(b, K, 0);
  const double r = 256 / b.side;
  EXPECT_NEAR(g0.K_roi(0, 0), r * K(0, 0), 1e-9);
  EXPECT_NEAR(g0.K_roi(1, 1), r * K(1, 1), 1e-9);
  EXPECT_NEAR(g0.K_roi(0, 2), r * (K(0, 2) - b.centre.x() + b.side / 2), 1e-9);
  // Crop 0: the box centre maps to the crop centre (128, 128).
  const Eigen::Vector2d cc = g0.crop_from_image * Eigen::Vector3d(b.centre.x(), b.centre.y(), 1);
  EXPECT_NEAR(cc.x(), 128, 1e-9);
  EXPECT_NEAR(cc.y(), 128, 1e-9);
  // Crop 1: T_rot = K Rz K^-1 fixes the principal point; the rotated centre maps to (128, 128).
  const CropGeometry g1 = MakeCropGeometry(b, K, 1);
  const Eigen::Vector3d pp = g1.rotated_image_from_image * Eigen::Vector3d(K(0, 2), K(1, 2), 1);
  EXPECT_NEAR(pp.x(), K(0, 2), 1e-9);
  EXPECT_NEAR(pp.y(), K(1, 2), 1e-9);
  const Eigen::Vector2d c1 = g1.crop_from_image * Eigen::Vector3d(b.centre.x(), b.centre.y(), 1);
  EXPECT_NEAR(c1.x(), 128, 1e-9);
  EXPECT_NEAR(c1.y(), 128, 1e-9);
  // A 3D point seen by the virtual camera (Rz X) projects with K_roi where M maps its image.
  const Eigen::Vector3d X(25, -14, 700);
  const Eigen::Vector3d x_img = K * X;
  const Eigen::Vector2d via_warp = g1.crop_from_image * (x_img / x_img.z());
  const Eigen::Vector3d x_roi = g1.K_roi * (g1.rotated_cam_from_cam * X);
  // Equal up to rounding also for fx != fy: measured max 1.42e-13 px.
  EXPECT_NEAR(via_warp.x(), x_roi.x() / x_roi.z(), 2.5e-13);
  EXPECT_NEAR(via_warp.y(), x_roi.y() / x_roi.z(), 2.5e-13);
  // fov: official = (c' - c) / f, training = (c' - pp) / f.
  const Eigen::Vector3d f0 = FovVector(g0, b, K, FovMode::kOfficial);
  EXPECT_NEAR(f0.x(), 0.0, 1e-15);  // K I K^-1 c = c up to rounding
  EXPECT_NEAR(f0.y(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(f0.z(), b.side / K(0, 0));
  const Eigen::Vector3d ft = FovVector(g0, b, K, FovMode::kTraining);
  EXPECT_NEAR(ft.x(), (b.centre.x() - K(0, 2)) / K(0, 0), 1e-15);
  const Eigen::Vector3d f1 = FovVector(g1, b, K, FovMode::kOfficial);
  EXPECT_NEAR(f1.x(), (g1.rotated_centre.x() - b.centre.x()) / K(0, 0), 1e-15);
}

TEST(Crop, WarpBilinearZeroOutside) {
  FloatImage img;
  img.width = 4;
  img.height = 3;
  img.channels = 1;
  img.data = {0, 1, 2, 3, 10, 11, 12, 13, 20, 21, 22, 23};
  // Identity-like map with a half-pixel shift: crop(p) = image(p + (0.5, 0.5)).
  Eigen::Matrix<double, 2, 3> M;
  M << 1, 0, -0.5, 0, 1, -0.5;
  const std::vector<float> out = WarpCropChw(img, M, 5);
  EXPECT_FLOAT_EQ(out[0], (0 + 1 + 10 + 11) / 4.0f);
  EXPECT_FLOAT_EQ(out[1 * 5 + 2], (12 + 13 + 22 + 23) / 4.0f);
  // (3.5, 0.5): right neighbours outside count as zero.
  EXPECT_FLOAT_EQ(out[3], (3 + 13) / 4.0f);
  EXPECT_FLOAT_EQ(out[4 * 5 + 4], 0.0f);
}

TEST(Rotation6d, ColumnsAndComposition) {
  const Eigen::Matrix3d I = Rotation6dToMatrix({2, 0, 0, 0.3, 5, 0});
  EXPECT_LT((I - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  // a = (0, 1, 0), b = (-1, 0, 0): x = e_y, z = e_y x (-e_x) = e_z, y = z x x = -e_x.
  const Eigen::Matrix3d R = Rotation6dToMatrix({0, 1, 0, -1, 0, 0});
  Eigen::Matrix3d E;
  E << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((R - E).cwiseAbs().maxCoeff(), 1e-15);
  // Left multiplication onto the bin rotation; undo the in-plane rotation with Rz^T.
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  EXPECT_LT((ComposeResidualRotation(R, R0) - E * R0).cwiseAbs().maxCoeff(), 1e-15);
  const Pose rotated_cam_from_model{InplaneRotation(1) * R0,
                                    InplaneRotation(1) * Eigen::Vector3d(1, 2, 3)};
  const Pose cam_from_model = UndoInplaneRotation(InplaneRotation(1), rotated_cam_from_model);
  EXPECT_LT((cam_from_model.R - R0).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((cam_from_model.t - Eigen::Vector3d(1, 2, 3)).norm(), 1e-6);
}

}  // namespace
}  // namespace bopeval

#include "render/renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>
#include <vector>

#include "dataset/model.h"
#include "dataset/scene.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

using test_support::kGoldenIcmi;

Eigen::Matrix3d MakeK(double fx, double fy, double cx, double cy) {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

ObjectModel MakeModel(int obj_id, const std::vector<Eigen::Vector3d>& verts,
                      const std::vector<Eigen::Vector3i>& faces) {
  ObjectModel m;
  m.obj_id = obj_id;
  m.vertices.resize(3, static_cast<long>(verts.size()));
  for (size_t i = 0; i < verts.size(); ++i) m.vertices.col(static_cast<long>(i)) = verts[i];
  m.faces.resize(3, static_cast<long>(faces.size()));
  for (size_t i = 0; i < faces.size(); ++i) m.faces.col(static_cast<long>(i)) = faces[i];
  return m;
}

// Axis-aligned cube of side 2h centred at the origin, faces wound counter-clockwise seen
// from outside.
ObjectModel MakeCube(int obj_id, double h) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  }
  // Quads (outward CCW) split into two triangles.
  const int quads[6][4] = {{0, 2, 3, 1},   // z = -h, normal -z
                           {4, 5, 7, 6},   // z = +h
                           {0, 1, 5, 4},   // y = -h
                           {2, 6, 7, 3},   // y = +h
                           {0, 4, 6, 2},   // x = -h
                           {1, 3, 7, 5}};  // x = +h
  std::vector<Eigen::Vector3i> f;
  for (const auto& q : quads) {
    f.emplace_back(q[0], q[1], q[2]);
    f.emplace_back(q[0], q[2], q[3]);
  }
  return MakeModel(obj_id, v, f);
}

// A single triangle, far larger than the view, on the plane z = z0 + slope * x (model frame).
ObjectModel MakeBigTriangle(int obj_id, double z0, double slope) {
  const double s = 1e5;
  auto p = [&](double x, double y) { return Eigen::Vector3d(x, y, z0 + slope * x); };
  return MakeModel(obj_id, {p(-s, -s), p(s, -s), p(0, s)}, {Eigen::Vector3i(0, 1, 2)});
}

constexpr int kW = 640, kH = 480;

TEST(Renderer, PlaneDepthIsAnalyticZEverywhere) {
  Renderer ren;
  ren.AddModel(MakeBigTriangle(1, 500.0, 0.0));
  ren.AddModel(MakeBigTriangle(2, 500.0, 0.2));
  const Eigen::Matrix3d K = MakeK(572.0, 573.0, 325.3, 242.1);
  const PinholeCamera cam = PinholeCamera::FromK(K, kW, kH);
  const RenderResult flat = ren.Render(1, Pose{}, cam);
  const RenderResult tilted = ren.Render(2, Pose{}, cam);
  ASSERT_EQ(flat.depth.width, kW);
  ASSERT_EQ(flat.depth.height, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      ASSERT_EQ(flat.depth.at(x, y), 500.0f) << x << "," << y;
      // Z = 500 + 0.2 X with X = a Z, a = (x + 0.5 - cx) / fx: Z = 500 / (1 - 0.2 a).
      const double a = (x + 0.5 - K(0, 2)) / K(0, 0);
      const float expected = static_cast<float>(500.0 / (1.0 - 0.2 * a));
      ASSERT_NEAR(tilted.depth.at(x, y), expected, 1e-4) << x << "," << y;
    }
  }
  EXPECT_EQ(flat.hit_box.x0, 0);
  EXPECT_EQ(flat.hit_box.y0, 0);
  EXPECT_EQ(flat.hit_box.x1, kW);
  EXPECT_EQ(flat.hit_box.y1, kH);
}

TEST(Renderer, PixelCentreConvention) {
  // A square at Z = 1000 with fx = fy = 1000: image u = X + cx, v = Y + cy. Its edges lie at
  // u = 320.3 and 330.7, v = 240.2 and 245.9: pixel c is covered iff c + 0.5 is inside.
  const double cx = 320.0, cy = 240.0;
  const Eigen::Matrix3d K = MakeK(1000.0, 1000.0, cx, cy);
  const double x0 = 0.3, x1 = 10.7, y0 = 0.2, y1 = 5.9, z = 1000.0;
  Renderer ren;
  ren.AddModel(MakeModel(7,
                         {Eigen::Vector3d(x0, y0, z), Eigen::Vector3d(x1, y0, z),
                          Eigen::Vector3d(x1, y1, z), Eigen::Vector3d(x0, y1, z)},
                         {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)}));
  const RenderResult r = ren.Render(7, Pose{}, PinholeCamera::FromK(K, kW, kH));
  long hits = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 320 && x <= 330 && y >= 240 && y <= 245;
      if (inside) {
        ASSERT_EQ(r.depth.at(x, y), 1000.0f) << x << "," << y;
        ++hits;
      } else {
        ASSERT_EQ(r.depth.at(x, y), 0.0f) << x << "," << y;
      }
    }
  }
  EXPECT_EQ(hits, 11 * 6);
  EXPECT_EQ(r.hit_box.x0, 320);
  EXPECT_EQ(r.hit_box.x1, 331);
  EXPECT_EQ(r.hit_box.y0, 240);
  EXPECT_EQ(r.hit_box.y1, 246);
  // Rays were cast only around the square (plus margin), not over the image.
  EXPECT_LE(r.cast_box.area(), 15 * 10);
}

// Entry and exit of the ray s * d (camera frame) through the cube |p|_inf <= h posed by R, t.
bool SlabHit(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double h, const Eigen::Vector3d& d,
             double* s_in, double* margin) {
  const Eigen::Vector3d o = -R.transpose() * t;
  const Eigen::Vector3d dm = R.transpose() * d;
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 3; ++k) {
    const double a = (-h - o[k]) / dm[k], b = (h - o[k]) / dm[k];
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  *s_in = lo;
  // How far the entry point is from the entry face's border (mm); negative = miss.
  const Eigen::Vector3d p = o + lo * dm;
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double dist_to_face = h - std::abs(p[k]);
    if (dist_to_face > 1e-9) m = std::min(m, dist_to_face);
  }
  *margin = lo <= hi ? m : -(lo - hi) * dm.norm();
  return lo <= hi && lo > 0;
}

TEST(Renderer, RotatedCubeMatchesSlabIntersection) {
  const double h = 50.0;
  Renderer ren;
  ren.AddModel(MakeCube(3, h));
  const Eigen::Matrix3d K = MakeK(600.0, 610.0, 319.5, 239.5);
  // pi / 6.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5235987755982988, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d t(12.0, -7.0, 600.0);
  const RenderResult r = ren.Render(3, {R, t}, PinholeCamera::FromK(K, kW, kH),
                                    RenderOptions{.output_mask = true, .output_normals = true});
  long checked_hits = 0, checked_misses = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const Eigen::Vector3d d((x + 0.5 - K(0, 2)) / K(0, 0), (y + 0.5 - K(1, 2)) / K(1, 1), 1.0);
      double s_in = 0, margin = 0;
      const bool hit = SlabHit(R, t, h, d, &s_in, &margin);
      if (std::abs(margin) < 0.05) continue;  // too close to an edge to decide
      if (hit) {
        // Measured max 3.05e-5: the float rounding of the exact depth (half an ulp at 512-1024).
        ASSERT_NEAR(r.depth.at(x, y), s_in, 6.1e-5) << x << "," << y;
        ASSERT_EQ(r.mask.data[static_cast<size_t>(y) * kW + x], 1);
        ++checked_hits;
      } else {
        ASSERT_EQ(r.depth.at(x, y), 0.0f) << x << "," << y;
        ++checked_misses;
      }
    }
  }
  EXPECT_GT(checked_hits, 10000);
  EXPECT_GT(checked_misses, 100000);
  // The principal ray (pixel 320, 240 sampled at cx, cy) hits the front face z = -h of the
  // cube; its outward normal (0, 0, -1) in the camera frame is R * (0, 0, -1).
  const Eigen::Vector3f n = r.normals[static_cast<size_t>(240) * kW + 320];
  const Eigen::Vector3d expected_n = R * Eigen::Vector3d(0, 0, -1);
  // Measured max 1.1e-8 (float normal).
  EXPECT_NEAR(n.x(), expected_n.x(), 2.2e-8);
  EXPECT_NEAR(n.y(), expected_n.y(), 2.2e-8);
  EXPECT_NEAR(n.z(), expected_n.z(), 2.2e-8);
  EXPECT_EQ(r.normals[0], Eigen::Vector3f::Zero());  // background
}

TEST(Renderer, CubeFrontFaceDepth) {
  Renderer ren;
  ren.AddModel(MakeCube(3, 50.0));
  const Eigen::Matrix3d K = MakeK(560.0, 560.0, 319.5, 239.5);
  const DepthImage d =
      ren.RenderDepth(3, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 600)}, K, kW, kH);
  EXPECT_EQ(d.at(320, 240), 550.0f);
  EXPECT_EQ(d.at(0, 0), 0.0f);
  // Front face spans u in cx +- 560 * 50 / 550 = [268.59, 370.41]; pixel c is sampled at
  // c + 0.5, so columns 269..369 are covered (the side faces project inside that range).
  EXPECT_EQ(d.at(269, 240), 550.0f);
  EXPECT_EQ(d.at(268, 240), 0.0f);
  EXPECT_EQ(d.at(369, 240), 550.0f);
  EXPECT_EQ(d.at(370, 240), 0.0f);
  EXPECT_EQ(d.at(320, 189), 550.0f);
  EXPECT_EQ(d.at(320, 188), 0.0f);
}

class IcmiRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int obj_id = 1; obj_id <= 6; ++obj_id) {
      char name[32];
      std::snprintf(name, sizeof(name), "obj_%06d.ply", obj_id);
      ren_.AddModel(LoadPlyModel(kGoldenIcmi / "models_eval" / name, obj_id));
    }
    for (int scene_id = 1; scene_id <= 4; ++scene_id) {
      char dir[16];
      std::snprintf(dir, sizeof(dir), "%06d", scene_id);
      const SceneGt gt = LoadSceneGt(kGoldenIcmi / "test" / dir / "scene_gt.json");
      const SceneCamera cams = LoadSceneCamera(kGoldenIcmi / "test" / dir / "scene_camera.json");
      const SceneGtInfo info = LoadSceneGtInfo(kGoldenIcmi / "test" / dir / "scene_gt_info.json");
      for (const auto& [im_id, insts] : gt) {
        for (size_t k = 0; k < insts.size(); ++k)
          poses_.push_back({insts[k], cams.at(im_id).K, info.at(im_id).at(k)});
      }
    }
  }
  struct PosedGt {
    GtInstance gt;
    Eigen::Matrix3d K;
    GtInfo ref_info;  // bop_toolkit's scene_gt_info.json entry
  };
  Renderer ren_;
  std::vector<PosedGt> poses_;
};

TEST_F(IcmiRenderTest, BoxRestrictionPacketsAndThreadsDoNotChangeTheImage) {
  ASSERT_GT(poses_.size(), 40u);
  for (const PosedGt& p : poses_) {
    const PinholeCamera cam = PinholeCamera::FromK(p.K, kW, kH);
    const RenderResult ref = ren_.Render(p.gt.obj_id, p.gt.cam_from_model, cam,
                                         RenderOptions{.restrict_to_box = false, .packets = false});
    const RenderResult boxed = ren_.Render(p.gt.obj_id, p.gt.cam_from_model, cam);
    const RenderResult par =
        ren_.Render(p.gt.obj_id, p.gt.cam_from_model, cam, RenderOptions{.parallel = true});
    ASSERT_EQ(ref.depth.data, boxed.depth.data);
    ASSERT_EQ(ref.depth.data, par.depth.data);
    // The patch holds the same values for the cast box only.
    const DepthPatch patch = ren_.RenderPatch(p.gt.obj_id, p.gt.cam_from_model, cam);
    EXPECT_EQ(patch.box.x0, boxed.cast_box.x0);
    EXPECT_EQ(patch.box.y1, boxed.cast_box.y1);
    EXPECT_EQ(patch.depth.data.size(), static_cast<size_t>(boxed.cast_box.area()));
    EXPECT_EQ(patch.hit_box.x0, boxed.hit_box.x0);
    EXPECT_EQ(patch.hit_box.y0, boxed.hit_box.y0);
    EXPECT_EQ(patch.hit_box.x1, boxed.hit_box.x1);
    EXPECT_EQ(patch.hit_box.y1, boxed.hit_box.y1);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) ASSERT_EQ(patch.at(x, y), ref.depth.at(x, y));
    }
    EXPECT_LT(boxed.cast_box.area(), ref.cast_box.area());
    // The hit box is tight and inside the cast box.
    EXPECT_EQ(ref.hit_box.x0, boxed.hit_box.x0);
    EXPECT_EQ(ref.hit_box.y1, boxed.hit_box.y1);
    EXPECT_EQ(boxed.hit_box.Intersection(boxed.cast_box).area(), boxed.hit_box.area());
    long n = 0;
    for (float v : ref.depth.data) n += v > 0.0f;
    EXPECT_GT(n, 0);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const bool in_box = x >= boxed.hit_box.x0 && x < boxed.hit_box.x1 &&
                            y >= boxed.hit_box.y0 && y < boxed.hit_box.y1;
        if (!in_box) {
          ASSERT_EQ(ref.depth.at(x, y), 0.0f);
        }
      }
    }
  }
}

TEST_F(IcmiRenderTest, ConcurrentRendersAreDeterministic) {
  std::vector<DepthImage> serial;
  for (const PosedGt& p : poses_) {
    serial.push_back(ren_.RenderDepth(p.gt.obj_id, p.gt.cam_from_model, p.K, kW, kH));
  }
  std::vector<DepthImage> threaded(poses_.size());
  std::vector<std::thread> threads;
  const int num_threads = 4;
  for (int k = 0; k < num_threads; ++k) {
    threads.emplace_back([&, k] {
      for (size_t i = k; i < poses_.size(); i += num_threads) {
        const PosedGt& p = poses_[i];
        threaded[i] = ren_.RenderDepth(p.gt.obj_id, p.gt.cam_from_model, p.K, kW, kH,
                                       RenderOptions{.parallel = (i % 2 == 0)});
      }
    });
  }
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < poses_.size(); ++i) ASSERT_EQ(serial[i].data, threaded[i].data) << i;
}

TEST_F(IcmiRenderTest, LargeCanvasCropEqualsImageRender) {
  double max_rel = 0.0;
  int inside = 0, truncated = 0;
  for (const PosedGt& p : poses_) {
    const DepthImage img = ren_.RenderDepth(p.gt.obj_id, p.gt.cam_from_model, p.K, kW, kH);
    const DepthImage large =
        ren_.RenderDepth(p.gt.obj_id, p.gt.cam_from_model, p.K, kW, kH, 3 * kW, 3 * kH);
    ASSERT_EQ(large.width, 3 * kW);
    ASSERT_EQ(large.height, 3 * kH);
    long in = 0, all = 0;
    for (int y = 0; y < 3 * kH; ++y) {
      for (int x = 0; x < 3 * kW; ++x) {
        const float v = large.at(x, y);
        all += v > 0.0f;
        const bool inside = x >= kW && x < 2 * kW && y >= kH && y < 2 * kH;
        if (inside) {
          ASSERT_EQ(v, img.at(x - kW, y - kH));
          in += v > 0.0f;
        }
      }
    }
    // bop_toolkit's calc_gt_info.py renders on the same 3x canvas: px_count_all is `all`.
    const GtInfo& r = p.ref_info;
    const double rel = std::abs(static_cast<double>(all - r.px_count_all)) / r.px_count_all;
    max_rel = std::max(max_rel, rel);
    EXPECT_LE(rel, 8e-4);  // measured max 4.4e-4 (Embree vs vispy at the silhouette edge)
    // An object well inside the image has no pixel outside it; a truncated one has (its box
    // bbox_obj = [x, y, x_max - x, y_max - y] leaves the image by 2 px or more).
    const auto& b = r.bbox_obj;
    const int margin = std::min({b[0], b[1], kW - 1 - (b[0] + b[2]), kH - 1 - (b[1] + b[3])});
    if (margin >= 1) {
      EXPECT_EQ(all, in);
    }
    if (margin <= -2) {
      EXPECT_GT(all, in);
    }
    inside += margin >= 1;
    truncated += margin <= -2;
  }
  std::printf("large canvas: max |all - px_count_all| / px_count_all %.3g\n", max_rel);
  EXPECT_EQ(inside, 59);
  EXPECT_EQ(truncated, 10);
}

TEST(Renderer, TruncatedObjectCountsOutsideTheImageOnTheCanvas) {
  Renderer ren;
  ren.AddModel(MakeCube(3, 50.0));
  const Eigen::Matrix3d K = MakeK(572.0, 572.0, 319.5, 239.5);
  // Cube centre projects to u = 319.5 + 572 * 330 / 600 = 634.1: half outside the image.
  const Eigen::Vector3d t(330.0, 0.0, 600.0);
  const DepthImage img = ren.RenderDepth(3, Pose{Eigen::Matrix3d::Identity(), t}, K, kW, kH);
  const DepthImage large =
      ren.RenderDepth(3, Pose{Eigen::Matrix3d::Identity(), t}, K, kW, kH, 3 * kW, 3 * kH);
  long n_img = 0, n_large = 0;
  for (float v : img.data) n_img += v > 0.0f;
  for (float v : large.data) n_large += v > 0.0f;
  // Front face: about 104 x 104 pixels, u in [610.7, 714.7]: most of it is outside.
  EXPECT_GT(n_img, 0);
  EXPECT_GT(n_large, n_img + 40 * 104);
  EXPECT_EQ(large.at(2 * kW + 5, kH + 240), 550.0f);  // image column 645, row 240
}

TEST(Renderer, BehindCameraFallsBackToFullImageAndBadInputs) {
  Renderer ren;
  ren.AddModel(MakeCube(3, 50.0));
  const Eigen::Matrix3d K = MakeK(572.0, 572.0, 319.5, 239.5);
  const PinholeCamera cam = PinholeCamera::FromK(K, kW, kH);
  // Camera inside the cube: every ray hits the cube from inside (Z > 0 everywhere visible).
  const RenderResult inside =
      ren.Render(3, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 10)}, cam);
  EXPECT_EQ(inside.cast_box.area(), static_cast<long>(kW) * kH);
  EXPECT_EQ(inside.depth.at(320, 240), 60.0f);  // back face z = +50 at camera Z 60
  // Entirely behind the camera: nothing.
  const RenderResult behind =
      ren.Render(3, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -500)}, cam);
  EXPECT_TRUE(behind.hit_box.empty());
  for (float v : behind.depth.data) ASSERT_EQ(v, 0.0f);
  // NaN pose: empty image of the right size.
  const RenderResult nan =
      ren.Render(3,
                 Pose{Eigen::Matrix3d::Identity(),
                      Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 600)},
                 cam);
  ASSERT_EQ(nan.depth.data.size(), static_cast<size_t>(kW) * kH);
  for (float v : nan.depth.data) ASSERT_EQ(v, 0.0f);
  EXPECT_THROW(ren.Render(99, Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 600)}, cam),
               std::out_of_range);
  ObjectModel bad = MakeCube(4, 1.0);
  bad.faces(0, 0) = 8;
  EXPECT_THROW(ren.AddModel(bad), std::invalid_argument);
}

}  // namespace
}  // namespace bopeval

// The synthetic dataset generator (synth/synth.h, synth/procedural_mesh.h,
// dataset/bop_writers.h, cli/synth_command.h): mesh geometry and symmetries, the files it
// writes, determinism, and that the evaluation scores its predictions.
#include "synth/synth.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "cli/command.h"
#include "cli/synth_command.h"
#include "dataset/bop_writers.h"
#include "dataset/detections.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/results_csv.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "eval/bop19.h"
#include "eval/eval_data.h"
#include "metrics/pose_error.h"
#include "render/renderer.h"
#include "symmetry/symmetry.h"
#include "synth/procedural_mesh.h"
#include "synth/synth_random.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using Points = Eigen::Matrix<double, 3, Eigen::Dynamic>;
constexpr double kPi = std::numbers::pi;

// Per-process temporary root (ctest runs every test in its own process, possibly in
// parallel), removed at exit.
const fs::path& TempRoot() {
  static const test_support::TempDir root("synth_test");
  return root.path();
}

fs::path TempDir(const std::string& name) {
  const fs::path p = TempRoot() / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Relative path -> bytes of every file under root.
std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = ReadAll(e.path());
  }
  return out;
}

// Nearest-neighbour distance from every point of `query` to the set `pts` (points sorted
// by x, searched in an x window); returns the maximum, +inf when some point has no
// neighbour within `window`.
double MaxNearestDistance(const Points& query, const Points& pts, double window = 1e-3) {
  std::vector<std::pair<double, int>> xs(pts.cols());
  for (Eigen::Index i = 0; i < pts.cols(); ++i) xs[i] = {pts(0, i), static_cast<int>(i)};
  std::sort(xs.begin(), xs.end());
  double worst = 0.0;
  for (Eigen::Index q = 0; q < query.cols(); ++q) {
    const Eigen::Vector3d p = query.col(q);
    double best = std::numeric_limits<double>::infinity();
    auto it = std::lower_bound(xs.begin(), xs.end(), std::make_pair(p.x() - window, -1));
    for (; it != xs.end() && it->first <= p.x() + window; ++it) {
      best = std::min(best, (pts.col(it->second) - p).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

// Mean nearest-neighbour distance (brute force), for "clearly not a symmetry".
double MeanNearestDistance(const Points& query, const Points& pts) {
  double sum = 0.0;
  for (Eigen::Index q = 0; q < query.cols(); ++q) {
    sum += std::sqrt((pts.colwise() - query.col(q)).colwise().squaredNorm().minCoeff());
  }
  return sum / static_cast<double>(query.cols());
}

Points Apply(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Points& p) {
  return (R * p).colwise() + t;
}

// A dataset with its predictions and detections, written once per test process.
struct SynthFixture {
  fs::path root;
  SynthDatasetInfo info;
  SynthPredictionFiles pred;
  SynthDetectionFile det;
};

const SynthFixture& DefaultDataset() {
  static const SynthFixture f = [] {
    SynthFixture x;
    x.root = TempDir("default");
    x.info = WriteSynthDataset(x.root, "synth", SynthOptions{});
    x.pred = WriteSynthPredictions(x.root, "synth", x.root / "results");
    x.det = WriteSynthDetections(x.root, "synth", x.root / "detections");
    return x;
  }();
  return f;
}

// 2 scenes x 3 images, predictions with more of every kind of error (cheaper than the
// default for the tests that check files rather than counts).
const SynthFixture& SmallDataset() {
  static const SynthFixture f = [] {
    SynthFixture x;
    x.root = TempDir("small");
    SynthOptions o;
    o.num_scenes = 2;
    o.images_per_scene = 3;
    x.info = WriteSynthDataset(x.root, "synth", o);
    SynthPredictionOptions po;
    po.gross_prob = 0.25;
    po.duplicate_prob = 0.3;
    po.symmetric_prob = 0.8;
    po.miss_prob = 0.2;
    po.fp_absent_prob = 0.7;
    po.fp_present_prob = 0.7;
    x.pred = WriteSynthPredictions(x.root, "synth", x.root / "results", po);
    SynthDetectionOptions dopt;
    dopt.false_per_image = 0.7;
    x.det = WriteSynthDetections(x.root, "synth", x.root / "detections", dopt);
    return x;
  }();
  return f;
}

fs::path SceneDir(const SynthFixture& f, int scene_id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", scene_id);
  return f.info.dataset_dir / "test" / buf;
}

// ---------------------------------------------------------------------------------------
// Random numbers

TEST(SynthRng, FixedFormulasGiveKnownValues) {
  // SynthRng is mt19937_64 seeded with its seed as is, so datasets are the same on every
  // platform: the standard ([rand.predef]) fixes the 10000th output for the default seed 5489
  // to 9981545732273789042. Uniform() keeps the top 53 bits of the next output.
  SynthRng g(5489);
  for (int i = 0; i < 9999; ++i) g.Bits();
  EXPECT_EQ(g.Bits(), 9981545732273789042ull);
  SynthRng h(5489);
  for (int i = 0; i < 9999; ++i) h.Bits();
  EXPECT_EQ(h.Uniform(), static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
  SynthRng a(7), b(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_EQ(u, b.Uniform());
    const int k = a.UniformInt(-3, 4);
    EXPECT_GE(k, -3);
    EXPECT_LE(k, 4);
    EXPECT_EQ(k, b.UniformInt(-3, 4));
  }
  // Normal: moments of 200k samples.
  SynthRng n(11);
  double s = 0, s2 = 0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double x = n.Normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / N, 0.0, 0.01);
  EXPECT_NEAR(s2 / N, 1.0, 0.01);
  const Eigen::Matrix3d R = n.Rotation();
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NE(StreamSeed(1, 2, 3, 4), StreamSeed(1, 2, 4, 3));
}

// ---------------------------------------------------------------------------------------
// Meshes

class SynthObjects : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { objects_ = new std::vector<SynthObject>(MakeSynthObjects(8)); }
  static void TearDownTestSuite() {
    delete objects_;
    objects_ = nullptr;
  }
  static std::vector<SynthObject>* objects_;
};
std::vector<SynthObject>* SynthObjects::objects_ = nullptr;

TEST_F(SynthObjects, SizesAndKinds) {
  ASSERT_EQ(objects_->size(), 8u);
  const SynthShape kinds[6] = {SynthShape::kCup,   SynthShape::kBox, SynthShape::kBracket,
                               SynthShape::kStone, SynthShape::kMug, SynthShape::kCylinder};
  for (const SynthObject& o : *objects_) {
    EXPECT_EQ(o.shape, kinds[(o.obj_id - 1) % 6]);
    EXPECT_GE(o.model.vertices.cols(), 900) << o.obj_id;
    EXPECT_LE(o.model.vertices.cols(), 3000) << o.obj_id;
    EXPECT_GT(o.info.diameter, 80.0);
    EXPECT_LT(o.info.diameter, 200.0);
  }
  EXPECT_EQ(SynthSymmetricObjIds(6), (std::vector<int>{1, 2, 6}));
  EXPECT_EQ(SynthSymmetricObjIds(8), (std::vector<int>{1, 2, 6, 7, 8}));
  // Repeated kinds are larger copies.
  EXPECT_NEAR((*objects_)[6].info.diameter / (*objects_)[0].info.diameter, 1.25, 1e-6);
}

TEST_F(SynthObjects, DiameterIsTheBruteForceMaxDistanceAndBoxIsTight) {
  for (const SynthObject& o : *objects_) {
    const Points& v = o.model.vertices;
    // bop_toolkit's misc.calc_pts_diameter: sqrt of the max of (dx^2 + dy^2) + dz^2.
    double best = 0.0;
    for (Eigen::Index i = 0; i < v.cols(); ++i) {
      for (Eigen::Index j = i; j < v.cols(); ++j) {
        const Eigen::Vector3d d = v.col(i) - v.col(j);
        best = std::max(best, d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
      }
    }
    EXPECT_EQ(o.info.diameter, std::sqrt(best)) << o.obj_id;
    double eigen_best = 0.0;
    for (Eigen::Index i = 0; i < v.cols(); ++i)
      eigen_best = std::max(eigen_best, (v.colwise() - v.col(i)).colwise().norm().maxCoeff());
    EXPECT_NEAR(o.info.diameter, eigen_best, 1e-12 * eigen_best);
    EXPECT_EQ(o.info.min, Eigen::Vector3d(v.rowwise().minCoeff())) << o.obj_id;
    EXPECT_EQ(o.info.size, Eigen::Vector3d(v.rowwise().maxCoeff() - v.rowwise().minCoeff()));
  }
}

TEST_F(SynthObjects, ClosedAndOutwardOriented) {
  for (const SynthObject& o : *objects_) {
    // Every directed edge once, and its reverse once: closed, consistently oriented.
    std::map<std::pair<int, int>, int> edges;
    double volume = 0.0;
    for (Eigen::Index f = 0; f < o.model.faces.cols(); ++f) {
      const Eigen::Vector3i t = o.model.faces.col(f);
      for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
      const Eigen::Vector3d a = o.model.vertices.col(t[0]), b = o.model.vertices.col(t[1]),
                            c = o.model.vertices.col(t[2]);
      volume += a.dot(b.cross(c)) / 6.0;
      EXPECT_GT((b - a).cross(c - a).norm(), 1e-9) << "degenerate face " << f;
    }
    int bad = 0;
    for (const auto& [e, n] : edges) {
      auto rev = edges.find({e.second, e.first});
      if (n != 1 || rev == edges.end() || rev->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0) << "obj " << o.obj_id;
    EXPECT_GT(volume, 0.0) << "obj " << o.obj_id << " winds inward";
  }
}

// Every declared symmetry (and, for continuous ones, every rotation by a multiple of the
// mesh's angular step) maps the vertex set onto itself: checked on the PLY files as the
// evaluation loads them, with the symmetries read back from models_info.json.
TEST(SynthModels, DeclaredSymmetriesMapTheVertexSetOntoItself) {
  SynthOptions small;  // the models do not depend on the scenes
  small.num_scenes = 1;
  small.images_per_scene = 1;
  SynthFixture f;
  f.info = WriteSynthDataset(TempDir("models"), "synth", small);
  const auto info = LoadModelsInfo(f.info.dataset_dir / "models_eval" / "models_info.json");
  ASSERT_EQ(info.size(), 6u);
  int checked = 0;
  for (const auto& [obj_id, mi] : info) {
    char name[32];
    std::snprintf(name, sizeof(name), "obj_%06d.ply", obj_id);
    const ObjectModel m = LoadPlyModel(f.info.dataset_dir / "models_eval" / name, obj_id);
    const SynthObject o = MakeSynthObject(obj_id);
    ASSERT_EQ(m.vertices, o.model.vertices) << "PLY text does not read back exactly";
    ASSERT_EQ(m.faces, o.model.faces);
    EXPECT_EQ(mi.diameter, o.info.diameter);
    const Points& v = m.vertices;
    for (const Eigen::Matrix4d& T : mi.symmetries_discrete) {
      EXPECT_NEAR((T.topLeftCorner<3, 3>().transpose() * T.topLeftCorner<3, 3>() -
                   Eigen::Matrix3d::Identity())
                      .norm(),
                  0.0, 1e-12);
      EXPECT_LE(MaxNearestDistance(Apply(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>(), v), v),
                1e-6)
          << "obj " << obj_id;
      ++checked;
    }
    for (const ContinuousSymmetry& cs : mi.symmetries_continuous) {
      ASSERT_GT(o.continuous_step, 0.0);
      for (int k : {1, 2, 7}) {
        const Eigen::Matrix3d R =
            Eigen::AngleAxisd(k * o.continuous_step, cs.axis.normalized()).toRotationMatrix();
        EXPECT_LE(MaxNearestDistance(Apply(R, cs.offset - R * cs.offset, v), v), 1e-6)
            << "obj " << obj_id << " step " << k;
        ++checked;
      }
      // A rotation by half a step is not a symmetry of the discrete vertex set.
      const Eigen::Matrix3d Rh =
          Eigen::AngleAxisd(0.5 * o.continuous_step, cs.axis.normalized()).toRotationMatrix();
      EXPECT_GT(MaxNearestDistance(Apply(Rh, cs.offset - Rh * cs.offset, v), v, 1.0), 0.1);
    }
    // The whole discretised set of bop_toolkit's symmetry transformations maps the object
    // onto itself up to the discretisation (<= half a step of arc).
    if (!mi.symmetries_continuous.empty() || !mi.symmetries_discrete.empty()) {
      const auto syms = SymmetryTransformations(mi);
      EXPECT_GT(syms.size(), 1u);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      const Eigen::Vector3d t(10, -20, 700);
      for (size_t k = 0; k < syms.size(); k += 17) {
        const Pose cam_from_model_sym = ApplySymmetry({R, t}, syms[k]);
        EXPECT_LT(Mssd(cam_from_model_sym, {R, t}, v, syms), 1e-6);
      }
    }
  }
  EXPECT_EQ(checked, 3 + 1 + 3 + 3);  // box 3, cylinder 1 discrete; cup, cylinder 3 steps
  EXPECT_EQ(info.at(1).symmetries_continuous.size(), 1u);
  EXPECT_NE(info.at(1).symmetries_continuous[0].offset.head<2>().norm(), 0.0);
  EXPECT_EQ(info.at(2).symmetries_discrete.size(), 3u);
  for (const auto& T : info.at(2).symmetries_discrete)
    EXPECT_GT((T.topRightCorner<3, 1>().norm()), 1.0);  // non-zero translations
  EXPECT_EQ(info.at(6).symmetries_continuous.size(), 1u);
  EXPECT_EQ(info.at(6).symmetries_discrete.size(), 1u);
  for (int id : {3, 4, 5}) {
    EXPECT_TRUE(info.at(id).symmetries_continuous.empty());
    EXPECT_TRUE(info.at(id).symmetries_discrete.empty());
  }
}

// The asymmetric shapes have no half or quarter turn symmetry about the box axes, and the
// box no symmetry beyond its declared ones.
TEST_F(SynthObjects, AsymmetricShapesAreNotSymmetric) {
  for (const SynthObject& o : *objects_) {
    if (o.obj_id > 6) continue;
    const Eigen::Vector3d c = o.centre;
    for (int axis = 0; axis < 3; ++axis) {
      for (double angle : {kPi / 2, kPi}) {
        const Eigen::Matrix3d R =
            Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
        const bool declared = (o.shape == SynthShape::kBox && angle == kPi) ||
                              (o.shape == SynthShape::kCylinder && (axis == 1 || angle == kPi)) ||
                              (o.shape == SynthShape::kCup && axis == 2);
        if (declared) continue;
        const double d =
            MeanNearestDistance(Apply(R, c - R * c, o.model.vertices), o.model.vertices);
        EXPECT_GT(d, 1.0) << "obj " << o.obj_id << " axis " << axis << " angle " << angle;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Writers

TEST(BopWriters, JsonFilesReadBackAndUseBopToolkitLayout) {
  SceneGt gt;
  GtInstance g;
  g.obj_id = 3;
  g.cam_from_model.t = Eigen::Vector3d(1.5, -2.0, 700.25);
  gt[0] = {g, g};
  gt[10] = {g};
  gt[2] = {};
  const std::string text = SceneGtJsonText(gt);
  EXPECT_EQ(
      text.rfind("{\n  \"0\": [{\"cam_R_m2c\": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], ", 0),
      0u);
  EXPECT_NE(text.find("\n  \"2\": [],\n  \"10\": ["), std::string::npos);  // numeric key order
  EXPECT_NE(text.find("\"cam_t_m2c\": [1.5, -2.0, 700.25], \"obj_id\": 3}"), std::string::npos);
  const fs::path dir = TempDir("writers");
  WriteFileAtomic(dir / "scene_gt.json", text);
  const SceneGt back = LoadSceneGt(dir / "scene_gt.json");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.at(0).size(), 2u);
  EXPECT_EQ(back.at(0)[1].cam_from_model.t, g.cam_from_model.t);

  SceneCamera cam;
  cam[0].K << 572.5, 0, 320.25, 0, 573, 240, 0, 0, 1;
  cam[0].depth_scale = 0.1;
  EXPECT_EQ(SceneCameraJsonText(cam),
            "{\n  \"0\": {\"cam_K\": [572.5, 0.0, 320.25, 0.0, 573.0, 240.0, 0.0, 0.0, 1.0], "
            "\"depth_scale\": 0.1}\n}");

  std::map<int, ModelInfo> mi;
  mi[1].diameter = 95.5;
  mi[1].size = Eigen::Vector3d(1, 2, 3);
  mi[1].symmetries_continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d(9, -3.75, 0)});
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 0) = -1;
  T(1, 1) = -1;
  T(0, 3) = 6.4;
  mi[1].symmetries_discrete.push_back(T);
  const std::string mtext = ModelsInfoJsonText(mi);
  EXPECT_EQ(mtext,
            "{\n  \"1\": {\"diameter\": 95.5, \"min_x\": 0.0, \"min_y\": 0.0, \"min_z\": 0.0, "
            "\"size_x\": 1.0, \"size_y\": 2.0, \"size_z\": 3.0, \"symmetries_continuous\": "
            "[{\"axis\": [0, 0, 1], \"offset\": [9.0, -3.75, 0.0]}], \"symmetries_discrete\": "
            "[[-1.0, 0.0, 0.0, 6.4, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, "
            "1.0]]}\n}");
  WriteFileAtomic(dir / "models_info.json", mtext);
  const auto mback = LoadModelsInfo(dir / "models_info.json");
  EXPECT_EQ(mback.at(1).symmetries_discrete[0], T);

  std::vector<Target> targets = {{1, 0, 5, 2}, {1, 1, -1, -1}};
  EXPECT_EQ(TargetsJsonText(targets),
            "[\n  {\"im_id\": 0, \"inst_count\": 2, \"obj_id\": 5, \"scene_id\": 1},\n"
            "  {\"im_id\": 1, \"scene_id\": 1}\n]");
  EXPECT_EQ(CameraJsonText(DatasetCamera{}),
            "{\n  \"cx\": 320.0,\n  \"cy\": 240.0,\n  \"depth_scale\": 1.0,\n  \"fx\": 572.0,\n"
            "  \"fy\": 572.0,\n  \"height\": 480,\n  \"width\": 640\n}");
}

TEST(BopWriters, PlyRoundTripsExactly) {
  ObjectModel m;
  m.obj_id = 1;
  m.vertices.resize(3, 4);
  m.vertices << 0.1, 1e-7, -43.0676123, 1234.5, 0.2, 0, 5.5, -0.3, 1.0 / 3.0, 2, 3, 4;
  m.faces.resize(3, 2);
  m.faces << 0, 0, 1, 2, 2, 3;
  const fs::path dir = TempDir("ply");
  const Points normals = Points::Constant(3, 4, 0.5);
  WriteFileAtomic(dir / "a.ply", PlyText(m, &normals, {"test"}));
  const ObjectModel back = LoadPlyModel(dir / "a.ply", 1);
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_EQ(back.faces, m.faces);
  const std::string text = ReadAll(dir / "a.ply");
  EXPECT_NE(text.find("property double x\n"), std::string::npos);
  EXPECT_NE(text.find("\n0.1 0.2 0.3333333333333333 0.500000 0.500000 0.500000\n"),
            std::string::npos);
  EXPECT_NE(text.find("\n0.0000001 0 2 "), std::string::npos);
  EXPECT_NE(text.find("\n3 0 1 2\n3 0 2 3\n"), std::string::npos);
  EXPECT_EQ(ShortestFixed(-43.0676123), "-43.0676123");
}

TEST(BopWriters, CocoRleIsColumnMajorAndRoundTrips) {
  Mask m;
  m.width = 3;
  m.height = 2;
  // rows: [1 0 1] [1 1 0] -> column-major: 1 1 | 0 1 | 1 0
  m.data = {1, 0, 1, 1, 1, 0};
  const CocoRle rle = MaskToCocoRle(m);
  EXPECT_EQ(rle.counts, (std::vector<long>{0, 2, 1, 2, 1}));
  EXPECT_EQ(CocoRleToMask(rle).data, m.data);
  Mask empty = m;
  empty.data.assign(6, 0);
  EXPECT_EQ(MaskToCocoRle(empty).counts, (std::vector<long>{6}));
  Detection d;
  d.scene_id = 2;
  d.im_id = 217;
  d.obj_id = 12;
  d.score = 0.5;
  d.bbox = {1.5, 2, 3, 4};
  d.segmentation = rle;
  d.time = 0.25;
  EXPECT_EQ(DetectionsJsonText({d}),
            "[{\"scene_id\": 2, \"image_id\": 217, \"category_id\": 12, \"score\": 0.5, \"bbox\": "
            "[1.5, 2.0, 3.0, 4.0], \"segmentation\": {\"counts\": [0, 2, 1, 2, 1], \"size\": [2, "
            "3]}, \"time\": 0.25}]");
}

// ---------------------------------------------------------------------------------------
// The dataset

TEST(SynthDataset, LayoutCountsAndTargets) {
  const SynthFixture& f = DefaultDataset();
  const fs::path d = f.info.dataset_dir;
  EXPECT_EQ(f.info.obj_ids, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.info.scene_ids, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(f.info.symmetric_obj_ids, (std::vector<int>{1, 2, 6}));
  EXPECT_EQ(f.info.num_images, 20);
  for (const char* p : {"camera.json", "test_targets_bop19.json", "test_targets_bop24.json",
                        "models/models_info.json", "models_eval/obj_000006.ply",
                        "models/obj_000001.ply", "bopeval_synth.json"})
    EXPECT_TRUE(fs::exists(d / p)) << p;
  EXPECT_EQ(ReadAll(d / "models/obj_000003.ply"), ReadAll(d / "models_eval/obj_000003.ply"));

  const auto targets = LoadTargets(d / "test_targets_bop19.json", true);
  const auto targets24 = LoadTargets(d / "test_targets_bop24.json", false);
  EXPECT_EQ(static_cast<int>(targets.size()), f.info.num_targets);
  std::map<std::tuple<int, int, int>, int> listed;
  std::set<std::pair<int, int>> listed_images;
  for (const Target& t : targets) {
    EXPECT_GT(t.inst_count, 0);
    listed[{t.scene_id, t.im_id, t.obj_id}] = t.inst_count;
    listed_images.insert({t.scene_id, t.im_id});
  }
  std::set<std::pair<int, int>> images24;
  for (const Target& t : targets24) images24.insert({t.scene_id, t.im_id});
  EXPECT_EQ(images24, listed_images);

  int instances = 0, repeated_images = 0, occluded = 0, truncated = 0, low_visib = 0;
  int with_holes = 0;
  std::set<double> scales;
  std::set<int> objects_seen;
  for (int s : f.info.scene_ids) {
    const fs::path sd = SceneDir(f, s);
    const SceneGt gt = LoadSceneGt(sd / "scene_gt.json");
    const SceneGtInfo gi = LoadSceneGtInfo(sd / "scene_gt_info.json");
    const SceneCamera cam = LoadSceneCamera(sd / "scene_camera.json");
    ASSERT_EQ(gt.size(), 5u);
    for (const auto& [im, insts] : gt) {
      scales.insert(cam.at(im).depth_scale);
      ASSERT_EQ(gi.at(im).size(), insts.size());
      EXPECT_GE(insts.size(), 1u);
      EXPECT_LE(insts.size(), 5u);
      instances += static_cast<int>(insts.size());
      std::map<int, int> per_obj, visible;
      for (size_t k = 0; k < insts.size(); ++k) {
        const GtInfo& info = gi.at(im)[k];
        objects_seen.insert(insts[k].obj_id);
        ++per_obj[insts[k].obj_id];
        if (info.visib_fract >= 0.1) ++visible[insts[k].obj_id];
        if (info.visib_fract < 0.1) ++low_visib;
        const auto& b = info.bbox_obj;
        const bool inside = b[0] >= 0 && b[1] >= 0 && b[0] + b[2] < 640 && b[1] + b[3] < 480;
        if (info.px_count_visib > 0 && !inside) ++truncated;
        if (inside && info.visib_fract < 0.9) ++occluded;
        if (info.px_count_valid < info.px_count_all && inside) ++with_holes;
      }
      for (const auto& [obj, n] : per_obj) repeated_images += n > 1;
      // test_targets_bop19: inst_count = instances with visib_fract >= 0.1, others absent.
      for (int obj = 1; obj <= 6; ++obj) {
        auto it = listed.find({s, im, obj});
        if (visible.count(obj)) {
          ASSERT_NE(it, listed.end()) << s << " " << im << " " << obj;
          EXPECT_EQ(it->second, visible[obj]);
        } else {
          EXPECT_EQ(it, listed.end());
        }
      }
      // Depth: the nominal size, holes and noise.
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", im);
      const DepthImage depth =
          LoadDepthImage(sd / "depth" / name, cam.at(im).depth_scale, 640, 480);
      const long zeros = std::count(depth.data.begin(), depth.data.end(), 0.0f);
      EXPECT_GT(zeros, 640 * 480 / 200);
      EXPECT_LT(zeros, 640 * 480 / 4);
      const RgbImage rgb = LoadRgbImage(sd / "rgb" / name);
      EXPECT_EQ(rgb.width, 640);
      EXPECT_EQ(rgb.height, 480);
    }
  }
  EXPECT_EQ(instances, f.info.num_instances);
  EXPECT_EQ(objects_seen.size(), 6u);
  EXPECT_EQ(scales, (std::set<double>{0.1, 1.0}));
  EXPECT_GE(repeated_images, 3);
  EXPECT_GE(occluded, 5);
  EXPECT_GE(truncated, 3);
  EXPECT_GE(low_visib, 1);
  EXPECT_GE(with_holes, 10);
}

// mask_visib / mask agree with scene_gt_info, and the depth image is the nearest surface
// plus noise: at visible pixels of an instance, its own render matches within a few mm.
TEST(SynthDataset, MasksAndDepthAgreeWithTheGroundTruth) {
  const SynthFixture& f = SmallDataset();
  const std::vector<SynthObject> objects = MakeSynthObjects(6);
  Renderer renderer;
  for (const SynthObject& o : objects) renderer.AddModel(o.model);
  for (int s : {1, 2}) {
    const fs::path sd = SceneDir(f, s);
    const SceneGt gt = LoadSceneGt(sd / "scene_gt.json");
    const SceneGtInfo gi = LoadSceneGtInfo(sd / "scene_gt_info.json");
    const SceneCamera cam = LoadSceneCamera(sd / "scene_camera.json");
    for (int im : {0, 2}) {
      char dname[32];
      std::snprintf(dname, sizeof(dname), "%06d.png", im);
      const DepthImage depth = LoadDepthImage(sd / "depth" / dname, cam.at(im).depth_scale);
      for (size_t k = 0; k < gt.at(im).size(); ++k) {
        char name[32];
        std::snprintf(name, sizeof(name), "%06d_%06zu.png", im, k);
        const Mask mv = LoadMask(sd / "mask_visib" / name);
        const Mask ma = LoadMask(sd / "mask" / name);
        const GtInfo& info = gi.at(im)[k];
        EXPECT_EQ(std::count(mv.data.begin(), mv.data.end(), 1), info.px_count_visib);
        const GtInstance& g = gt.at(im)[k];
        const DepthImage r =
            renderer.RenderDepth(g.obj_id, g.cam_from_model, cam.at(im).K, 640, 480);
        double sum = 0.0;
        long n = 0, mask_px = 0;
        for (size_t i = 0; i < r.data.size(); ++i) {
          mask_px += ma.data[i];
          EXPECT_EQ(ma.data[i] != 0, r.data[i] > 0.0f);
          if (mv.data[i] && depth.data[i] > 0.0f && r.data[i] > 0.0f) {
            sum += std::abs(depth.data[i] - r.data[i]);
            ++n;
          }
        }
        if (n > 50) {
          const double mean = sum / n;
          EXPECT_GT(mean, 0.3) << "no noise";
          EXPECT_LT(mean, 4.0);
        }
        EXPECT_LE(info.px_count_visib, mask_px);
      }
    }
  }
}

// Same seed -> the same bytes in every file, whatever the number of threads; another seed
// -> other scenes.
TEST(SynthDataset, DeterministicAcrossRunsAndThreadCounts) {
  auto run = [](const std::string& name, std::uint64_t seed, int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    const fs::path root = TempDir(name);
    SynthOptions o;
    o.seed = seed;
    o.num_scenes = 2;
    o.images_per_scene = 3;
    o.width = 320;
    o.height = 240;
    o.fx = o.fy = 286.0;
    WriteSynthDataset(root, "det", o);
    SynthPredictionOptions po;
    po.seed = seed;
    WriteSynthPredictions(root, "det", root / "results", po);
    SynthDetectionOptions dopt;
    dopt.seed = seed;
    WriteSynthDetections(root, "det", root / "detections", dopt);
    return Tree(root);
  };
  const auto a = run("det_a", 5, 2);
  const auto b = run("det_b", 5, 1);
  const auto c = run("det_c", 6, 2);
  ASSERT_GT(a.size(), 40u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [path, bytes] : a) {
    auto it = b.find(path);
    ASSERT_NE(it, b.end()) << path;
    EXPECT_TRUE(it->second == bytes) << path << " differs";
  }
  EXPECT_EQ(a.at("det/models_eval/models_info.json"), c.at("det/models_eval/models_info.json"));
  EXPECT_NE(a.at("det/test/000001/scene_gt.json"), c.at("det/test/000001/scene_gt.json"));
  EXPECT_NE(a.at("results/synth_det-test.csv"), c.at("results/synth_det-test.csv"));
}

// --random-appearance (training images) changes the colours only: the same poses, depth,
// masks and GT info, different rgb, and the test-split look stays the default.
TEST(SynthDataset, RandomAppearanceChangesOnlyTheColours) {
  auto run = [](const std::string& name, bool random) {
    const fs::path root = TempDir(name);
    SynthOptions o;
    o.seed = 3;
    o.num_scenes = 1;
    o.images_per_scene = 3;
    o.width = 160;
    o.height = 120;
    o.fx = o.fy = 143.0;
    o.split = "train_pbr";
    o.random_appearance = random;
    WriteSynthDataset(root, "look", o);
    return Tree(root);
  };
  const auto plain = run("look_plain", false);
  const auto random = run("look_random", true);
  ASSERT_EQ(plain.size(), random.size());
  int rgb_differs = 0;
  for (const auto& [path, bytes] : plain) {
    ASSERT_TRUE(random.count(path)) << path;
    if (path.find("/rgb/") != std::string::npos) {
      rgb_differs += random.at(path) != bytes;
    } else if (path != "look/bopeval_synth.json") {
      EXPECT_TRUE(random.at(path) == bytes) << path << " differs";
    }
  }
  EXPECT_EQ(rgb_differs, 3);
  EXPECT_NE(plain.at("look/bopeval_synth.json").find("\"split\": \"train_pbr\""),
            std::string::npos);
  EXPECT_NE(random.at("look/bopeval_synth.json").find("\"random_appearance\": true"),
            std::string::npos);
  EXPECT_THROW(
      [] {
        SynthOptions o;
        o.split = "../x";
        WriteSynthDataset(TempDir("look_bad"), "look", o);
      }(),
      std::invalid_argument);
}

TEST(SynthDataset, RefusesToOverwriteAForeignFolder) {
  const fs::path root = TempDir("foreign");
  fs::create_directories(root / "lmo");
  WriteFileAtomic(root / "lmo" / "keep.txt", "real data");
  SynthOptions o;
  o.num_scenes = 1;
  o.images_per_scene = 1;
  EXPECT_THROW(WriteSynthDataset(root, "lmo", o), std::invalid_argument);
  EXPECT_TRUE(fs::exists(root / "lmo" / "keep.txt"));
  // A synth folder is replaced (no stale files survive).
  WriteSynthDataset(root, "again", o);
  WriteFileAtomic(root / "again" / "test" / "stale.txt", "x");
  WriteSynthDataset(root, "again", o);
  EXPECT_FALSE(fs::exists(root / "again" / "test" / "stale.txt"));
}

// ---------------------------------------------------------------------------------------
// Predictions and detections

TEST(SynthPredictions, RowsLabelsAndErrors) {
  const SynthFixture& f = SmallDataset();
  EXPECT_EQ(f.pred.csv.filename(), "synth_synth-test.csv");
  const std::vector<Estimate> ests = LoadResultsCsv(f.pred.csv);
  const Json labels = LoadJsonFile(f.pred.labels);
  ASSERT_EQ(labels.size(), ests.size());
  ASSERT_EQ(static_cast<int>(ests.size()), f.pred.num_rows);
  EXPECT_NO_THROW(CheckTimings(ests, f.pred.csv.string()));
  for (const char* kind : {"noisy_gt", "symmetric_equivalent", "false_positive_present_object",
                           "false_positive_absent_object"})
    EXPECT_GT(f.pred.kind_counts.count(kind), 0u) << kind;
  int gross = 0;
  for (const auto& [k, n] : f.pred.kind_counts) gross += k.rfind("gross", 0) == 0 ? n : 0;
  EXPECT_GT(gross, 0);
  EXPECT_GT(f.pred.num_misses, 0);

  const auto info = LoadModelsInfo(f.info.dataset_dir / "models_eval" / "models_info.json");
  std::map<int, SceneGt> gts;
  std::map<int, ObjectModel> models;
  for (int s : f.info.scene_ids) gts[s] = LoadSceneGt(SceneDir(f, s) / "scene_gt.json");
  for (int id : f.info.obj_ids) models[id] = MakeSynthObject(id).model;
  int duplicates = 0, sym_checked = 0;
  for (size_t i = 0; i < ests.size(); ++i) {
    const Estimate& e = ests[i];
    const Json& l = labels[i];
    EXPECT_EQ(l["scene_id"].get<int>(), e.scene_id);
    EXPECT_EQ(l["im_id"].get<int>(), e.im_id);
    EXPECT_EQ(l["obj_id"].get<int>(), e.obj_id);
    EXPECT_EQ(l["score"].get<double>(), e.score);
    const std::string kind = l["kind"];
    const auto& insts = gts.at(e.scene_id).at(e.im_id);
    if (kind == "false_positive_absent_object") {
      for (const GtInstance& g : insts) EXPECT_NE(g.obj_id, e.obj_id);
      continue;
    }
    if (!l.contains("gt_id")) continue;
    const GtInstance& g = insts.at(l["gt_id"].get<int>());
    EXPECT_EQ(g.obj_id, e.obj_id);
    duplicates += l["nth_estimate_of_gt"].get<int>() > 0;
    if (kind == "symmetric_equivalent" && l["noise_deg"].get<double>() < 1.0 &&
        l["noise_mm"].get<double>() < 3.0) {
      // Far from GT as a raw pose, close with the symmetries.
      const auto syms = SymmetryTransformations(info.at(e.obj_id));
      const double mssd = Mssd(e.cam_from_model, g.cam_from_model, models[e.obj_id].vertices, syms);
      const double plain =
          Mssd(e.cam_from_model, g.cam_from_model, models[e.obj_id].vertices, {Pose{}});
      EXPECT_LT(mssd, 6.0);
      EXPECT_GT(plain, 10.0);
      ++sym_checked;
    }
  }
  EXPECT_GT(duplicates, 0);
  EXPECT_GT(sym_checked, 2);
}

TEST(SynthDetections, FormatBoxesAndMasks) {
  const SynthFixture& f = SmallDataset();
  EXPECT_EQ(f.det.path.filename(), "synth_synth-test.json");
  const std::string text = ReadAll(f.det.path);
  EXPECT_EQ(text.find('\n'), std::string::npos);  // one line, as the real files
  const Json dets = ParseJsonText(text, f.det.path.string());
  ASSERT_EQ(static_cast<int>(dets.size()), f.det.num_detections);
  EXPECT_GT(f.det.num_false, 0);
  std::map<std::pair<int, int>, double> times;
  int matched_masks = 0;
  for (const Json& d : dets) {
    const auto key = std::make_pair(d["scene_id"].get<int>(), d["image_id"].get<int>());
    const double t = d["time"];
    if (times.count(key)) {
      EXPECT_EQ(times[key], t);
    }
    times[key] = t;
    const double x = d["bbox"][0], y = d["bbox"][1], w = d["bbox"][2], h = d["bbox"][3];
    EXPECT_GE(x, 0.0);
    EXPECT_GE(y, 0.0);
    EXPECT_GT(w, 0.0);
    EXPECT_GT(h, 0.0);
    EXPECT_LE(x + w, 640.0 + 1e-3);
    EXPECT_LE(y + h, 480.0 + 1e-3);
    CocoRle rle;
    rle.height = d["segmentation"]["size"][0];
    rle.width = d["segmentation"]["size"][1];
    for (const Json& c : d["segmentation"]["counts"]) rle.counts.push_back(c.get<long>());
    const Mask m = CocoRleToMask(rle);
    EXPECT_EQ(m.width, 640);
    EXPECT_EQ(m.height, 480);
    // True detections carry the mask_visib of a GT instance of their category.
    const fs::path sd = SceneDir(f, key.first);
    const SceneGt gt = LoadSceneGt(sd / "scene_gt.json");
    for (size_t k = 0; k < gt.at(key.second).size(); ++k) {
      if (gt.at(key.second)[k].obj_id != d["category_id"].get<int>()) continue;
      char name[32];
      std::snprintf(name, sizeof(name), "%06d_%06zu.png", key.second, k);
      if (LoadMask(sd / "mask_visib" / name).data == m.data) {
        ++matched_masks;
        break;
      }
    }
  }
  EXPECT_EQ(matched_masks, f.det.num_detections - f.det.num_false);
}

// ---------------------------------------------------------------------------------------
// Evaluation of the generated files

EvalOptions EvalOpts(const SynthFixture& f, const std::string& out) {
  EvalOptions o;
  o.input.datasets_path = f.root;
  o.out_dir = TempDir(out);
  o.input.overrides = f.info.Overrides();
  o.quiet = true;
  return o;
}

TEST(SynthEval, DatasetLoadsAndPredictionsScoreBetweenZeroAndOne) {
  const SynthFixture& f = DefaultDataset();
  DatasetOptions lo;
  lo.datasets_path = f.root;
  lo.overrides = f.info.Overrides();
  const DatasetData data = LoadDatasetData("synth", "test", "", lo);
  EXPECT_EQ(data.models.size(), 6u);
  EXPECT_EQ(data.scenes.size(), 4u);
  EXPECT_EQ(data.params.symmetric_obj_ids, (std::vector<int>{1, 2, 6}));
  EXPECT_NO_THROW(LoadResults(f.pred.csv, data));

  const EvalSummary s = RunEval(f.pred.csv, EvalOpts(f, "eval_pred"));
  ASSERT_EQ(s.types.size(), 3u);
  for (const ErrorTypeScores& t : s.types) {
    EXPECT_GT(t.average_recall, 0.3) << ErrorTypeName(t.type);
    EXPECT_LT(t.average_recall, 0.95) << ErrorTypeName(t.type);
  }
  const Json j = s.Bop19Json();
  EXPECT_GT(j["bop19_average_recall"].get<double>(), 0.0);
  EXPECT_LT(j["bop19_average_recall"].get<double>(), 1.0);
  EXPECT_GT(s.average_time_per_image, 0.1);
}

TEST(SynthEval, GroundTruthAsEstimatesScoresExactlyOne) {
  const SynthFixture& f = DefaultDataset();
  std::vector<Estimate> ests;
  for (int s : f.info.scene_ids) {
    const SceneGt gt = LoadSceneGt(SceneDir(f, s) / "scene_gt.json");
    const SceneGtInfo gi = LoadSceneGtInfo(SceneDir(f, s) / "scene_gt_info.json");
    for (const auto& [im, insts] : gt) {
      for (size_t k = 0; k < insts.size(); ++k) {
        Estimate e;
        e.scene_id = s;
        e.im_id = im;
        e.obj_id = insts[k].obj_id;
        e.score = gi.at(im)[k].visib_fract;
        e.cam_from_model = insts[k].cam_from_model;
        e.time = 1.0;
        ests.push_back(e);
      }
    }
  }
  const fs::path csv = TempDir("gt_csv") / "gt_synth-test.csv";
  WriteFileAtomic(csv, ResultsCsvText(ests));
  const EvalSummary s = RunEval(csv, EvalOpts(f, "eval_gt"));
  ASSERT_EQ(s.types.size(), 3u);
  for (const ErrorTypeScores& t : s.types)
    EXPECT_EQ(t.average_recall, 1.0) << ErrorTypeName(t.type);
  EXPECT_EQ(s.Bop19Json()["bop19_average_recall"].get<double>(), 1.0);
}

// ---------------------------------------------------------------------------------------
// CLI glue

TEST(SynthCommand, RegistersAndRuns) {
  const fs::path out = TempDir("cli");
  SynthCommandArgs args;
  args.out = out.string();
  args.dataset = "tiny";
  args.scenes = 1;
  args.images = 2;
  args.seed = 3;
  args.quiet = true;
  const std::string text = RunSynth(args);
  EXPECT_NE(text.find("results/synth_tiny-test.csv"), std::string::npos) << text;
  EXPECT_NE(text.find("--sym-obj-ids 1,2,6"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out / "tiny" / "test" / "000001" / "scene_gt.json"));
  EXPECT_TRUE(fs::exists(out / "results" / "synth_tiny-test.labels.json"));
  EXPECT_TRUE(fs::exists(out / "detections" / "synth_tiny-test.json"));
  // Through the command line: the same options, again (replaces its own folder).
  const std::vector<std::string> argv = {"synth", "--out",    out.string(), "--dataset",
                                         "tiny",  "--scenes", "1",          "--images",
                                         "2",     "--seed",   "3",          "--quiet"};
  EXPECT_EQ(BopevalMain(argv), 0);
  // Refuses a folder it did not make.
  WriteFileAtomic(out / "foreign" / "x.txt", "x");
  EXPECT_EQ(BopevalMain({"synth", "--out", out.string(), "--dataset", "foreign", "--quiet"}), 2);
}

}  // namespace
}  // namespace bopeval

// The clf-ceiling runner (model_runner/clf_ceiling_runner.h): the symmetry-aware rotation
// bins of spec §8, the translation cells, the options, and the ceiling's BOP'19 AR on a small
// `bopeval synth` dataset for K = 576, 1944, 4608 through the driver.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "core/input_error.h"
#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "eval/bop19.h"
#include "model_runner/clf_ceiling_runner.h"
#include "model_runner/driver.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/registry.h"
#include "synth/procedural_mesh.h"
#include "synth/synth.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

// ---- rotation bins

TEST(ClfCeilingRotation, GridRotationGivesItsBinAtDistanceZero) {
  const So3Grid grid(2);       // K = 576
  for (int obj : {3, 4, 5}) {  // asymmetric: bracket, stone, mug
    SCOPED_TRACE("obj " + std::to_string(obj));
    const SynthObject o = MakeSynthObject(obj);
    const SymmetricBinQuantizer q(grid, o.model, o.info);
    EXPECT_EQ(q.symmetries().size(), 1u);
    EXPECT_LE(q.vertices().cols(), kClfCeilingMaxVertices);
    for (int k : {0, 1, 47, 48, 200, 575}) {
      const SymmetricBinQuantizer::Match m = q.Nearest(grid.Rotation(k));
      EXPECT_EQ(m.bin, k);
      EXPECT_EQ(m.distance, 0.0);
    }
  }
}

TEST(ClfCeilingRotation, SymmetricGtMapsToTheSameBin) {
  // The cylinder (obj 6): a discrete half turn about z and a continuous symmetry about y, both
  // through the origin (t_s = 0). A GT turned by a symmetry, R_k R_s^T, looks the same as R_k
  // and maps to bin k at distance 0.
  const So3Grid grid(2);
  const SynthObject cyl = MakeSynthObject(6);
  ASSERT_EQ(cyl.shape, SynthShape::kCylinder);
  const SymmetricBinQuantizer q(grid, cyl.model, cyl.info);
  ASSERT_EQ(q.symmetries().size(), 2u * 315u);
  for (int k : {5, 123, 400}) {
    for (int s : {315, 100, 200, 315 + 77}) {  // half turn; continuous samples; both
      SCOPED_TRACE(fmt::format("bin {} symmetry {}", k, s));
      ASSERT_LT(q.symmetries()[s].t.norm(), 1e-12);
      const Eigen::Matrix3d R_gt = grid.Rotation(k) * q.symmetries()[s].R.transpose();
      EXPECT_GT((R_gt - grid.Rotation(k)).norm(), 0.1);
      const SymmetricBinQuantizer::Match m = q.Nearest(R_gt);
      EXPECT_EQ(m.bin, k);
      EXPECT_EQ(m.symmetry, s);
      EXPECT_NEAR(m.distance, 0.0, 1e-9);
    }
  }
  // The box (obj 2): half turns about axes through its off-origin centre c, t_s = c - R_s c.
  // The labels keep the GT translation, so the bin R_gt R_s is |t_s| away, not 0 (spec §8
  // with the official t_src = 0).
  const SynthObject box = MakeSynthObject(2);
  const SymmetricBinQuantizer qb(grid, box.model, box.info);
  ASSERT_EQ(qb.symmetries().size(), 4u);
  for (int s = 1; s < 4; ++s) {
    SCOPED_TRACE(fmt::format("box symmetry {}", s));
    const Pose& sym = qb.symmetries()[s];
    const Eigen::Matrix3d R_gt = grid.Rotation(300) * sym.R.transpose();
    const SymmetricBinQuantizer::Match m = qb.AllBins(R_gt)[300];
    EXPECT_EQ(m.symmetry, s);
    EXPECT_NEAR(m.distance, sym.t.norm(), 1e-9);
    EXPECT_GT(sym.t.norm(), 5.0);
  }
}

TEST(ClfCeilingRotation, NearestEqualsBruteForce) {
  // The pruned search returns exactly the brute-force argmin (first on ties), for every kind
  // of symmetry (cup: continuous about an off-origin axis; box: 3 off-centre half turns;
  // cylinder: continuous + discrete; 3 asymmetric).
  const So3Grid grid(2);
  std::mt19937_64 rng(13);
  for (int obj = 1; obj <= 6; ++obj) {
    SCOPED_TRACE("obj " + std::to_string(obj));
    const SynthObject o = MakeSynthObject(obj);
    const SymmetricBinQuantizer q(grid, o.model, o.info);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Matrix3d R = RandomRotation(rng);
      const auto all = q.AllBins(R);
      int best = 0;
      for (int k = 1; k < static_cast<int>(all.size()); ++k)
        if (all[k].distance < all[best].distance) best = k;
      const SymmetricBinQuantizer::Match m = q.Nearest(R);
      EXPECT_EQ(m.bin, best);
      EXPECT_EQ(m.distance, all[best].distance);
      EXPECT_EQ(m.symmetry, all[best].symmetry);
      // Within the grid's resolution (K = 576: 30 degrees between neighbours).
      EXPECT_LT(m.distance, 0.3 * o.info.diameter);
    }
  }
}

// ---- translation

TEST(ClfCeilingTranslation, CellAndBinCentres) {
  ClfCeilingSettings s;
  s.depth_range = {0.05, 1.25};
  Eigen::Matrix3d K_roi;
  K_roi << 1200, 0, 140, 0, 1210, 120, 0, 0, 1;
  const double cell = 1.0 / s.xy_cells, dz = (1.25 - 0.05) / s.depth_bins;
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(10, -20, 700), Eigen::Vector3d(-3, 4.5, 455), Eigen::Vector3d(0, 0, 900)}) {
    const QuantizedTranslation q = QuantizeTranslation(t, K_roi, s);
    EXPECT_LE(std::abs(q.tau_q.x() - q.tau.x()), 0.5 * cell + 1e-12);
    EXPECT_LE(std::abs(q.tau_q.y() - q.tau.y()), 0.5 * cell + 1e-12);
    EXPECT_LE(std::abs(q.tau_q.z() - q.tau.z()), 0.5 * dz + 1e-12);
    EXPECT_TRUE(Eigen::Vector2d(q.tau_q.head<2>()) == XyCellCentre(q.xy_cell, s.xy_cells));
    EXPECT_EQ(q.tau_q.z(), DepthBinCentre(q.depth_bin, s.depth_range, s.depth_bins));
    EXPECT_LT((q.t - DecodeSite(q.tau_q, K_roi, s.input_size)).norm(), 1e-12);
    // A translation at a cell / bin centre is reproduced.
    const Eigen::Vector3d t_c = DecodeSite(q.tau_q, K_roi, s.input_size);
    EXPECT_LT((QuantizeTranslation(t_c, K_roi, s).t - t_c).norm(), 1e-9);
  }
  // Outside the grids: clamped to the border cell and the last / first depth bin.
  const QuantizedTranslation far = QuantizeTranslation({5e4, -5e4, 1e4}, K_roi, s);
  EXPECT_EQ(far.xy_cell, s.xy_cells - 1);  // row 0, last column
  EXPECT_EQ(far.depth_bin, s.depth_bins - 1);
  const QuantizedTranslation near = QuantizeTranslation({-50, 50, 10}, K_roi, s);
  EXPECT_EQ(near.xy_cell, (s.xy_cells - 1) * s.xy_cells);
  EXPECT_EQ(near.depth_bin, 0);
}

TEST(ClfCeilingTranslation, BoxIou) {
  EXPECT_DOUBLE_EQ(BoxIou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(BoxIou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_EQ(BoxIou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);
  EXPECT_EQ(BoxIou({0, 0, 10, 10}, {-1, -1, -1, -1}), 0.0);  // bbox_visib of an invisible GT
}

// ---- options

using test_support::kMrcnetFixture;

RunnerConfig Config(const std::string& dataset, std::map<std::string, std::string> options,
                    const fs::path& model = {}) {
  RunnerConfig c;
  c.dataset = dataset;
  c.options = std::move(options);
  c.model = model;
  return c;
}

void ExpectBad(const RunnerConfig& c, const std::string& what) {
  SCOPED_TRACE(what);
  try {
    ParseClfCeilingSettings(c);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), what);
  }
}

TEST(ClfCeilingOptions, DefaultsAndValues) {
  const ClfCeilingSettings d = ParseClfCeilingSettings(Config("lmo", {}));
  EXPECT_EQ(d.num_rotation_bins, 4608);
  EXPECT_EQ(d.input_size, 256);
  EXPECT_EQ(d.xy_cells, 64);
  EXPECT_EQ(d.depth_bins, 1000);
  EXPECT_EQ(d.depth_range.near, 0.01);
  EXPECT_EQ(d.depth_range.far, 2.15);
  const ClfCeilingSettings synth = ParseClfCeilingSettings(Config("synth", {}));
  EXPECT_EQ(synth.depth_range.near, 0.05);
  EXPECT_EQ(synth.depth_range.far, 1.25);
  const ClfCeilingSettings o = ParseClfCeilingSettings(Config(
      "hb",
      {{"K", "1944"}, {"input_size", "128"}, {"depth_bins", "500"}, {"depth_range", "0.1,2"}}));
  EXPECT_EQ(o.num_rotation_bins, 1944);
  EXPECT_EQ(o.input_size, 128);
  EXPECT_EQ(o.xy_cells, 32);  // input_size / 4
  EXPECT_EQ(o.depth_bins, 500);
  EXPECT_EQ(o.depth_range.near, 0.1);
  EXPECT_EQ(o.depth_range.far, 2.0);
  EXPECT_EQ(ParseClfCeilingSettings(Config("lmo", {{"K", "576"}, {"xy_cells", "16"}})).xy_cells,
            16);
  // --model: everything from model.json.
  const ClfCeilingSettings m = ParseClfCeilingSettings(Config("lmo", {}, kMrcnetFixture / "split"));
  EXPECT_EQ(m.num_rotation_bins, 576);
  EXPECT_EQ(m.xy_cells, 64);
  EXPECT_EQ(m.depth_range.far, 2.15);
  EXPECT_EQ(m.mesh_folder, "models");
}

TEST(ClfCeilingOptions, UnknownAndBadRejected) {
  ExpectBad(Config("lmo", {{"foo", "1"}}),
            "runner clf-ceiling: unknown option 'foo' (known: K, depth_bins, depth_range, "
            "input_size, xy_cells)");
  ExpectBad(Config("lmo", {{"k", "576"}}),
            "runner clf-ceiling: unknown option 'k' (known: K, depth_bins, depth_range, "
            "input_size, xy_cells)");
  const std::string bad_k =
      "runner clf-ceiling: K must be a HEALPix x Hopf grid size (576, 1944, 4608, ...), got ";
  ExpectBad(Config("lmo", {{"K", "1000"}}), bad_k + "'1000'");
  ExpectBad(Config("lmo", {{"K", "4608.0"}}), bad_k + "'4608.0'");
  ExpectBad(Config("lmo", {{"K", ""}}), bad_k + "''");
  ExpectBad(Config("lmo", {{"input_size", "0"}}),
            "runner clf-ceiling: input_size must be an integer in [1, 16384], got '0'");
  ExpectBad(Config("lmo", {{"input_size", "2"}}),
            "runner clf-ceiling: input_size 2 / 4 leaves no xy cell; give xy_cells");
  ExpectBad(Config("lmo", {{"xy_cells", "-3"}}),
            "runner clf-ceiling: xy_cells must be an integer in [1, 4096], got '-3'");
  ExpectBad(Config("lmo", {{"depth_bins", "ten"}}),
            "runner clf-ceiling: depth_bins must be an integer in [1, 10000000], got 'ten'");
  for (const char* r : {"1", "2,1", "0.1,0.1", "a,b", "0.1,2,3", "-1,2", "0.1,inf"})
    ExpectBad(Config("lmo", {{"depth_range", r}}),
              std::string("runner clf-ceiling: depth_range must be near,far with 0 <= near < "
                          "far, got '") +
                  r + "'");
  ExpectBad(Config("hb", {}),
            "runner clf-ceiling: no default depth_range for dataset 'hb' (known: tless, itodd, "
            "ycbv, lmo, synth); give --option depth_range=near,far");
  ExpectBad(Config("lmo", {{"K", "576"}}, kMrcnetFixture / "split"),
            "runner clf-ceiling: option 'K' cannot be combined with --model (K, input_size, "
            "xy_cells, depth_bins and depth_range come from " +
                (kMrcnetFixture / "split/model.json").string() + ")");
  // A model exported for another dataset.
  try {
    ParseClfCeilingSettings(Config("ycbv", {}, kMrcnetFixture / "split"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "dataset");
  }
  // Registered as a built-in runner; unknown options fail in Configure.
  RunnerRegistry reg;
  RegisterBuiltinRunners(&reg);
  ASSERT_TRUE(reg.Has("clf-ceiling"));
  EXPECT_THROW(reg.Create("clf-ceiling")->Configure(Config("lmo", {{"foo", "1"}})),
               std::invalid_argument);
}

// ---- the ceiling on a synthetic dataset, through the driver and the BOP'19 evaluation

struct SynthData {
  test_support::TempDir tmp{"clf_ceiling"};
  SynthDatasetInfo info;
  SynthDetectionFile det;
};

SynthData MakeData() {
  SynthData x;
  SynthOptions so;
  so.seed = 3;
  so.num_scenes = 2;
  so.images_per_scene = 4;
  so.min_instances = 3;
  so.max_instances = 5;
  x.info = WriteSynthDataset(x.tmp / "datasets", "synth", so);
  SynthDetectionOptions dopt;
  dopt.segmentation = false;
  x.det = WriteSynthDetections(x.tmp / "datasets", "synth", x.tmp / "det", dopt);
  return x;
}

// Written once per test process, removed at exit.
const SynthData& Data() {
  static const SynthData d = MakeData();
  return d;
}

struct CeilingRun {
  RunSummary run;
  std::map<ErrorType, double> ar;
  double Ar() const {
    double s = 0;
    for (const auto& [t, v] : ar) s += v;
    return s / ar.size();
  }
};

CeilingRun RunCeiling(const std::string& name, std::map<std::string, std::string> options) {
  const SynthData& d = Data();
  RunOptions ro;
  ro.datasets_path = d.tmp / "datasets";
  ro.dataset = "synth";
  ro.detections = d.det.path;
  ro.options = std::move(options);
  ro.quiet = true;
  RunnerRegistry reg;
  RegisterBuiltinRunners(&reg);
  const auto runner = reg.Create("clf-ceiling");
  CeilingRun r;
  r.run = RunPoseRunner(runner.get(), ro);
  const fs::path csv = d.tmp / fmt::format("{}_synth-test.csv", name);
  WriteFileAtomic(csv, ResultsCsvText(r.run.estimates));
  EvalOptions eo;
  eo.input.datasets_path = ro.datasets_path;
  eo.input.overrides = d.info.Overrides();
  eo.out_dir = d.tmp / "eval";
  eo.errors = {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd};
  eo.quiet = true;
  eo.write_matches = false;
  const EvalSummary s = RunEval(csv, eo);
  for (const ErrorTypeScores& t : s.types) r.ar[t.type] = t.average_recall;
  return r;
}

TEST(ClfCeilingRun, ArRisesWithK) {
  const SynthData& d = Data();
  const std::vector<Detection> dets = LoadDetections(d.det.path);
  ASSERT_GT(d.det.num_detections, 20);
  std::printf("synth: %d images, %d GT instances, %d targets, %d detections (%d false)\n",
              d.info.num_images, d.info.num_instances, d.info.num_target_instances,
              d.det.num_detections, d.det.num_false);
  // Measured on this dataset (seed 3, 2 x 4 images, 27 targets, 25 of them detected): the
  // recalls are counts over 27 targets x 10 thresholds (MSSD, MSPD) or x 100 (tau, threshold)
  // pairs (VSD), written as those fractions. Every pose is deterministic; the tolerance 1e-4 is
  // below one recall step (1 / 2700 = 3.7e-4), so the gate is exact.
  struct Want {
    int K;
    double vsd, mssd, mspd;
  };
  const std::vector<Want> want = {
      {576, 1543 / 2700.0, 197 / 270.0, 198 / 270.0},   // AR 0.6781
      {1944, 1908 / 2700.0, 218 / 270.0, 219 / 270.0},  // AR 0.7751
      {4608, 1968 / 2700.0, 222 / 270.0, 224 / 270.0},  // AR 0.7936
  };
  std::vector<double> ars;
  for (const Want& w : want) {
    SCOPED_TRACE("K " + std::to_string(w.K));
    const CeilingRun r = RunCeiling(fmt::format("ceilK{}", w.K), {{"K", std::to_string(w.K)}});
    std::printf(
        "clf-ceiling K %d: %zu estimates of %d detections; AR_VSD %.6f AR_MSSD %.6f "
        "AR_MSPD %.6f AR %.6f\n",
        w.K, r.run.estimates.size(), r.run.num_detections, r.ar.at(ErrorType::kVsd),
        r.ar.at(ErrorType::kMssd), r.ar.at(ErrorType::kMspd), r.Ar());
    EXPECT_NEAR(r.ar.at(ErrorType::kVsd), w.vsd, 1e-4);
    EXPECT_NEAR(r.ar.at(ErrorType::kMssd), w.mssd, 1e-4);
    EXPECT_NEAR(r.ar.at(ErrorType::kMspd), w.mspd, 1e-4);
    ars.push_back(r.Ar());
    // One estimate per detection with a GT match (the false detections of absent objects
    // get none); each rotation is a bin of the grid.
    EXPECT_LE(r.run.estimates.size(), dets.size());
    EXPECT_GE(r.run.estimates.size(), dets.size() - d.det.num_false);
    const So3Grid grid(So3Grid::NsideForBins(w.K));
    for (const Estimate& e : r.run.estimates) {
      bool is_bin = false;
      for (int k = 0; k < grid.num_bins() && !is_bin; ++k)
        is_bin = grid.Rotation(k) == e.cam_from_model.R;
      EXPECT_TRUE(is_bin);
    }
  }
  ASSERT_EQ(ars.size(), 3u);
  EXPECT_LT(ars[0], ars[1]);
  EXPECT_LT(ars[1], ars[2]);
}

}  // namespace
}  // namespace bopeval

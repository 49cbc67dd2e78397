// BOP'24 6D detection (eval/bop24.h): parity with bop_toolkit's own LM-O
// outputs (tests/data/lmo_bop24, gzip-compressed), spec Appendix B vectors,
// the per-image cap, and end-to-end runs on the golden dataset and the YCB-V
// slice.
#include "eval/bop24.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/numeric.h"
#include "dataset/json_io.h"
#include "eval/errors_stage.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kGoldenDev;
using test_support::kTestData;
using test_support::kYcbvSlice;
const fs::path kLmo = kTestData / "lmo_bop24";
const fs::path kLmoRef = kLmo / "bop_lmo-test";

using test_support::TempDir;

std::string ReadText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Golden file text: plain, or <name>.gz.
std::string Golden(const fs::path& p) {
  if (fs::exists(p)) return ReadText(p);
  return test_support::ReadGzFile(p.string() + ".gz");
}

// Recursive comparison of two JSON values: numbers to `tol` (relative above 1),
// non-finite equal, everything else exact.
void ExpectJsonNear(const Json& a, const Json& b, double tol, const std::string& where,
                    long* n_numbers) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    ++*n_numbers;
    if (std::isnan(y)) {
      EXPECT_TRUE(std::isnan(x)) << where;
    } else if (std::isinf(y)) {
      EXPECT_EQ(x, y) << where;
    } else {
      EXPECT_NEAR(x, y, tol * std::max(1.0, std::abs(y))) << where;
    }
    return;
  }
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (size_t i = 0; i < a.size(); ++i)
      ExpectJsonNear(a[i], b[i], tol, fmt::format("{}[{}]", where, i), n_numbers);
  } else if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (auto it = b.begin(); it != b.end(); ++it) {
      ASSERT_TRUE(a.contains(it.key())) << where << "." << it.key();
      ExpectJsonNear(a[it.key()], it.value(), tol, where + "." + it.key(), n_numbers);
    }
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

// ---------------------------------------------------------------------------
// Appendix B and small units.

// data_specs/bop_protocol.md Appendix B; by hand: F,T,T,F,T,F with N = 6 has interpolated
// precision 2/3 for r <= 2/6 (34 of the 101 points) and 3/5 for r <= 3/6 (17 more), so
// AP = (34 * 2/3 + 17 * 3/5) / 101; T,F,T with N = 4 gives (26 * 1 + 26 * 2/3) / 101. Both
// reproduced bit for bit by a Python emulation of numpy's pairwise mean.
TEST(CocoAp, AppendixBVectors) {
  EXPECT_EQ(CocoAp({false, true, true, false, true, false}, 6), 0.32541254125412544);
  EXPECT_EQ(CocoAp({true, false, true}, 4), 0.4224422442244225);
}

TEST(CocoAp, EdgeCases) {
  EXPECT_EQ(CocoAp({}, 5), 0.0);                  // no detection
  EXPECT_EQ(CocoAp({false, false}, 0), 0.0);      // N = 0 (NaN recalls never reach r_i > 0)
  EXPECT_EQ(CocoAp({true, true, true}, 3), 1.0);  // perfect
  EXPECT_EQ(CocoAp({true}, 2), 51.0 / 101.0);     // precision 1 up to recall 0.5: 51 points
  EXPECT_EQ(CocoAp({false, true}, 1), 0.5);       // precision 0.5 at every recall point
}

TEST(CapEstimatesPerImage, GroupsSortsAndCutsPerImage) {
  auto est = [](int scene, int im, int obj, double score, int line) {
    Estimate e;
    e.scene_id = scene;
    e.im_id = im;
    e.obj_id = obj;
    e.score = score;
    e.line = line;
    return e;
  };
  const std::vector<Estimate> in = {est(1, 5, 1, 0.2, 1), est(1, 3, 2, 0.9, 2),
                                    est(1, 5, 2, 0.7, 3), est(1, 5, 1, 0.7, 4),
                                    est(1, 3, 2, 0.1, 5), est(1, 5, 3, 0.1, 6)};
  const std::vector<Estimate> out = CapEstimatesPerImage(in, 2);
  // Image (1,5) first (first appearance), stable by descending score (line 3
  // before line 4, equal scores), cut to 2; then image (1,3).
  std::vector<int> lines;
  for (const Estimate& e : out) lines.push_back(e.line);
  EXPECT_EQ(lines, (std::vector<int>{3, 4, 2, 5}));
  EXPECT_EQ(DefaultMaxEstimatesPerImage("lmo"), 100);
  EXPECT_EQ(DefaultMaxEstimatesPerImage("xyzibd"), 200);
}

TEST(Bop24ErrorSpec, NamesAndDefaults) {
  const auto d = Bop24DefaultErrors();
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].Name(), "mssd");
  EXPECT_EQ(d[0].thresholds, Bop19Fractions());
  EXPECT_EQ(d[1].Name(), "mssd_mm");
  EXPECT_EQ(d[1].thresholds, (std::vector<double>{2, 4, 6, 8, 10, 12, 14, 16, 18, 20}));
  EXPECT_EQ(d[2].Name(), "mspd");
  const auto p = Bop24PoseDetrErrors();
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[3].Name(), "ad");
  EXPECT_EQ(p[4].Name(), "ad_mm");
  EXPECT_EQ(p[4].thresholds, std::vector<double>{100.0});
}

// ---------------------------------------------------------------------------
// Parity with bop_toolkit's LM-O BOP'24 outputs (eval_bop24_posedetr.py run,
// see tests/data/lmo_bop24/SOURCES.md): from its errors_000002.json files.

class LmoGolden : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("lmo_bop24");
    const fs::path in = *dir_ / "bop_lmo-test";
    for (const char* sig : {"error=mssd_ntop=0", "error=mspd_ntop=0", "error=ad_ntop=0"}) {
      fs::create_directories(in / sig);
      std::ofstream(in / sig / "errors_000002.json")
          << test_support::ReadGzFile(kLmoRef / sig / "errors_000002.json.gz");
    }
    std::ofstream(*dir_ / "gt.json") << test_support::ReadGzFile(
        kLmoRef / "error=mssd_ntop=0/matches_th=0.050_min-visib=0.100.json.gz");
    Bop24Options o;
    o.input.datasets_path = kLmo / "datasets";
    o.errors = Bop24PoseDetrErrors();
    o.means = Bop24Means::kPandas;  // the golden run is eval_bop24_posedetr.py's
    o.gt_from_matches = *dir_ / "gt.json";
    o.scores_dir = *dir_ / "out";
    // Error files hold no times and the run's CSV is not public: the golden
    // value (scores_bop24.json) is an input here (RunBop24 computes it from the CSV).
    o.average_time_per_image = 0.01361831938266754;
    summary_ = new Bop24Summary(ScoreBop24FromErrors(in, o));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete summary_;
  }
  static TempDir* dir_;
  static Bop24Summary* summary_;
};
TempDir* LmoGolden::dir_ = nullptr;
Bop24Summary* LmoGolden::summary_ = nullptr;

TEST_F(LmoGolden, GtListFromMatchesFile) {
  DatasetData d = ScoringDataFromMatchesFile(*dir_ / "gt.json", "lmo", "test", "",
                                             kLmo / "datasets/lmo/models_eval/models_info.json");
  ASSERT_EQ(d.targets.size(), 1u);
  EXPECT_EQ(d.targets[0].scene_id, 2);
  EXPECT_EQ(d.targets[0].images.size(), 200u);
  long n = 0, low = 0;
  for (const ImageTargets& it : d.targets[0].images) {
    const auto& gt = d.scenes.at(2).gt.at(it.im_id);
    const auto& info = d.scenes.at(2).gt_info.at(it.im_id);
    n += static_cast<long>(gt.size());
    for (const GtInfo& g : info) low += g.visib_fract < 0.1;
    long sum = 0;
    for (const Target& t : it.objects) sum += t.inst_count;
    EXPECT_EQ(sum, static_cast<long>(gt.size()));
  }
  EXPECT_EQ(n, 1517);  // every GT instance of the 200 target images
  EXPECT_EQ(low, 43);  // below visib_gt_min = 0.1: not positives
}

TEST_F(LmoGolden, EveryMatchesAndScoresFile) {
  long files = 0, identical = 0, numbers = 0;
  for (const Bop24TypeScores& t : summary_->types) {
    const std::string sig = ErrorSignature(t.spec.type, 0);
    for (const Bop24ThresholdScores& s : t.per_threshold) {
      for (const char* kind : {"matches", "scores"}) {
        const std::string name = fmt::format("{}_{}.json", kind, ScoreSignature(s.threshold, 0.1));
        const std::string ours = ReadText(*dir_ / "out" / sig / name);
        const std::string ref = Golden(kLmoRef / sig / name);
        ++files;
        identical += ours == ref;
        ExpectJsonNear(ParseJsonText(ours, name), ParseJsonText(ref, name), 1e-12, sig + "/" + name,
                       &numbers);
      }
    }
  }
  EXPECT_EQ(files, 2 * (10 + 10 + 10 + 1 + 1));
  EXPECT_EQ(identical, files) << "files not byte-identical";
  EXPECT_GT(numbers, 100000);
}

TEST_F(LmoGolden, AdTenMillimetreFile) {
  // bop_toolkit's ad folder also holds th=10.000 (10 mm), a setting of an
  // earlier run: the lower-level API reproduces it too.
  DatasetData d = ScoringDataFromMatchesFile(*dir_ / "gt.json", "lmo", "test", "",
                                             kLmo / "datasets/lmo/models_eval/models_info.json");
  const ErrorSet set = LoadErrorDir(*dir_ / "bop_lmo-test/error=ad_ntop=0", ErrorType::kAd, 0, d);
  const Bop24ErrorSpec spec{ErrorType::kAd, {10.0}, true};
  const Bop24ThresholdScores s =
      ScoreBop24Threshold(Bop24NormalizedErrors(set, spec, d), d, 10.0, 0.1);
  const std::string base = "error=ad_ntop=0/";
  EXPECT_EQ(MatchesFileText(s.matches),
            Golden(kLmoRef / (base + "matches_th=10.000_min-visib=0.100.json")));
  EXPECT_EQ(Bop24ScoresFileText(s),
            Golden(kLmoRef / (base + "scores_th=10.000_min-visib=0.100.json")));
  // error=ad_ntop=0/scores_th=10.000_min-visib=0.100.json, object 11.
  EXPECT_EQ(s.ap.at(11), 0.41552075805636224);
}

TEST_F(LmoGolden, MapCsvFiles) {
  for (const char* name : {"mssd", "mssd_mm", "mspd", "ad", "ad_mm"}) {
    const std::string file = fmt::format("mAP_{}.csv", name);
    const std::string ours = ReadText(*dir_ / "out" / file);
    const std::string ref = ReadText(kLmoRef / file);
    EXPECT_EQ(ours, ref) << file;
    // Cell by cell to 1e-12 (holds even where the text differs).
    std::istringstream a(ours), b(ref);
    std::string la, lb;
    int lines = 0;
    while (std::getline(b, lb)) {
      ASSERT_TRUE(static_cast<bool>(std::getline(a, la))) << file;
      std::istringstream ca(la), cb(lb);
      std::string xa, xb;
      while (std::getline(cb, xb, ',')) {
        ASSERT_TRUE(static_cast<bool>(std::getline(ca, xa, ','))) << file;
        if (lines == 0 || xb.empty() || xb == "mean_ths") {
          EXPECT_EQ(xa, xb) << file;
        } else {
          EXPECT_NEAR(std::stod(xa), std::stod(xb), 1e-12) << file << " line " << lines;
        }
      }
      ++lines;
    }
    EXPECT_EQ(lines, 9) << file;  // header + 8 LM-O objects
  }
}

TEST_F(LmoGolden, ScoresBop24AllKeys) {
  const std::string ours = ReadText(*dir_ / "out/scores_bop24.json");
  const std::string ref = ReadText(kLmoRef / "scores_bop24.json");
  EXPECT_EQ(ours, ref);
  long numbers = 0;
  ExpectJsonNear(ParseJsonText(ours, "ours"), ParseJsonText(ref, "ref"), 1e-12, "scores_bop24",
                 &numbers);
  EXPECT_EQ(numbers, 9);
  // The real numbers: bop_toolkit's scores_bop24.json (tests/data/lmo_bop24).
  const Json j = summary_->Bop24Json();
  EXPECT_NEAR(j["bop24_mAP_mssd"].get<double>(), 0.5743372893784372, 1e-12);
  EXPECT_NEAR(j["bop24_mAP_mssd_mm"].get<double>(), 0.10883322736732945, 1e-12);
  EXPECT_NEAR(j["bop24_mAP_mspd"].get<double>(), 0.7799630086943381, 1e-12);
  EXPECT_NEAR(j["bop24_mAP_ad"].get<double>(), 0.46761400356164784, 1e-12);
  EXPECT_NEAR(j["bop24_mAP_ad_mm"].get<double>(), 0.9429633147990881, 1e-12);
  EXPECT_NEAR(j["bop24_mAP"].get<double>(), 0.6771501490363876, 1e-12);
  EXPECT_NEAR(j["bop25_mAP"].get<double>(), 0.5743372893784372, 1e-12);
  EXPECT_NEAR(j["bop25_mAP_mm"].get<double>(), 0.10883322736732945, 1e-12);
  EXPECT_EQ(j["bop24_average_time_per_image"].get<double>(), 0.01361831938266754);
  // Per-object values of the table (mAP_mspd.csv, object 10).
  const Bop24TypeScores* mspd = summary_->Find("mspd");
  ASSERT_NE(mspd, nullptr);
  EXPECT_NEAR(mspd->obj_map.at(10), 0.3548322583053567, 1e-12);
  EXPECT_EQ(mspd->per_threshold[0].num_targets.at(1), 182);
}

TEST_F(LmoGolden, NumpyMeansAgreeToAnUlp) {
  // eval_bop24_pose.py's np.mean aggregation on the same APs: equal to the
  // pandas one within a few ulps (bop24_mAP_mssd_mm differs in the last digit).
  for (const Bop24TypeScores& t : summary_->types) {
    Bop24TypeScores numpy = t;
    AggregateBop24(&numpy, Bop24Means::kNumpy);
    EXPECT_NEAR(numpy.map, t.map, 1e-15) << t.spec.Name();
    for (const auto& [obj_id, v] : t.obj_map)
      EXPECT_NEAR(numpy.obj_map.at(obj_id), v, 1e-15) << t.spec.Name() << " " << obj_id;
  }
  Bop24TypeScores mm = *summary_->Find("mssd_mm");
  EXPECT_EQ(mm.map, 0.10883322736732945);  // pandas (the golden file)
  AggregateBop24(&mm, Bop24Means::kNumpy);
  // numpy: np.mean over the 8 objects of np.mean over the 10 mm thresholds of the APs in
  // error=mssd_ntop=0/scores_th=<2..20>.json, computed with a Python emulation of numpy's
  // pairwise sum (bop_protocol.md §5.6).
  EXPECT_EQ(mm.map, 0.10883322736732944);
}

// ---------------------------------------------------------------------------
// End to end from a CSV.

// One row per GT instance of every target image (all visibilities) of the
// golden dataset; the same time for every row of an image.
std::vector<Estimate> GtEstimates(const DatasetData& data) {
  std::vector<Estimate> out;
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images)
      for (const GtInstance& g : data.scenes.at(st.scene_id).gt.at(it.im_id)) {
        Estimate e;
        e.scene_id = st.scene_id;
        e.im_id = it.im_id;
        e.obj_id = g.obj_id;
        e.score = 1.0;
        e.cam_from_model = g.cam_from_model;
        e.time = 0.25 + 0.01 * it.im_id;
        out.push_back(e);
      }
  return out;
}

DatasetData GoldenDevNoMeshes() {
  DatasetOptions lo;
  lo.datasets_path = kGoldenDev;
  lo.load_meshes = false;
  return LoadDatasetData("icmi", "test", "", lo);
}

TEST(RunBop24, GroundTruthCsvGivesMapOne) {
  const TempDir tmp("bop24_gt");
  const fs::path& dir = tmp.path();
  const DatasetData data = GoldenDevNoMeshes();
  std::vector<Estimate> ests = GtEstimates(data);
  // An estimate of an object absent from the image's GT: dropped, never a
  // false positive (object 3 is not in scene 1 image 1's GT).
  bool absent = true;
  for (const GtInstance& g : data.scenes.at(1).gt.at(1)) absent &= g.obj_id != 3;
  ASSERT_TRUE(absent);
  Estimate extra = ests.front();
  for (const Estimate& e : ests)
    if (e.scene_id == 1 && e.im_id == 1) extra = e;
  extra.obj_id = 3;
  extra.score = 2.0;
  ests.push_back(extra);
  const fs::path csv = dir / "gt_icmi-test.csv";
  std::ofstream(csv) << ResultsCsvText(ests);
  Bop24Options o;
  o.input.datasets_path = kGoldenDev;
  o.out_dir = dir / "eval";
  o.input.targets_filename = "test_targets_bop19.json";  // used as an image list
  o.quiet = true;
  const Bop24Summary s = RunBop24(csv, o);
  const Json j = s.Bop24Json();
  for (const char* k : {"bop24_mAP_mssd", "bop24_mAP_mssd_mm", "bop24_mAP_mspd", "bop24_mAP",
                        "bop25_mAP", "bop25_mAP_mm"})
    EXPECT_EQ(j[k].get<double>(), 1.0) << k;
  // numpy mean of the 20 per-image times.
  std::vector<double> times;
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images) times.push_back(0.25 + 0.01 * it.im_id);
  EXPECT_EQ(s.average_time_per_image, NumpyMean(times));
  // Files in bop_toolkit's layout.
  const fs::path rd = dir / "eval/gt_icmi-test";
  EXPECT_TRUE(fs::exists(rd / "error=mssd_ntop=0/errors_000001.json"));
  EXPECT_TRUE(fs::exists(rd / "error=mssd_ntop=0/matches_th=0.050_min-visib=0.100.json"));
  EXPECT_TRUE(fs::exists(rd / "error=mssd_ntop=0/scores_th=20.000_min-visib=0.100.json"));
  EXPECT_TRUE(fs::exists(rd / "error=mspd_ntop=0/scores_th=50.000_min-visib=0.100.json"));
  EXPECT_TRUE(fs::exists(rd / "mAP_mssd_mm.csv"));
  EXPECT_EQ(ReadText(rd / "scores_bop24.json"), BopJsonText(j));
  // The extra estimate was never evaluated: no error record has object 3 in
  // scene 1 image 1.
  for (const ErrorRecord& r : LoadErrorFile(rd / "error=mssd_ntop=0/errors_000001.json"))
    EXPECT_FALSE(r.im_id == 1 && r.obj_id == 3);
  // Scoring the written error tree again gives the same file.
  Bop24Options o2 = o;
  o2.scores_dir = dir / "rescored";
  o2.average_time_per_image = s.average_time_per_image;
  ScoreBop24FromErrors(rd, o2);
  EXPECT_EQ(ReadText(dir / "rescored/scores_bop24.json"), ReadText(rd / "scores_bop24.json"));
  EXPECT_EQ(ReadText(dir / "rescored/error=mspd_ntop=0/matches_th=5.000_min-visib=0.100.json"),
            ReadText(rd / "error=mspd_ntop=0/matches_th=5.000_min-visib=0.100.json"));
}

TEST(RunBop24, CapAppliesBeforeEstIds) {
  const TempDir tmp("bop24_cap");
  const fs::path& dir = tmp.path();
  const DatasetData data = GoldenDevNoMeshes();
  std::vector<Estimate> ests = GtEstimates(data);
  const fs::path csv = dir / "gt_icmi-test.csv";
  std::ofstream(csv) << ResultsCsvText(ests);
  Bop24Options o;
  o.input.datasets_path = kGoldenDev;
  o.out_dir = dir / "eval";
  o.input.targets_filename = "test_targets_bop19.json";
  o.errors = {Bop24DefaultErrors()[0]};
  o.max_estimates_per_image = 1;
  o.quiet = true;
  const Bop24Summary s = RunBop24(csv, o);
  // One estimate per image survives (all scores equal: the first CSV row of
  // the image), with est_id 0; each is a true positive of its own GT.
  long records = 0, images = 0;
  for (const SceneTargets& st : data.targets) {
    images += static_cast<long>(st.images.size());
    for (const ErrorRecord& r :
         LoadErrorFile(dir / fmt::format("eval/gt_icmi-test/error=mssd_ntop=0/errors_{:06d}.json",
                                         st.scene_id))) {
      ++records;
      EXPECT_EQ(r.est_id, 0);
    }
  }
  EXPECT_EQ(records, images);
  EXPECT_EQ(images, 20);
  EXPECT_LT(s.types[0].map, 1.0);
}

TEST(RunBop24, YcbvSliceSmoke) {
  const TempDir tmp("bop24_ycbv");
  const fs::path& dir = tmp.path();
  Bop24Options o;
  o.input.datasets_path = kYcbvSlice;
  o.out_dir = dir;
  o.input.targets_filename = "test_targets_bop19.json";
  o.input.overrides.obj_ids = std::vector<int>{1};  // the slice has obj 1's model only
  o.errors = Bop24PoseDetrErrors();                 // mssd, mssd_mm, mspd, ad, ad_mm
  o.quiet = true;
  const Bop24Summary s =
      RunBop24(kYcbvSlice / "results/cnos-fastsammegapose_ycbv-test_slice.csv", o);
  ASSERT_EQ(s.types.size(), 5u);
  for (const Bop24TypeScores& t : s.types) {
    ASSERT_EQ(t.per_threshold.size(), t.spec.type == ErrorType::kAd ? 1u : 10u);
    for (const Bop24ThresholdScores& th : t.per_threshold) {
      EXPECT_EQ(th.num_targets.at(1), 5);  // 5 GT instances, all > 10 % visible
      EXPECT_EQ(th.matches.size(), 5u);
      const double ap = th.ap.at(1);
      EXPECT_TRUE(ap >= 0.0 && ap <= 1.0);
    }
    EXPECT_TRUE(std::isfinite(t.map));
  }
  // Per-estimate errors: one record per image, est_id 0, finite.
  const SceneErrors mssd = LoadErrorFile(dir / "cnos-fastsammegapose_ycbv-test_slice" /
                                         "error=mssd_ntop=0/errors_000048.json");
  const SceneErrors mspd = LoadErrorFile(dir / "cnos-fastsammegapose_ycbv-test_slice" /
                                         "error=mspd_ntop=0/errors_000048.json");
  const SceneErrors ad = LoadErrorFile(dir / "cnos-fastsammegapose_ycbv-test_slice" /
                                       "error=ad_ntop=0/errors_000048.json");
  ASSERT_EQ(mssd.size(), 5u);
  ASSERT_EQ(mspd.size(), 5u);
  ASSERT_EQ(ad.size(), 5u);
  std::set<int> ims;
  for (size_t i = 0; i < 5; ++i) {
    ims.insert(mssd[i].im_id);
    EXPECT_EQ(mssd[i].est_id, 0);
    ASSERT_EQ(mssd[i].errors.size(), 1u);
    const double e_mssd = mssd[i].errors[0].values[0], e_mspd = mspd[i].errors[0].values[0];
    const double e_ad = ad[i].errors[0].values[0];
    EXPECT_TRUE(std::isfinite(e_mssd) && e_mssd > 0 && e_mssd < 171.8331075762222);
    EXPECT_TRUE(std::isfinite(e_mspd) && e_mspd > 0 && e_mspd < 640);
    // No symmetry in the slice's models_info: MSSD is the max vertex distance,
    // ADD its mean and ADD-S (bop_toolkit lists obj 1 as symmetric, so "ad"
    // is ADI here) is at most ADD: MSSD >= ad.
    EXPECT_GE(e_mssd, e_ad);
    EXPECT_EQ(ad[i].im_id, mssd[i].im_id);
  }
  EXPECT_EQ(ims, (std::set<int>{1, 36, 47, 83, 112}));
  // The numbers, checkable by hand: MegaPose's 5 estimates of the can have
  // MSSD between 0.2 d and 0.25 d, so AP = 0 at θ <= 0.2 and 1 (5 of 5 TP) at
  // θ >= 0.25: mAP_mssd = 6 / 10. In mm all MSSD exceed 20 mm: 0. MSPD:
  // 7 of 10 thresholds catch all 5.
  for (size_t i = 0; i < 5; ++i) {
    const double f = mssd[i].errors[0].values[0] / 171.8331075762222;
    EXPECT_TRUE(f >= 0.2 && f < 0.25) << f;
    EXPECT_GT(mssd[i].errors[0].values[0], 20.0);
  }
  const Json j = s.Bop24Json();
  EXPECT_EQ(j["bop24_mAP_mssd"].get<double>(), 0.6);
  EXPECT_EQ(j["bop24_mAP_mssd_mm"].get<double>(), 0.0);
  EXPECT_EQ(j["bop24_mAP_mspd"].get<double>(), 0.7);
  EXPECT_EQ(j["bop24_mAP"].get<double>(), (0.6 + 0.7) / 2);
  // The mean of the 5 per-image times of the CSV rows (Python: sum(times) / 5 in file order,
  // numpy's order for n < 8).
  EXPECT_EQ(s.average_time_per_image, 26.218841445922852);
  // Hand check of every AP: with one detection per image and N = 5, the AP
  // is CocoAp of the TP pattern in descending score order.
  for (const Bop24TypeScores& t : s.types) {
    for (size_t k = 0; k < t.per_threshold.size(); ++k) {
      const Bop24ThresholdScores& th = t.per_threshold[k];
      std::vector<std::pair<double, bool>> dets;
      const SceneErrors& recs = t.spec.type == ErrorType::kMspd ? mspd
                                : t.spec.type == ErrorType::kAd ? ad
                                                                : mssd;
      for (const ErrorRecord& r : recs) {
        double e = r.errors[0].values[0];  // mspd: YCB-V is 640 px wide, factor 1
        if (t.spec.type != ErrorType::kMspd && !t.spec.absolute_mm) e /= 171.8331075762222;
        dets.emplace_back(r.score, e < t.spec.thresholds[k]);
      }
      std::stable_sort(dets.begin(), dets.end(),
                       [](const auto& a, const auto& b) { return a.first > b.first; });
      std::vector<bool> tp;
      for (const auto& d : dets) tp.push_back(d.second);
      EXPECT_EQ(th.ap.at(1), CocoAp(tp, 5)) << t.spec.Name() << " th " << t.spec.thresholds[k];
    }
  }
}

}  // namespace
}  // namespace bopeval

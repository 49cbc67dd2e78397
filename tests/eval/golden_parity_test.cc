// Parity with bop_toolkit on the golden case (tests/data/golden, a copy of the project's
// shared golden case): its error files, matches, scores and scores_bop19.json.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dataset/json_io.h"
#include "eval/bop19.h"
#include "eval/errors_stage.h"
#include "eval/scores_stage.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kGoldenCsv;
using test_support::kGoldenDev;
const fs::path kRef = kGoldenDev / "reference/synth_icmi-test";

using test_support::TempDir;

DatasetData Golden() {
  DatasetOptions lo;
  lo.datasets_path = kGoldenDev;
  return LoadDatasetData("icmi", "test", "", lo);
}

void ExpectClose(double ours, double ref, double rel, const std::string& what) {
  if (std::isinf(ref)) {
    EXPECT_TRUE(std::isinf(ours) && (ours > 0) == (ref > 0)) << what << " ours=" << ours;
  } else {
    EXPECT_NEAR(ours, ref, rel * std::max(1.0, std::abs(ref))) << what;
  }
}

class ErrorParity : public ::testing::TestWithParam<ErrorType> {};

TEST_P(ErrorParity, PerEstimateErrorsEqualBopToolkit) {
  const DatasetData data = Golden();
  const ResultsData results = LoadResults(kGoldenCsv, data);
  const ErrorType type = GetParam();
  ErrorsOptions eo;
  eo.quiet = true;
  const ErrorSet ours = ComputeErrors(data, results, type, eo);
  const fs::path dir = kRef / ErrorSignature(type, -1);
  size_t pairs = 0;
  double max_rel = 0.0;
  for (int scene_id : ours.scene_order) {
    const SceneErrors ref = LoadErrorFile(dir / fmt::format("errors_{:06d}.json", scene_id));
    const SceneErrors& mine = ours.scenes.at(scene_id);
    ASSERT_EQ(mine.size(), ref.size()) << "scene " << scene_id;
    for (size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ(mine[i].im_id, ref[i].im_id);
      EXPECT_EQ(mine[i].obj_id, ref[i].obj_id);
      EXPECT_EQ(mine[i].est_id, ref[i].est_id);
      EXPECT_EQ(mine[i].score, ref[i].score);
      ASSERT_EQ(mine[i].errors.size(), ref[i].errors.size());
      for (size_t g = 0; g < ref[i].errors.size(); ++g) {
        EXPECT_EQ(mine[i].errors[g].gt_id, ref[i].errors[g].gt_id);
        EXPECT_EQ(mine[i].errors[g].visib_fract, ref[i].errors[g].visib_fract);
        const double a = mine[i].errors[g].values.at(0), b = ref[i].errors[g].values.at(0);
        if (std::isfinite(b))
          max_rel = std::max(max_rel, std::abs(a - b) / std::max(1.0, std::abs(b)));
        // Closed form: measured max relative 6.7e-15 (mspd), 6.7e-16 (ad, add, adi), 0 (mssd).
        ExpectClose(mine[i].errors[g].values.at(0), ref[i].errors[g].values.at(0), 1e-14,
                    fmt::format("{} scene {} record {} gt {}", ErrorTypeName(type), scene_id, i,
                                ref[i].errors[g].gt_id));
        ++pairs;
      }
    }
  }
  std::printf("%s: max relative |diff| %.3g\n", ErrorTypeName(type).c_str(), max_rel);
  EXPECT_EQ(pairs, 93u);  // reference/summary.json: n_est_gt_pairs
}

INSTANTIATE_TEST_SUITE_P(Golden, ErrorParity,
                         ::testing::Values(ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd,
                                           ErrorType::kAdd, ErrorType::kAdi),
                         [](const auto& info) { return ErrorTypeName(info.param); });

TEST(GoldenScores, EvalReproducesScoresAndRecalls) {
  EvalOptions opt;
  opt.input.datasets_path = kGoldenDev;
  const TempDir out_dir("eval");
  opt.out_dir = out_dir.path();
  opt.errors = {ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd, ErrorType::kAdd,
                ErrorType::kAdi};
  opt.quiet = true;
  const EvalSummary s = RunEval(kGoldenCsv, opt);
  const Json ref = LoadJsonFile(kGoldenDev / "reference/scores_bop19.json");
  const Json mine = LoadJsonFile(opt.out_dir / "synth_icmi-test/scores_bop19.json");
  EXPECT_EQ(mine["bop19_average_recall_mssd"].get<double>(),
            ref["bop19_average_recall_mssd"].get<double>());
  EXPECT_EQ(mine["bop19_average_recall_mspd"].get<double>(),
            ref["bop19_average_recall_mspd"].get<double>());
  EXPECT_EQ(mine["bop19_average_time_per_image"].get<double>(),
            ref["bop19_average_time_per_image"].get<double>());
  const Json summary = LoadJsonFile(kGoldenDev / "reference/summary.json");
  for (ErrorType t : opt.errors) {
    const std::string name = ErrorTypeName(t);
    const Json& rr = summary["recalls"][name]["recall"];
    const ErrorTypeScores* ts = s.Find(t);
    ASSERT_NE(ts, nullptr);
    ASSERT_EQ(ts->recalls.size(), rr.size());
    for (size_t i = 0; i < rr.size(); ++i)
      EXPECT_NEAR(ts->recalls[i], rr[i].get<double>(), 1e-12) << name << " th " << i;
    EXPECT_NEAR(ts->average_recall, summary["average_recall"][name].get<double>(), 1e-12) << name;
  }
  for (const char* t : {"ad", "add", "adi"}) {
    const ErrorTypeScores* ts = s.Find(ParseErrorType(t));
    EXPECT_EQ(ts->recalls[1], summary["recall_at_0.1d"][t].get<double>()) << t;
  }
  // Our scores files are byte-identical to bop_toolkit's; matches agree in
  // every field, errors as the error files (they come from our own error values).
  double max_rel = 0.0;
  for (const char* sig : {"error=mssd_ntop=-1", "error=mspd_ntop=-1", "error=ad_ntop=-1",
                          "error=add_ntop=-1", "error=adi_ntop=-1"}) {
    for (const auto& e : fs::directory_iterator(kRef / sig)) {
      const std::string f = e.path().filename().string();
      const fs::path mine_f = opt.out_dir / "synth_icmi-test" / sig / f;
      ASSERT_TRUE(fs::exists(mine_f)) << mine_f;
      if (f.rfind("scores_", 0) == 0) {
        EXPECT_EQ(ReadFileText(mine_f), ReadFileText(e.path())) << sig << "/" << f;
      } else if (f.rfind("matches_", 0) == 0) {
        const Json a = LoadJsonFile(mine_f), b = LoadJsonFile(e.path());
        ASSERT_EQ(a.size(), b.size());
        for (size_t i = 0; i < a.size(); ++i) {
          for (const char* k : {"est_id", "gt_id", "im_id", "obj_id", "scene_id", "valid",
                                "gt_visib_fract", "score"})
            EXPECT_EQ(a[i][k], b[i][k]) << sig << "/" << f << " [" << i << "]." << k;
          if (b[i]["error"].is_array()) {
            const double x = a[i]["error"][0].get<double>(), y = b[i]["error"][0].get<double>();
            if (std::isfinite(y))
              max_rel = std::max(max_rel, std::abs(x - y) / std::max(1.0, std::abs(y)));
            ExpectClose(x, y, 1e-14, f + " error");
          }
        }
      }
    }
  }
  std::printf("matches errors: max relative |diff| %.3g\n", max_rel);
}

TEST(GoldenScores, FullBop19WithVsd) {
  EvalOptions opt;
  opt.input.datasets_path = kGoldenDev;
  const TempDir out_dir("bop19");
  opt.out_dir = out_dir.path();
  opt.quiet = true;  // default errors: vsd, mssd, mspd
  const EvalSummary s = RunEval(kGoldenCsv, opt);
  const Json ref = LoadJsonFile(kGoldenDev / "reference/scores_bop19.json");
  const Json mine = LoadJsonFile(opt.out_dir / "synth_icmi-test/scores_bop19.json");
  ASSERT_EQ(mine.size(), 5u);
  // VSD depends on the renderer (Embree vs vispy; per-value differences up to 5.3e-4, see
  // tests/metrics/vsd_test.cc), but on this case no est-GT pair lands on the other side of a
  // threshold: the 100 VSD recalls and hence the file come out identical (measured 0). A
  // recall moves in steps of 1/68 (68 GT instances), so any tolerance below that is equality.
  EXPECT_EQ(mine["bop19_average_recall_vsd"], ref["bop19_average_recall_vsd"]);
  EXPECT_EQ(mine["bop19_average_recall"], ref["bop19_average_recall"]);
  EXPECT_EQ(mine["bop19_average_recall_mssd"], ref["bop19_average_recall_mssd"]);
  EXPECT_EQ(mine["bop19_average_recall_mspd"], ref["bop19_average_recall_mspd"]);
  EXPECT_EQ(mine["bop19_average_time_per_image"], ref["bop19_average_time_per_image"]);
  // Per (tau, theta) VSD recalls equal to bop_toolkit's scores files.
  const ErrorTypeScores* vsd = s.Find(ErrorType::kVsd);
  ASSERT_NE(vsd, nullptr);
  ASSERT_EQ(vsd->recalls.size(), 100u);
  size_t k = 0;
  double max_vsd = 0.0;
  for (double tau : Bop19Fractions()) {
    for (double th : Bop19Fractions()) {
      const Json r = LoadJsonFile(kRef / ErrorSignature(ErrorType::kVsd, -1, 15.0, tau) /
                                  ("scores_" + ScoreSignature(th, -1) + ".json"));
      max_vsd = std::max(max_vsd, std::abs(vsd->recalls[k] - r["recall"].get<double>()));
      EXPECT_EQ(vsd->recalls[k++], r["recall"].get<double>()) << tau << " " << th;
    }
  }
  std::printf("VSD recalls: max |diff| %.3g; AR_vsd |diff| %.3g\n", max_vsd,
              std::abs(mine["bop19_average_recall_vsd"].get<double>() -
                       ref["bop19_average_recall_vsd"].get<double>()));
}

TEST(GoldenScores, ScoresFromBopToolkitErrorTree) {
  const TempDir tmp("scores");
  const fs::path dir = tmp / "synth_icmi-test";
  fs::create_directories(dir);
  for (const char* sig : {"error=mssd_ntop=-1", "error=mspd_ntop=-1", "error=ad_ntop=-1"}) {
    fs::create_directories(dir / sig);
    for (int s = 1; s <= 4; ++s) {
      const std::string f = fmt::format("errors_{:06d}.json", s);
      fs::copy_file(kRef / sig / f, dir / sig / f);
    }
  }
  EvalOptions opt;
  opt.input.datasets_path = kGoldenDev;
  opt.errors = {ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd};
  opt.times_csv = kGoldenCsv;
  const EvalSummary s = RunScores(dir, opt);
  const Json ref = LoadJsonFile(kGoldenDev / "reference/scores_bop19.json");
  EXPECT_EQ(s.Find(ErrorType::kMssd)->average_recall,
            ref["bop19_average_recall_mssd"].get<double>());
  EXPECT_EQ(s.Find(ErrorType::kMspd)->average_recall,
            ref["bop19_average_recall_mspd"].get<double>());
  EXPECT_EQ(s.average_time_per_image, ref["bop19_average_time_per_image"].get<double>());
  for (const char* sig : {"error=mssd_ntop=-1", "error=mspd_ntop=-1", "error=ad_ntop=-1"}) {
    for (const auto& e : fs::directory_iterator(kRef / sig)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("errors_", 0) == 0) continue;
      EXPECT_EQ(ReadFileText(dir / sig / f), ReadFileText(e.path())) << sig << "/" << f;
    }
  }
}

TEST(GoldenScores, GroundTruthAsEstimatesScoresOne) {
  const DatasetData data = Golden();
  // One row per GT instance of every target image.
  std::vector<Estimate> ests;
  for (const SceneTargets& st : data.targets) {
    for (const ImageTargets& it : st.images) {
      const auto& gts = data.scenes.at(st.scene_id).gt.at(it.im_id);
      for (const GtInstance& g : gts) {
        Estimate e;
        e.scene_id = st.scene_id;
        e.im_id = it.im_id;
        e.obj_id = g.obj_id;
        // Higher visibility first, so the top inst_count rows of each target
        // are the valid (most visible) instances.
        e.score = data.scenes.at(st.scene_id).gt_info.at(it.im_id)[&g - gts.data()].visib_fract;
        e.cam_from_model = g.cam_from_model;
        e.time = 0.5;
        ests.push_back(e);
      }
    }
  }
  const TempDir tmp_dir("gt");
  const fs::path& tmp = tmp_dir.path();
  const fs::path csv = tmp / "gt_icmi-test.csv";
  std::ofstream(csv) << ResultsCsvText(ests);
  EvalOptions opt;
  opt.input.datasets_path = kGoldenDev;
  opt.out_dir = tmp / "eval";
  opt.errors = {ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd, ErrorType::kAdd,
                ErrorType::kAdi};
  opt.quiet = true;
  const EvalSummary s = RunEval(csv, opt);
  for (const ErrorTypeScores& t : s.types) {
    EXPECT_EQ(t.average_recall, 1.0) << ErrorTypeName(t.type);
  }
}

}  // namespace
}  // namespace bopeval

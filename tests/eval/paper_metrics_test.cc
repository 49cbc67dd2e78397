// The papers' ADD / ADD-S / ADD(-S) metrics (eval/paper_metrics.h): VOCap
// vectors of spec Appendix B, bop_toolkit's recall at 0.1 d on the golden
// case, a ground-truth CSV, and the YCB-V slice.
#include "eval/paper_metrics.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/input_error.h"
#include "core/numeric.h"
#include "dataset/json_io.h"
#include "eval/scores_stage.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kGoldenDev;
using test_support::kTestData;
using test_support::kYcbvSlice;
using test_support::kYcbvSliceCsv;
constexpr double kInf = std::numeric_limits<double>::infinity();

using test_support::TempDir;

// data_specs/bop_protocol.md Appendix B (VOCap, §7.2), hand-checkable.
TEST(Vocap, AppendixBVectors) {
  const VocapResult a = VocapAuc({0.01, 0.01, 0.05, kInf});
  EXPECT_EQ(a.auc, 0.7000000000000001);  // the tie at 0.01 adds 0.01 * 0.25
  EXPECT_EQ(a.n, 4);
  EXPECT_EQ(a.m, 3);
  EXPECT_FALSE(a.no_finite_errors);
  const VocapResult b = VocapAuc({0.02, 0.2, 0.04, 0.0});  // 0.2 > 0.1: +inf; 0 adds nothing
  EXPECT_EQ(b.auc, 0.7000000000000001);
  EXPECT_EQ(b.m, 3);
}

TEST(Vocap, EdgeCases) {
  const VocapResult none = VocapAuc({kInf, 0.5});
  EXPECT_EQ(none.auc, 0.0);
  EXPECT_TRUE(none.no_finite_errors);
  EXPECT_TRUE(VocapAuc({}).no_finite_errors);
  EXPECT_EQ(VocapAuc({0.0, 0.0, 0.0}).auc, 1.0);  // perfect: only [0, 0.1] at accuracy 1
  // Right-endpoint sums: each error's accuracy covers the interval before it.
  EXPECT_EQ(VocapAuc({0.1}).auc, 1.0);  // 0.1 itself is kept (> 0.1 is not): 0.1 * 1 * 10
  EXPECT_EQ(VocapAuc({std::nextafter(0.1, 1.0)}).auc, 0.0);
  EXPECT_TRUE(VocapAuc({std::nextafter(0.1, 1.0)}).no_finite_errors);
  EXPECT_EQ(VocapAuc({0.05, kInf}).auc, 0.5);  // (0.05 * 0.5 + 0.05 * 0.5) * 10
}

TEST(PaperSymmetries, Conventions) {
  EXPECT_EQ(*PaperSymmetricObjIds("ycbv"), (std::vector<int>{13, 16, 19, 20, 21}));
  EXPECT_EQ(*PaperSymmetricObjIds("lmo"), (std::vector<int>{10, 11}));
  EXPECT_EQ(*PaperSymmetricObjIds("lm"), (std::vector<int>{10, 11}));
  EXPECT_FALSE(PaperSymmetricObjIds("icmi"));
  PaperOptions o;
  const DatasetParams ycbv = GetDatasetParams("ycbv", "test", "");
  EXPECT_EQ(ResolveSymmetricObjIds(ycbv, o), (std::vector<int>{13, 16, 19, 20, 21}));
  o.sym_convention = SymConvention::kBop;
  EXPECT_EQ(ResolveSymmetricObjIds(ycbv, o), (std::vector<int>{1, 13, 14, 16, 18, 19, 20, 21}));
  o.symmetric_obj_ids = std::vector<int>{7};
  EXPECT_EQ(ResolveSymmetricObjIds(ycbv, o), std::vector<int>{7});
  PaperOptions p;  // kAuto: bop_toolkit's list where the papers have none (icmi)
  EXPECT_EQ(ResolveSymmetricObjIds(GetDatasetParams("icmi", "test", ""), p),
            (std::vector<int>{1, 2, 6}));
  EXPECT_EQ(ResolveSymmetricObjIds(ycbv, PaperOptions{}), (std::vector<int>{13, 16, 19, 20, 21}));
  p.sym_convention = SymConvention::kPaper;
  EXPECT_THROW(ResolveSymmetricObjIds(GetDatasetParams("icmi", "test", ""), p),
               std::invalid_argument);
  EXPECT_EQ(ParseAucVariant("gdrnpp"), AucVariant::kGdrnpp);
  EXPECT_THROW(ParseAucVariant("auc"), std::invalid_argument);
  EXPECT_EQ(p.OutputFileName(), "scores_paper.json");
  p.auc = AucVariant::kGdrnpp;
  p.sym_convention = SymConvention::kBop;
  EXPECT_EQ(p.OutputFileName(), "scores_paper_gdrnpp_bopsym.json");
}

DatasetData GoldenDev() {
  DatasetOptions lo;
  lo.datasets_path = kGoldenDev;
  return LoadDatasetData("icmi", "test", "", lo);
}

TEST(PaperMetrics, GoldenRecallAtTenthOfDiameterEqualsBopToolkit) {
  const DatasetData data = GoldenDev();
  const ResultsData results = LoadResults(kGoldenDev / "results/synth_icmi-test.csv", data);
  PaperOptions o;
  o.sym_convention = SymConvention::kBop;  // bop_toolkit's "ad" uses its list (icmi: 1, 2, 6)
  o.quiet = true;
  const PaperSummary s = ComputePaperMetrics(data, results, o);
  const Json ref = LoadJsonFile(kGoldenDev / "reference/summary.json")["recall_at_0.1d"];
  EXPECT_EQ(s.all_instances.recall_add, ref["add"].get<double>());
  EXPECT_EQ(s.all_instances.recall_adds, ref["adi"].get<double>());
  EXPECT_EQ(s.all_instances.recall_add_s, ref["ad"].get<double>());
  // reference/summary.json's recall_at_0.1d: 25, 50 and 44 of the 68 instances.
  EXPECT_EQ(s.all_instances.recall_add, 0.36764705882352944);
  EXPECT_EQ(s.all_instances.recall_adds, 0.7352941176470589);
  EXPECT_EQ(s.all_instances.recall_add_s, 0.6470588235294118);
  EXPECT_EQ(s.all_instances.n_instances, 68);  // targets_count of bop_toolkit's scores
  EXPECT_EQ(s.symmetric_obj_ids, (std::vector<int>{1, 2, 6}));
  // Per object: ADD-S <= ADD errors, so no ADD-S value is below the ADD one.
  long n = 0;
  for (const auto& [obj_id, row] : s.objects) {
    n += row.n_instances;
    EXPECT_GE(row.recall_adds, row.recall_add) << obj_id;
    EXPECT_GE(row.auc_adds, row.auc_add) << obj_id;
    for (double v : {row.auc_add, row.auc_adds, row.auc_add_s}) EXPECT_TRUE(v >= 0 && v <= 1);
  }
  EXPECT_EQ(n, 68);
  // Every instance has its three errors; ADD-S <= ADD where both exist.
  ASSERT_EQ(s.instances.size(), 68u);
  for (const PaperInstance& pi : s.instances) {
    if (std::isfinite(pi.add) && pi.est_id_add == pi.est_id_adds) {
      EXPECT_LE(pi.adds, pi.add);
    }
  }
  // The pooled VOCap equals the curve of all instances' errors (metres).
  std::vector<double> e_m;
  for (const PaperInstance& pi : s.instances) e_m.push_back(pi.adds / 1000.0);
  EXPECT_EQ(s.all_instances.auc_adds, VocapAuc(e_m).auc);
}

// One row per valid GT instance (BOP'19 validity) with the GT pose.
fs::path WriteGtCsv(const DatasetData& data, const fs::path& dir) {
  ScoresOptions so;
  const GtValidity valid = ComputeGtValidity(data, so);
  std::vector<Estimate> ests;
  for (const SceneTargets& st : data.targets)
    for (const ImageTargets& it : st.images) {
      const auto& gt = data.scenes.at(st.scene_id).gt.at(it.im_id);
      const auto& v = valid.at(st.scene_id).at(it.im_id);
      for (size_t g = 0; g < gt.size(); ++g) {
        if (!v[g]) continue;
        Estimate e;
        e.scene_id = st.scene_id;
        e.im_id = it.im_id;
        e.obj_id = gt[g].obj_id;
        e.score = 1.0;
        e.cam_from_model = gt[g].cam_from_model;
        e.time = 0.5;
        ests.push_back(e);
      }
    }
  const fs::path csv = dir / "gt_icmi-test.csv";
  std::ofstream(csv) << ResultsCsvText(ests);
  return csv;
}

TEST(PaperMetrics, GroundTruthCsvGivesOne) {
  const TempDir tmp("paper_gt");
  const fs::path& dir = tmp.path();
  const fs::path csv = WriteGtCsv(GoldenDev(), dir);
  for (AucVariant v : {AucVariant::kVocap, AucVariant::kGdrnpp}) {
    PaperOptions o;
    o.input.datasets_path = kGoldenDev;
    o.out_dir = dir / "eval";
    o.sym_convention = SymConvention::kBop;
    o.auc = v;
    o.quiet = true;
    const PaperSummary s = RunPaperMetrics(csv, o);
    for (const PaperScores* r : {&s.all_instances, &s.mean_over_objects}) {
      EXPECT_EQ(r->recall_add, 1.0);
      EXPECT_EQ(r->recall_adds, 1.0);
      EXPECT_EQ(r->recall_add_s, 1.0);
      EXPECT_EQ(r->auc_add, 1.0) << AucVariantName(v);
      EXPECT_EQ(r->auc_adds, 1.0) << AucVariantName(v);
      EXPECT_EQ(r->auc_add_s, 1.0) << AucVariantName(v);
    }
    EXPECT_EQ(s.objects.size(), 6u);
    for (const auto& [obj_id, r] : s.objects) EXPECT_EQ(r.auc_add_s, 1.0) << obj_id;
    for (const PaperInstance& pi : s.instances) {
      EXPECT_EQ(pi.add, 0.0);
      EXPECT_EQ(pi.adds, 0.0);
    }
    EXPECT_TRUE(fs::exists(dir / "eval/gt_icmi-test" / o.OutputFileName()));
    const Json j = LoadJsonFile(dir / "eval/gt_icmi-test" / o.OutputFileName());
    EXPECT_EQ(j["all_instances"]["auc_add_s"].get<double>(), 1.0);
    EXPECT_EQ(j["table"]["rows"].size(), 6u + 2u);  // 6 objects, mean, all
    EXPECT_EQ(j["settings"]["auc"].get<std::string>(), AucVariantName(v));
  }
}

TEST(PaperMetrics, MissingInstCountIsAnInputError) {
  const TempDir tmp("paper_bad_targets");
  const fs::path& dir = tmp.path();
  fs::copy(kYcbvSlice, dir / "slice", fs::copy_options::recursive);
  std::ofstream(dir / "slice/ycbv/images_only.json") << R"([{"scene_id": 48, "im_id": 1}])";
  PaperOptions o;
  o.input.datasets_path = dir / "slice";
  o.input.targets_filename = "images_only.json";
  o.input.overrides.obj_ids = std::vector<int>{1};
  o.quiet = true;
  EXPECT_THROW(RunPaperMetrics(kYcbvSliceCsv, o), InputError);
}

// The YCB-V slice (scene 48, images 1, 36, 47, 83, 112, object 1, MegaPose
// estimates): one instance per image, one estimate per image.
class YcbvSlice : public ::testing::TestWithParam<SymConvention> {};

TEST_P(YcbvSlice, EndToEnd) {
  const TempDir tmp("paper_ycbv");
  const fs::path& dir = tmp.path();
  PaperOptions o;
  o.input.datasets_path = kYcbvSlice;
  o.out_dir = dir;
  // The keyframe list format (GDRNPP's ycbv_test_targets_keyframe.json rows).
  o.input.targets_filename = (kYcbvSlice / "ycbv/ycbv_test_targets_keyframe_slice.json").string();
  o.input.overrides.obj_ids = std::vector<int>{1};
  o.sym_convention = GetParam();
  o.write_instances = true;
  o.quiet = true;
  const PaperSummary s = RunPaperMetrics(kYcbvSliceCsv, o);
  ASSERT_EQ(s.objects.size(), 1u);
  const PaperScores& r = s.objects.at(1);
  EXPECT_EQ(r.n_instances, 5);
  ASSERT_EQ(s.instances.size(), 5u);
  const double d = 171.8331075762222;  // models_info.json (computed from the mesh)
  long add_ok = 0, adds_ok = 0;
  std::vector<double> add_m, adds_m;
  for (const PaperInstance& pi : s.instances) {
    EXPECT_EQ(pi.obj_id, 1);
    EXPECT_EQ(pi.gt_id, 0);
    EXPECT_EQ(pi.est_id_add, 0);  // the image's only estimate
    EXPECT_TRUE(std::isfinite(pi.add) && pi.add > 0 && pi.add < 100);
    EXPECT_LE(pi.adds, pi.add);  // nearest neighbour <= same point
    add_ok += pi.add / d < 0.1;
    adds_ok += pi.adds / d < 0.1;
    add_m.push_back(pi.add / 1000.0);
    adds_m.push_back(pi.adds / 1000.0);
    // Paper convention: obj 1 (master chef can) is not symmetric, so ADD(-S)
    // = ADD; bop_toolkit's list has it, so ADD(-S) = ADD-S.
    EXPECT_EQ(pi.add_s, GetParam() == SymConvention::kPaper ? pi.add : pi.adds);
  }
  EXPECT_EQ(r.recall_add, add_ok / 5.0);
  EXPECT_EQ(r.recall_adds, adds_ok / 5.0);
  // MegaPose's estimates of the can: ADD 31.5..35.7 mm, all above 0.1 d =
  // 17.18 mm (the can's rotation about its axis is off); ADD-S 15.8..17.8 mm,
  // three of five below.
  EXPECT_EQ(r.recall_add, 0.0);
  EXPECT_EQ(r.recall_adds, 0.6);
  // VOCap by hand for 5 distinct errors r_1 < ... < r_5 < 0.1 m:
  // 10 * (sum_k (r_k - r_{k-1}) * k / 5 + (0.1 - r_5) * 1).
  std::vector<double> sorted = add_m;
  std::sort(sorted.begin(), sorted.end());
  double area = 0, prev = 0;
  for (int k = 0; k < 5; ++k) {
    area += (sorted[k] - prev) * (k + 1) / 5.0;
    prev = sorted[k];
  }
  area += (0.1 - prev) * 1.0;
  EXPECT_NEAR(r.auc_add, 10 * area, 1e-15);
  // Our own output, pinned. Independently: ADD of the 5 CSV rows against scene_gt.json on
  // the slice's mesh (7846 vertices, float32 -> double, sequential sums) in plain Python and
  // the formula above give 0.7345352164121477, 6e-16 away.
  EXPECT_NEAR(r.auc_add, 0.7345352164121471, 1e-15);
  EXPECT_EQ(r.auc_add, VocapAuc(add_m).auc);
  EXPECT_EQ(r.auc_adds, VocapAuc(adds_m).auc);
  EXPECT_TRUE(r.auc_add > 0 && r.auc_add < 1);
  EXPECT_GE(r.auc_adds, r.auc_add);
  // One object: mean over objects = pooled.
  EXPECT_EQ(s.mean_over_objects.auc_add_s, s.all_instances.auc_add_s);
  EXPECT_EQ(s.all_instances.auc_add_s, r.auc_add_s);
  // The JSON carries the same numbers and the per-instance errors.
  const Json j = LoadJsonFile(dir / "cnos-fastsammegapose_ycbv-test_slice" / o.OutputFileName());
  EXPECT_EQ(j["objects"]["1"]["auc_adds"].get<double>(), r.auc_adds);
  EXPECT_EQ(j["instances"].size(), 5u);
  EXPECT_EQ(j["settings"]["symmetric_obj_ids"].get<std::vector<int>>(), s.symmetric_obj_ids);

  // GDRNPP variant: mean over 1..10 cm of the recall; with one instance and
  // one estimate per image that is the mean of the fractions of errors < k cm.
  PaperOptions g = o;
  g.auc = AucVariant::kGdrnpp;
  const PaperSummary sg = RunPaperMetrics(kYcbvSliceCsv, g);
  std::vector<double> rec;
  for (int k = 1; k <= 10; ++k) {
    long ok = 0;
    for (const PaperInstance& pi : s.instances) ok += pi.add / 10.0 < k;
    rec.push_back(ok / 5.0);
  }
  EXPECT_EQ(sg.objects.at(1).auc_add, NumpyMean(rec));
  EXPECT_EQ(sg.objects.at(1).recall_add, r.recall_add);
}

INSTANTIATE_TEST_SUITE_P(Conventions, YcbvSlice,
                         ::testing::Values(SymConvention::kPaper, SymConvention::kBop));

}  // namespace
}  // namespace bopeval

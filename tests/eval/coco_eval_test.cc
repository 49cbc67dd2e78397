// bopeval's COCO scoring against bop_toolkit's eval_bop22_coco.py run with its pycocotools
// (tests/data/coco, tests/data/SOURCES.md): the 12 COCOeval numbers and the time for bbox and
// segm on a `bopeval synth` case (GT computed from the masks) and a hand-made case (crowd and
// ignored GT, a GT id 0, images without GT or results, > 100 results in an image, results
// outside the targets); the GT computed from the masks against calc_gt_coco.py's files.
#include "eval/coco_eval.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <map>

#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kCocoData;

struct Case {
  std::string folder, results;
  std::vector<int> obj_ids;
  std::string reference = "reference";
};

void ExpectScores(const Case& c, CocoAnnType type, bool modal = false) {
  Bop22CocoOptions o;
  o.datasets_path = kCocoData / c.folder;
  o.results = kCocoData / c.folder / "results" / c.results;
  o.ann_type = type;
  o.obj_ids = c.obj_ids;
  o.modal_bbox = modal;
  const Bop22CocoScores s = RunBop22Coco(o);
  const std::string file = s.ScoresFileName(type, modal);
  const Json ref = LoadJsonFile(kCocoData / c.folder / c.reference / file);
  for (size_t n = 0; n < s.stats.size(); ++n)
    EXPECT_NEAR(s.stats[n], ref[kCocoStatNames[n]].get<double>(), 1e-12) << kCocoStatNames[n];
  EXPECT_NEAR(s.average_time_per_image, ref["average_time_per_image"].get<double>(), 1e-12);
  // In fact the same bits: the file is bop_toolkit's byte for byte.
  EXPECT_EQ(s.JsonText(), ReadFileText(kCocoData / c.folder / c.reference / file));
}

const Case kSynth{"synth_case", "synth_synth-test_coco.json", {}};
const Case kCrowd{"crowd_case", "hand_synth-test.json", {1, 2, 3, 4}};

TEST(CocoEval, SynthSegmEqualsPycocotools) { ExpectScores(kSynth, CocoAnnType::kSegm); }
TEST(CocoEval, SynthBboxEqualsPycocotools) { ExpectScores(kSynth, CocoAnnType::kBbox); }
TEST(CocoEval, SynthModalBboxEqualsPycocotools) {
  // bbox_type modal: the boxes of mask_visib (calc_gt_coco.py --bbox_type modal).
  ExpectScores(kSynth, CocoAnnType::kBbox, true);
}
TEST(CocoEval, CrowdIgnoreEmptySegmEqualsPycocotools) { ExpectScores(kCrowd, CocoAnnType::kSegm); }
TEST(CocoEval, CrowdIgnoreEmptyBboxEqualsPycocotools) { ExpectScores(kCrowd, CocoAnnType::kBbox); }

TEST(CocoEval, NoResultInTheTargetsGivesMinusOne) {
  // Results only outside the targets: bop_toolkit's IndexError branch, every score -1.
  ExpectScores({"crowd_case", "none_synth-test.json", {1, 2, 3, 4}, "reference/none"},
               CocoAnnType::kBbox);
}

TEST(CocoEval, AResultWithoutTimeGivesTimeMinusOne) {
  ExpectScores({"crowd_case", "notime_synth-test.json", {1, 2, 3, 4}, "reference/notime"},
               CocoAnnType::kSegm);
}

TEST(CocoEval, GtFromMasksEqualsCalcGtCoco) {
  const fs::path scenes = kCocoData / "synth_case/synth/test";
  for (int scene : {1, 2, 3}) {
    const std::string name = fmt::format("{:06d}", scene);
    const CocoGt ref =
        LoadCocoGt(kCocoData / "synth_case/reference" / ("scene_gt_coco_" + name + ".json"));
    std::vector<int> ims;
    for (const auto& im : ref.images) ims.push_back(static_cast<int>(im.id));
    const CocoGt gt =
        ComputeSceneCocoGt(scenes / name, ims, {1, 2, 3, 4, 5, 6}, "synth", 640, 480, true);
    ASSERT_EQ(gt.images.size(), ref.images.size());
    ASSERT_EQ(gt.annotations.size(), ref.annotations.size());
    for (size_t i = 0; i < gt.annotations.size(); ++i) {
      const auto &a = gt.annotations[i], &b = ref.annotations[i];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.image_id, b.image_id);
      EXPECT_EQ(a.category_id, b.category_id);
      EXPECT_EQ(a.area, b.area);
      EXPECT_EQ(a.bbox, b.bbox);
      EXPECT_EQ(a.ignore, b.ignore);
      EXPECT_EQ(a.iscrowd, b.iscrowd);
      EXPECT_EQ(a.segm.counts, b.segm.counts);
    }
    // CocoGtJsonText writes what LoadCocoGt reads back.
    const test_support::TempDir tmp("coco_gt");
    WriteFileAtomic(tmp / "scene_gt_coco.json", CocoGtJsonText(gt, "synth"));
    const CocoGt back = LoadCocoGt(tmp / "scene_gt_coco.json");
    ASSERT_EQ(back.annotations.size(), gt.annotations.size());
    for (size_t i = 0; i < gt.annotations.size(); ++i) {
      EXPECT_EQ(back.annotations[i].bbox, gt.annotations[i].bbox);
      EXPECT_EQ(back.annotations[i].ignore, gt.annotations[i].ignore);
      EXPECT_EQ(back.annotations[i].segm.counts, gt.annotations[i].segm.counts);
    }
    EXPECT_EQ(back.categories.size(), 6u);
  }
}

TEST(CocoEval, NoResultsForTheTypeGivesMinusOne) {
  // Results with bbox only, scored as segm: nothing left, every score -1 (bop_toolkit's
  // IndexError branch).
  CocoEvalInput in;
  in.img_ids = {1};
  in.cat_ids = {1};
  const auto s = CocoEvaluate(in);
  for (double v : s) EXPECT_EQ(v, -1.0);
}

TEST(CocoEval, RleIouMatchesPycocotools) {
  const Json ref = LoadJsonFile(kCocoData / "rle_pycocotools.json");
  std::map<std::string, CocoRle> by_name;
  for (const auto& e : ref["masks"])
    if (e.contains("name"))
      by_name[e["name"]] = *RleFromString(e["counts"], e["size"][0], e["size"][1]);
  const std::vector<std::string> names = {"noise", "ones", "first_pixel"};
  const bool crowd[3] = {false, true, false};
  const Json& iou = ref["iou_dt_noise_ones_first_vs_gt_same_crowd_010"];
  for (int d = 0; d < 3; ++d)
    for (int g = 0; g < 3; ++g)
      EXPECT_EQ(CocoRleIou(by_name[names[d]], by_name[names[g]], crowd[g]), iou[d][g].get<double>())
          << d << " " << g;
}

TEST(CocoEval, BboxIouAsMaskApi) {
  EXPECT_DOUBLE_EQ(CocoBboxIou({0, 0, 10, 10}, {5, 0, 10, 10}, false), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(CocoBboxIou({0, 0, 10, 10}, {5, 0, 10, 10}, true), 0.5);  // over the dt
  EXPECT_EQ(CocoBboxIou({0, 0, 10, 10}, {10, 0, 10, 10}, false), 0.0);       // touching
}

}  // namespace
}  // namespace bopeval

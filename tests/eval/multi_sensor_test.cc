// The BOP-H3 / BOP-Industrial datasets (hot3d, ipd, xyzibd, itoddmv) against bop_toolkit:
// `bopeval synth --layout` datasets (made here, the same bytes as the ones bop_toolkit was
// run on: the results CSV and models_info.json are checked first), scored by RunEval (mssd,
// mspd, ad, add, adi) and RunBop24, compared with bop_toolkit's own outputs in
// tests/data/multi_sensor/<layout>.bundle.gz (tests/data/SOURCES.md): every per-threshold
// scores file and scores_bop24.json byte for byte, every error to 1e-9 (relative above 1),
// scores_bop19.json per key.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "../test_support.h"
#include "dataset/json_io.h"
#include "eval/bop19.h"
#include "eval/bop24.h"
#include "synth/synth_layouts.h"

namespace bopeval {
namespace {

using test_support::ReadGzFile;
using test_support::TempDir;

// "### <path> <bytes>\n<bytes>\n" records.
std::map<std::string, std::string> ReadBundle(const std::string& layout) {
  const std::string text = ReadGzFile(std::filesystem::path(BOPEVAL_TEST_DATA) / "multi_sensor" /
                                      (layout + ".bundle.gz"));
  std::map<std::string, std::string> files;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t eol = text.find('\n', pos);
    const std::string head = text.substr(pos, eol - pos);
    EXPECT_EQ(head.rfind("### ", 0), 0u) << head;
    const size_t sp = head.rfind(' ');
    const std::string path = head.substr(4, sp - 4);
    const size_t n = std::stoul(head.substr(sp + 1));
    files[path] = text.substr(eol + 1, n);
    pos = eol + 1 + n + 1;
  }
  return files;
}

class MultiSensor : public ::testing::TestWithParam<std::string> {};

void ExpectErrorsNear(const std::string& ref_text, const std::filesystem::path& mine_path,
                      int* compared) {
  const Json ref = ParseJsonText(ref_text, "reference");
  const Json mine = LoadJsonFile(mine_path);
  ASSERT_EQ(ref.size(), mine.size()) << mine_path;
  for (size_t i = 0; i < ref.size(); ++i) {
    for (const char* k : {"im_id", "obj_id", "est_id", "score"})
      EXPECT_EQ(ref[i][k], mine[i][k]) << mine_path << " [" << i << "]." << k;
    const Json& re = ref[i]["errors"];
    const Json& me = mine[i]["errors"];
    ASSERT_EQ(re.size(), me.size()) << mine_path;
    for (auto it = re.begin(); it != re.end(); ++it) {
      ASSERT_TRUE(me.contains(it.key())) << mine_path << " gt " << it.key();
      for (size_t v = 0; v < it->size(); ++v) {
        const double a = JsonNumber((*it)[v], "ref", "e"), b = JsonNumber(me[it.key()][v], "", "");
        if (std::isinf(a) || std::isinf(b)) {
          EXPECT_EQ(a, b) << mine_path;
        } else {
          EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(a))) << mine_path;
        }
        ++*compared;
      }
    }
  }
}

TEST_P(MultiSensor, EqualsBopToolkit) {
  const std::string layout = GetParam();
  const std::map<std::string, std::string> ref = ReadBundle(layout);
  const TempDir data("multi_sensor_data");
  const std::filesystem::path d = data.path();
  SynthOptions so;  // bopeval synth --layout L --scenes 2 (itoddmv: 1) --images 4 --seed 1
  so.num_scenes = layout == "itoddmv" ? 1 : 2;
  so.images_per_scene = 4;
  WriteSynthLayoutDataset(d, layout, so);
  const std::string result = "synth_" + layout + "-test";
  const std::filesystem::path csv = d / "results" / (result + ".csv");
  // The same dataset as bop_toolkit's run.
  ASSERT_EQ(ReadFileText(csv), ref.at("input/results/" + result + ".csv"));
  ASSERT_EQ(ReadFileText(d / layout / "models_eval/models_info.json"),
            ref.at("input/models_info.json"));

  const TempDir out("multi_sensor_eval");
  EvalOptions eo;
  eo.input.datasets_path = d;
  eo.out_dir = out / "b19";
  eo.errors = {ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd, ErrorType::kAdd,
               ErrorType::kAdi};
  eo.quiet = true;
  RunEval(csv, eo);
  Bop24Options bo;
  bo.input.datasets_path = d;
  bo.out_dir = out / "b24";
  bo.quiet = true;
  RunBop24(csv, bo);

  int scores = 0, errors = 0, values = 0;
  for (const auto& [path, text] : ref) {
    if (path.rfind("input/", 0) == 0) continue;
    const std::string proto = path.substr(0, 3);
    const std::filesystem::path mine = out / proto / result / path.substr(4);
    ASSERT_TRUE(std::filesystem::exists(mine)) << mine;
    const std::string name = mine.filename().string();
    if (name.rfind("errors_", 0) == 0) {
      ExpectErrorsNear(text, mine, &values);
      ++errors;
    } else if (name == "scores_bop19.json") {
      // bop_toolkit's (patched: no VSD, see SOURCES.md) bop19_average_recall is the mean
      // of mssd and mspd; bopeval leaves that key out when VSD is not evaluated.
      const Json r = ParseJsonText(text, "ref"), m = LoadJsonFile(mine);
      for (const char* k : {"bop19_average_recall_mssd", "bop19_average_recall_mspd",
                            "bop19_average_time_per_image"})
        EXPECT_EQ(r[k].get<double>(), m[k].get<double>()) << layout << " " << k;
      EXPECT_FALSE(m.contains("bop19_average_recall"));
    } else {
      EXPECT_EQ(ReadFileText(mine), text) << mine;  // scores_th=..., scores_bop24.json
      ++scores;
    }
  }
  // Ten thresholds of each of the five error types, BOP'24's 20 (mssd) + 10 (mspd), and
  // scores_bop24.json.
  EXPECT_EQ(scores, 50 + 30 + 1) << layout;
  EXPECT_GT(values, 50);
  EXPECT_EQ(errors, (layout == "itoddmv" ? 1 : 2) * 7) << layout;
}

INSTANTIATE_TEST_SUITE_P(Layouts, MultiSensor,
                         ::testing::Values("hot3d", "ipd", "xyzibd", "itoddmv"),
                         [](const auto& info) { return info.param; });

TEST(MultiSensorErrors, UnsupportedErrorTypeNamesTheDatasetBeforeReading) {
  EvalOptions eo;
  eo.input.datasets_path = "/nonexistent";
  eo.errors = {ErrorType::kMssd, ErrorType::kVsd};
  try {
    RunEval("x_hot3d-test.csv", eo);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "dataset 'hot3d': error type 'vsd' is not supported (bop_toolkit's table lists "
                 "ad, add, adi, mssd, mspd for it)");
  }
  eo.errors = {ErrorType::kProj};
  EXPECT_THROW(RunEval("x_ipd-test.csv", eo), std::invalid_argument);
}

}  // namespace
}  // namespace bopeval

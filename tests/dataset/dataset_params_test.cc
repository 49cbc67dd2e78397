#include "dataset/dataset_params.h"

#include <gtest/gtest.h>

#include "core/input_error.h"

namespace bopeval {
namespace {

TEST(ResultFileName, ParsesBopRule) {
  const auto r = ParseResultFileName("/x/cnos-fastsammegapose_ycbv-test_8fe0af14-16e3.csv");
  EXPECT_EQ(r.result_name, "cnos-fastsammegapose_ycbv-test_8fe0af14-16e3");
  EXPECT_EQ(r.method, "cnos-fastsammegapose");
  EXPECT_EQ(r.dataset, "ycbv");
  EXPECT_EQ(r.split, "test");
  EXPECT_EQ(r.split_type, "");
  const auto t = ParseResultFileName("m_tless-test-primesense.csv");
  EXPECT_EQ(t.split_type, "primesense");
  EXPECT_THROW(ParseResultFileName("results.csv"), InputError);
  EXPECT_THROW(ParseResultFileName("m_ycbv.csv"), InputError);
}

TEST(DatasetParams, Table) {
  const auto tless = GetDatasetParams("tless", "test", "");
  EXPECT_EQ(tless.SplitFolder(), "test_primesense");
  EXPECT_EQ(tless.im_width, 720);
  // 640 / image width: 640/720, 640/1280, 640/1920 (data_specs/bop_protocol.md Appendix B).
  EXPECT_EQ(tless.MspdFactor(), 0.8888888888888888);
  EXPECT_EQ(GetDatasetParams("itodd", "test", "").MspdFactor(), 0.5);
  EXPECT_EQ(GetDatasetParams("itodd", "test", "").vsd_delta.value(), 5.0);
  EXPECT_EQ(GetDatasetParams("hope", "test", "").MspdFactor(), 0.3333333333333333);
  const auto hbs = GetDatasetParams("hbs", "test", "");
  EXPECT_EQ(hbs.folder, "hb");
  EXPECT_EQ(hbs.scene_ids, (std::vector<int>{3, 5, 13}));
  const auto ycbv = GetDatasetParams("ycbv", "test", "");
  EXPECT_EQ(ycbv.SplitFolder(), "test");
  EXPECT_EQ(ycbv.scene_ids.front(), 48);
  EXPECT_EQ(ycbv.scene_ids.back(), 59);
  EXPECT_EQ(GetDatasetParams("lmo", "test", "").symmetric_obj_ids, (std::vector<int>{10, 11}));
  EXPECT_FALSE(GetDatasetParams("hopev2", "test", "").vsd_delta.has_value());
}

TEST(DatasetParams, UnknownDatasetNeedsOverrides) {
  EXPECT_THROW(GetDatasetParams("mydata", "test", ""), std::invalid_argument);
  DatasetOverrides ov;
  ov.im_width = 1280;
  ov.im_height = 720;
  ov.vsd_delta = 10;
  ov.obj_ids = std::vector<int>{1, 2};
  ov.scene_ids = std::vector<int>{7};
  const auto p = GetDatasetParams("mydata", "test", "", ov);
  EXPECT_EQ(p.im_width, 1280);
  EXPECT_EQ(p.vsd_delta.value(), 10.0);
  EXPECT_EQ(p.MspdFactor(), 0.5);
}

}  // namespace
}  // namespace bopeval

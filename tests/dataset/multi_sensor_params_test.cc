// bop_toolkit's table for the BOP-H3 / BOP-Industrial datasets (dataset_params.py at
// cea62d65), their per-sensor file layouts, and `cam_model` cameras in scene_camera files.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "core/input_error.h"
#include "dataset/bop_dataset.h"
#include "dataset/dataset_params.h"
#include "dataset/json_io.h"
#include "dataset/scene.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

std::string Rel(const fs::path& p) { return p.lexically_relative("/D").string(); }

TEST(MultiSensorTable, Hot3dChoosesQuest3OrAriaByScene) {
  const DatasetParams p = GetDatasetParams("hot3d", "test", "");
  EXPECT_TRUE(p.MultiSensor());
  ASSERT_EQ(p.scene_ids.size(), 561u + 467u);  // range(1288, 1849) + range(3365, 3832)
  EXPECT_EQ(p.scene_ids.front(), 1288);
  EXPECT_EQ(p.scene_ids.back(), 3831);
  EXPECT_EQ(GetDatasetParams("hot3d", "train", "").scene_ids.size(), 1288u + 1516u);
  EXPECT_EQ(p.obj_ids.size(), 33u);
  EXPECT_EQ(p.symmetric_obj_ids, (std::vector<int>{1, 2, 3, 5, 22, 24, 25, 29, 30, 32}));
  const SensorLayout q = p.Layout(1288), a = p.Layout(3365);
  EXPECT_EQ(q.sensor, "quest3");
  EXPECT_EQ(q.modality, "gray1");
  EXPECT_EQ(q.im_width, 1280);
  EXPECT_EQ(q.im_height, 1024);
  EXPECT_EQ(a.sensor, "aria");
  EXPECT_EQ(a.modality, "rgb");
  EXPECT_EQ(a.im_width, 1408);
  EXPECT_EQ(p.Layout(0).sensor, "quest3");      // train
  EXPECT_EQ(p.Layout(1849).sensor, "aria");     // train
  EXPECT_EQ(p.MspdFactor(1288), 640.0 / 1280);  // scene_im_widths in eval_calc_scores.py
  EXPECT_EQ(p.MspdFactor(3365), 640.0 / 1408);
  try {
    p.Layout(3832);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "scene_id 3832 not part of hot3d valid scenes");
  }
  const BopPaths paths("/D", p);
  EXPECT_EQ(Rel(paths.SceneCamera(3365)), "hot3d/test/003365/scene_camera_rgb.json");
  EXPECT_EQ(Rel(paths.SceneGt(1288)), "hot3d/test/001288/scene_gt_gray1.json");
  EXPECT_EQ(Rel(paths.SceneGtInfo(1288)), "hot3d/test/001288/scene_gt_info_gray1.json");
  EXPECT_EQ(Rel(paths.Rgb(3365, 7)), "hot3d/test/003365/rgb/000007.jpg");
  EXPECT_EQ(Rel(paths.Rgb(1288, 7)), "hot3d/test/001288/gray1/000007.jpg");
  EXPECT_EQ(Rel(paths.MaskVisib(1288, 7, 2)),
            "hot3d/test/001288/mask_visib_gray1/000007_000002.png");
  EXPECT_THROW(paths.Depth(1288, 7), std::invalid_argument);  // no depth
}

TEST(MultiSensorTable, BopIndustrialSensorsAndScenes) {
  const DatasetParams ipd = GetDatasetParams("ipd", "test", "");
  EXPECT_EQ(ipd.obj_ids, (std::vector<int>{0, 1, 4, 8, 10, 11, 14, 18, 19, 20}));
  EXPECT_EQ(ipd.symmetric_obj_ids, (std::vector<int>{8, 14, 18, 19, 20}));
  EXPECT_EQ(ipd.scene_ids.size(), 15u);
  EXPECT_EQ(ipd.scene_ids.front(), 0);
  EXPECT_EQ(GetDatasetParams("ipd", "train", "").scene_ids.size(), 10u);
  EXPECT_EQ(ipd.Layout(3).sensor, "photoneo");
  EXPECT_EQ(ipd.im_width, 2064);
  EXPECT_EQ(ipd.im_height, 1544);
  EXPECT_EQ(ipd.MspdFactor(), 640.0 / 2064);
  const BopPaths ip("/D", ipd);
  EXPECT_EQ(Rel(ip.SceneGt(0)), "ipd/test/000000/scene_gt_photoneo.json");
  EXPECT_EQ(Rel(ip.SceneCamera(0)), "ipd/test/000000/scene_camera_photoneo.json");
  EXPECT_EQ(Rel(ip.Depth(0, 3)), "ipd/test/000000/depth_photoneo/000003.png");
  EXPECT_EQ(Rel(ip.Rgb(0, 3)), "ipd/test/000000/rgb_photoneo/000003.png");
  EXPECT_EQ(Rel(ip.Mask(0, 3, 1)), "ipd/test/000000/mask_photoneo/000003_000001.png");

  const DatasetParams xyz = GetDatasetParams("xyzibd", "test", "");
  EXPECT_EQ(xyz.scene_ids.size(), 60u);  // 1..74 without the val scenes 5, 10, ..., 70
  EXPECT_EQ(xyz.scene_ids[3], 4);
  EXPECT_EQ(xyz.scene_ids[4], 6);
  EXPECT_EQ(GetDatasetParams("xyzibd", "val", "").scene_ids.size(), 15u);
  EXPECT_EQ(xyz.obj_ids.size(), 15u);
  EXPECT_EQ(xyz.symmetric_obj_ids, (std::vector<int>{1, 2, 5, 8, 9, 11, 12, 16, 17}));
  EXPECT_EQ(xyz.Layout(1).sensor, "xyz");
  EXPECT_EQ(xyz.im_width, 1440);
  EXPECT_EQ(Rel(BopPaths("/D", xyz).Rgb(1, 0)), "xyzibd/test/000001/gray_xyz/000000.png");
  // PBR training data are in the BOP-Classic layout; xyzibd keeps its train scene list.
  const DatasetParams xyz_pbr = GetDatasetParams("xyzibd", "train", "pbr");
  EXPECT_FALSE(xyz_pbr.MultiSensor());
  EXPECT_EQ(xyz_pbr.scene_ids.size(), 45u);  // range(51) without 6, 7, 8, 18, 19, 20
  EXPECT_EQ(Rel(BopPaths("/D", xyz_pbr).SceneGt(0)), "xyzibd/train_pbr/000000/scene_gt.json");

  const DatasetParams mv = GetDatasetParams("itoddmv", "test", "");
  EXPECT_EQ(mv.scene_ids, std::vector<int>{1});
  EXPECT_EQ(mv.obj_ids.size(), 28u);
  EXPECT_EQ(mv.Layout(1).sensor, "3dlong");
  EXPECT_EQ(mv.im_width, 1280);
  EXPECT_EQ(Rel(BopPaths("/D", mv).Depth(1, 0)), "itoddmv/test/000001/depth_3dlong/000000.tif");
  EXPECT_EQ(Rel(BopPaths("/D", mv).Rgb(1, 0)), "itoddmv/test/000001/gray_3dlong/000000.tif");
  EXPECT_EQ(GetDatasetParams("itoddmv", "train", "pbr").scene_ids.size(), 50u);

  for (const char* name : {"hot3d", "ipd", "xyzibd", "itoddmv"}) {
    const DatasetParams d = GetDatasetParams(name, "test", "");
    EXPECT_EQ(d.supported_error_types,
              (std::vector<std::string>{"ad", "add", "adi", "mssd", "mspd"}));
    EXPECT_NO_THROW(d.CheckErrorType("mspd"));
    EXPECT_THROW(d.CheckErrorType("vsd"), std::invalid_argument) << name;
    EXPECT_THROW(d.CheckErrorType("proj"), std::invalid_argument) << name;
    EXPECT_FALSE(d.vsd_delta.has_value());
  }
}

TEST(MultiSensorTable, ClassicDatasetsKeepTheirPaths) {
  const BopPaths lmo("/D", GetDatasetParams("lmo", "test", ""));
  EXPECT_EQ(Rel(lmo.SceneGt(2)), "lmo/test/000002/scene_gt.json");
  EXPECT_EQ(Rel(lmo.SceneGtInfo(2)), "lmo/test/000002/scene_gt_info.json");
  EXPECT_EQ(Rel(lmo.Depth(2, 5)), "lmo/test/000002/depth/000005.png");
  EXPECT_EQ(Rel(lmo.MaskVisib(2, 5, 1)), "lmo/test/000002/mask_visib/000005_000001.png");
  const BopPaths itodd("/D", GetDatasetParams("itodd", "test", ""));
  EXPECT_EQ(Rel(itodd.Rgb(1, 5)), "itodd/test/000001/gray/000005.tif");
  EXPECT_NO_THROW(GetDatasetParams("lmo", "test", "").CheckErrorType("vsd"));
  EXPECT_EQ(GetDatasetParams("lmo", "test", "").MspdFactor(2), 1.0);
}

fs::path WriteCam(const test_support::TempDir& dir, const std::string& entry) {
  const fs::path p = dir / "scene_camera_rgb.json";
  WriteFileAtomic(p, "{\"0\": " + entry + "}");
  return p;
}

TEST(SceneCamera, ReadsCamModels) {
  const test_support::TempDir dir("cam_model");
  const SceneCamera aria = LoadSceneCamera(WriteCam(
      dir,
      R"({"cam_model": {"image_height": 1408, "image_width": 1408, "projection_model_type": )"
      R"("CameraModelType.FISHEYE624", "projection_params": [610.5, 715.25, 716.75, 0.4, -0.5, )"
      R"(0.09, 1.2, -1.7, 0.7, 0.0004, -0.0001, -0.0004, 0.0001, 0.0002, -0.0001]}})"));
  const CameraModel& m = aria.at(0).model;
  EXPECT_TRUE(aria.at(0).HasCamModel());
  EXPECT_EQ(m.type, CameraModelType::kFisheye624);
  EXPECT_EQ(m.fx, 610.5);
  EXPECT_EQ(m.fy, 610.5);  // 15 parameters: one focal length (Aria)
  EXPECT_EQ(m.cx, 715.25);
  EXPECT_EQ(m.cy, 716.75);
  EXPECT_EQ(m.coeffs[0], 0.4);
  EXPECT_EQ(m.coeffs[11], -0.0001);
  EXPECT_EQ(m.width, 1408);
  const SceneCamera pin = LoadSceneCamera(WriteCam(
      dir, R"({"cam_model": {"image_height": 1024, "image_width": 1280, "projection_model_type": )"
           R"("PinholePlane", "projection_params": [600.5, 601.5, 640.25, 512.75]}})"));
  EXPECT_EQ(pin.at(0).model.type, CameraModelType::kPinholePlane);
  EXPECT_EQ(pin.at(0).K(0, 0), 600.5);
  EXPECT_EQ(pin.at(0).K(1, 1), 601.5);
  EXPECT_EQ(pin.at(0).K(0, 2), 640.25);
  EXPECT_EQ(pin.at(0).K(1, 2), 512.75);
  const SceneCamera k =
      LoadSceneCamera(WriteCam(dir, R"({"cam_K": [572.4, 0, 325.3, 0, 573.6, 242.0, 0, 0, 1]})"));
  EXPECT_FALSE(k.at(0).HasCamModel());
  EXPECT_EQ(k.at(0).model.K, k.at(0).K);
}

TEST(SceneCamera, RejectsBadCamModels) {
  const test_support::TempDir dir("cam_model_bad");
  const std::string head = R"({"cam_model": {"image_height": 1024, "image_width": 1280, )";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {head + R"("projection_model_type": "KB3", "projection_params": [1, 1, 1, 1]}})",
       "0.cam_model.projection_model_type"},
      {head + R"("projection_model_type": "PinholePlane", "projection_params": [1, 1, 1]}})",
       "0.cam_model.projection_params"},
      {head + R"("projection_model_type": "OculusVisionFishEye624", "projection_params": )"
              R"([1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]}})",
       "0.cam_model.projection_params"},
      {head + R"("projection_model_type": "PinholePlane", "projection_params": [0, 1, 1, 1]}})",
       "0.cam_model.projection_params"},
      {R"({"cam_model": {"image_width": 1280, "projection_model_type": "PinholePlane", )"
       R"("projection_params": [1, 1, 1, 1]}})",
       "0.cam_model.image_height"},
      {R"({"cam_K": [1, 0, 1, 0, 1, 1, 0, 0, 1], "cam_model": {}})", "0"},
  };
  for (const auto& [entry, field] : bad) {
    SCOPED_TRACE(entry);
    const fs::path p = WriteCam(dir, entry);
    try {
      LoadSceneCamera(p);
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
}

}  // namespace
}  // namespace bopeval

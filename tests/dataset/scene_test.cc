// Scene files (dataset/scene.h): the camera reader's checks.
#include "dataset/scene.h"

#include <gtest/gtest.h>

#include <string>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

fs::path WriteCamera(const test_support::TempDir& dir, const std::string& cam_k) {
  const fs::path p = dir / "scene_camera.json";
  WriteFileAtomic(p, "{\"3\": {\"cam_K\": " + cam_k + ", \"depth_scale\": 0.1}}");
  return p;
}

TEST(SceneCamera, ReadsPinholeK) {
  const test_support::TempDir dir("scene_cam");
  // LM-O's K (tests/data/mrcnet_fixture/datasets/lmo/test/000002/scene_camera.json).
  const SceneCamera cams =
      LoadSceneCamera(WriteCamera(dir,
                                  "[572.4114, 0.0, 325.2611, 0.0, 573.57043, 242.04899, "
                                  "0.0, 0.0, 1.0]"));
  ASSERT_EQ(cams.size(), 1u);
  EXPECT_EQ(cams.at(3).K(0, 0), 572.4114);
  EXPECT_EQ(cams.at(3).K(1, 2), 242.04899);
  EXPECT_EQ(cams.at(3).depth_scale, 0.1);
}

TEST(SceneCamera, RejectsWhatIsNoCameraMatrix) {
  const test_support::TempDir dir("scene_cam_bad");
  for (const char* k : {"[0, 0, 0, 0, 0, 0, 0, 0, 0]", "[-572, 0, 325, 0, 573, 242, 0, 0, 1]",
                        "[572, 0, 325, 0, 0, 242, 0, 0, 1]", "[572, 0, 325, 0, 573, 242, 0, 0, 2]",
                        "[572, 0, 325, 0, 573, 242, 1, 0, 1]"}) {
    SCOPED_TRACE(k);
    const fs::path p = WriteCamera(dir, k);
    try {
      LoadSceneCamera(p);
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.field(), "3.cam_K");
      EXPECT_NE(std::string(e.what()).find("not a camera matrix"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bopeval

#include "dataset/model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/input_error.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

const std::filesystem::path kIcmi = std::filesystem::path(BOPEVAL_TEST_DATA) / "golden/dev/icmi";

TEST(PlyModel, KeepsFileVertexOrderAndCount) {
  const ObjectModel m = LoadPlyModel(kIcmi / "models_eval/obj_000001.ply", 1);
  ASSERT_EQ(m.vertices.cols(), 1600);
  // First two vertex lines of the (ASCII) file, parsed to float64 as bop_toolkit does.
  EXPECT_EQ(m.vertices(0, 0), 43.0676);
  EXPECT_EQ(m.vertices(2, 0), -38.0288);
  EXPECT_EQ(m.vertices(2, 1), -31.8951);
  EXPECT_EQ(m.faces.cols(), 2688);
}

TEST(PlyModel, MissingFileAndNoFaces) {
  EXPECT_THROW(LoadPlyModel("/nonexistent/obj.ply", 1), InputError);
  const test_support::TempDir dir("noface");
  const auto tmp = dir / "noface.ply";
  std::ofstream(tmp) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                        "float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  try {
    LoadPlyModel(tmp, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face"), std::string::npos) << e.what();
  }
  const ObjectModel pts = LoadPlyModel(tmp, 1, /*require_faces=*/false);
  EXPECT_EQ(pts.vertices.cols(), 3);
}

TEST(ModelsInfo, ReadsSymmetries) {
  const auto info = LoadModelsInfo(kIcmi / "models_eval/models_info.json");
  ASSERT_EQ(info.size(), 6u);
  EXPECT_DOUBLE_EQ(info.at(1).diameter, 95.43508877980886);  // the file's value
  ASSERT_EQ(info.at(1).symmetries_continuous.size(), 1u);
  EXPECT_DOUBLE_EQ(info.at(1).symmetries_continuous[0].offset.x(), 8.973);
  EXPECT_EQ(info.at(2).symmetries_discrete.size(), 3u);
  EXPECT_TRUE(info.at(3).symmetries_discrete.empty());
}

}  // namespace
}  // namespace bopeval

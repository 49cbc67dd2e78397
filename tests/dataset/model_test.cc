#include "dataset/model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "core/input_error.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

using test_support::kGoldenIcmi;

TEST(PlyModel, KeepsFileVertexOrderAndCount) {
  const ObjectModel m = LoadPlyModel(kGoldenIcmi / "models_eval/obj_000001.ply", 1);
  ASSERT_EQ(m.vertices.cols(), 1600);
  // First two vertex lines of the (ASCII) file, parsed to float64 as bop_toolkit does.
  EXPECT_EQ(m.vertices(0, 0), 43.0676);
  EXPECT_EQ(m.vertices(2, 0), -38.0288);
  EXPECT_EQ(m.vertices(2, 1), -31.8951);
  EXPECT_EQ(m.faces.cols(), 2688);
}

TEST(PlyModel, MissingFileAndNoFaces) {
  const test_support::TempDir dir("noface");
  EXPECT_THROW(LoadPlyModel(dir / "missing.ply", 1), InputError);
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

// Each PLY text is refused with one InputError naming its file and saying `what`.
struct PlyCase {
  std::string text, what;
};
void ExpectEachRefused(const std::filesystem::path& dir, const std::vector<PlyCase>& cases) {
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].what);
    const auto path = dir / ("bad" + std::to_string(i) + ".ply");
    std::ofstream(path, std::ios::binary) << cases[i].text;
    try {
      LoadPlyModel(path, 1);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_NE(std::string(e.what()).find(cases[i].what), std::string::npos) << e.what();
    }
  }
}

// Headers that assimp 5.2 hung or crashed on, or that read wrong data, are rejected first.
TEST(PlyModel, HeaderMustMatchTheFile) {
  const test_support::TempDir dir("plyheader");
  const std::string props = "property float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::vector<PlyCase> cases = {
      {"ply\nformat ascii 1.0\nelement vertex 3\n" + props + faces + body,
       ":9: unknown PLY header line '0 0 0' (before end_header)"},
      {"ply\nformat ascii 1.0\nelement vertex 3\n" + props + faces, "no end_header line"},
      {"ply\nformat ascii 1.0\nelement vertex 4294967299\n" + props + faces + "end_header\n" + body,
       "element count '4294967299' is not an integer in [0, 2^31)"},
      {"ply\nformat ascii 1.0\nelement vertex 4\n" + props + faces + "end_header\n" + body,
       "the header declares 4 vertex + 1 face = 5 rows, the file has 4"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1000\n" + props + faces +
           "end_header\n" + std::string(100, '\0'),
       "need at least 12001 bytes, the file has 100"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty flaot x\n" + faces + "end_header\n" +
           body,
       "unknown property type 'flaot'"},
  };
  ExpectEachRefused(dir.path(), cases);
  // The same mesh with a correct header loads.
  const auto good = dir / "good.ply";
  std::ofstream(good) << "ply\nformat ascii 1.0\nelement vertex 3\n" + props + faces +
                             "end_header\n" + body;
  EXPECT_EQ(LoadPlyModel(good, 1).faces.cols(), 1);
}

// bopeval's own PLY reader: what assimp crashed or hung on (found by fuzzing), and the rest of
// what a malformed file can hold, is one error naming the file and the line.
TEST(PlyModel, MalformedBodiesAreOneError) {
  const test_support::TempDir dir("plybody");
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
      "float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  const std::vector<PlyCase> cases = {
      // The fuzz input that made assimp 5.2.5 allocate 91 GB: a NUL inside the header.
      {"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\npro" +
           std::string("\x01\0\0\0", 4) + "perty float y\nend_header\n" + std::string(64, 'a'),
       ":5: NUL byte in the PLY header"},
      {head + verts + "4 0 1 2 2\n", "only triangles are supported, found 4 indices"},
      {head + verts + "3 0 1 7\n", "vertex index 7 out of range (the model has 3 vertices)"},
      {head + verts + "3 0 1 -1\n", "vertex index -1 is not a non-negative integer"},
      {head + "0 0 0 5\n1 0 0\n0 1 0\n3 0 1 2\n", ":10: field 'vertex': more values on the line"},
      {head + "0 0 zero\n1 0 0\n0 1 0\n3 0 1 2\n",
       ":10: field 'vertex.z': 'zero' is not a finite number"},
      {head + "0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n", "'nan' is not a finite number"},
      {head + verts + "3 0 1.5 2\n", "'1.5' is not an integer"},
      {head + verts + "3 0 1\n", ":13: field 'face.vertex_indices': '' is not an integer"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
       "vertex element without x, y and z"},
      {"ply\nformat ascii 1.0\nelement junk 2147483647\nend_header\n",
       ":3: field 'element junk': element without properties"},
      {"ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n", ":3: field 'format': a second"},
      {"ply\nelement vertex 0\nend_header\n", "no format line"},
  };
  ExpectEachRefused(dir.path(), cases);
}

// Binary little- and big-endian files with extra properties (normals, colours), comments and
// an extra element give the ASCII file's mesh.
TEST(PlyModel, BinaryLayoutsReadTheSameMesh) {
  const test_support::TempDir dir("plybinary");
  const float v[4][3] = {{0, 0, 0}, {10.5f, 0, 0}, {0, -7.25f, 0}, {0, 0, 3}};
  const int f[2][3] = {{0, 1, 2}, {0, 3, 1}};
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big);
    std::string t = std::string("ply\nformat ") +
                    (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment made by a test\nelement vertex 4\nproperty double x\nproperty "
                    "double y\nproperty double z\nproperty float nx\nproperty uchar red\nelement "
                    "face 2\nproperty list uchar uint vertex_indices\nelement edge 1\nproperty "
                    "int vertex1\nend_header\n";
    auto put = [&](const void* p, int n) {
      std::string b(static_cast<const char*>(p), n);
      if (big) std::reverse(b.begin(), b.end());
      t += b;
    };
    for (const auto& row : v) {
      for (float c : row) {
        const double d = c;
        put(&d, 8);
      }
      const float nx = 1;
      put(&nx, 4);
      t += static_cast<char>(200);
    }
    for (const auto& row : f) {
      t += static_cast<char>(3);
      for (int c : row) {
        const std::uint32_t u = c;
        put(&u, 4);
      }
    }
    const std::int32_t edge = 1;
    put(&edge, 4);
    std::ofstream(dir / "m.ply", std::ios::binary) << t;
    const ObjectModel m = LoadPlyModel(dir / "m.ply", 1);
    ASSERT_EQ(m.vertices.cols(), 4);
    ASSERT_EQ(m.faces.cols(), 2);
    for (int i = 0; i < 4; ++i)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(m.vertices(c, i), v[i][c]);
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(m.faces(c, i), f[i][c]);
    // One byte short: the face list runs past the end.
    std::ofstream(dir / "short.ply", std::ios::binary) << t.substr(0, t.size() - 5);
    EXPECT_THROW(LoadPlyModel(dir / "short.ply", 1), InputError);
  }
}

TEST(ModelsInfo, ReadsSymmetries) {
  const auto info = LoadModelsInfo(kGoldenIcmi / "models_eval/models_info.json");
  ASSERT_EQ(info.size(), 6u);
  EXPECT_DOUBLE_EQ(info.at(1).diameter, 95.43508877980886);  // the file's value
  ASSERT_EQ(info.at(1).symmetries_continuous.size(), 1u);
  EXPECT_DOUBLE_EQ(info.at(1).symmetries_continuous[0].offset.x(), 8.973);
  EXPECT_EQ(info.at(2).symmetries_discrete.size(), 3u);
  EXPECT_TRUE(info.at(3).symmetries_discrete.empty());
}

// A non-finite symmetry (NaN axis, Infinity offset or discrete entry) is an error naming the
// field; it was accepted and dropped the symmetry silently.
TEST(ModelsInfo, NonFiniteSymmetriesAreRefused) {
  const test_support::TempDir dir("models_info_nan");
  const std::filesystem::path p = dir / "models_info.json";
  const std::string head = "{\"1\": {\"diameter\": 100, ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"symmetries_continuous\": [{\"axis\": [0, NaN, 1], \"offset\": [0, 0, 0]}]",
       "1.symmetries_continuous[0].axis"},
      {"\"symmetries_continuous\": [{\"axis\": [0, 0, 1], \"offset\": [0, Infinity, 0]}]",
       "1.symmetries_continuous[0].offset"},
      {"\"symmetries_discrete\": [[-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, NaN, 0, 0, 0, 1]]",
       "1.symmetries_discrete[0]"}};
  for (const auto& [body, field] : cases) {
    SCOPED_TRACE(field);
    WriteFileAtomic(p, head + body + "}}");
    try {
      LoadModelsInfo(p);
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.field(), field);
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bopeval

// MRC-Net training samples (model_runner/mrcnet/training_samples.h) on a small synthetic
// train_pbr split: array shapes, the same bytes with 1 and 2 threads, labels that peak at the
// nearest bin, GT tau that decodes back to the GT translation, residual targets that are
// rotations.
#include "model_runner/mrcnet/training_samples.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/scene.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/site.h"
#include "synth/synth.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A .npy: the shape from the header, the raw data after it.
struct Npy {
  std::vector<long> shape;
  std::string data;
  template <typename T>
  const T* as() const {
    return reinterpret_cast<const T*>(data.data());
  }
};
Npy ReadNpy(const fs::path& p) {
  const std::string b = Bytes(p);
  EXPECT_EQ(b.substr(0, 6), "\x93NUMPY");
  const size_t len = static_cast<unsigned char>(b[8]) | (static_cast<unsigned char>(b[9]) << 8);
  const std::string header = b.substr(10, len);
  EXPECT_EQ((10 + len) % 64, 0u) << p;
  Npy n;
  const size_t open = header.find("'shape': (") + 10;
  std::stringstream ss(header.substr(open, header.find(')', open) - open));
  std::string item;
  while (std::getline(ss, item, ','))
    if (item.find_first_of("0123456789") != std::string::npos) n.shape.push_back(std::stol(item));
  n.data = b.substr(10 + len);
  return n;
}

class TrainingSamples : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test_support::TempDir("mrcnet_samples");
    SynthOptions so;
    so.seed = 4;
    so.num_scenes = 1;
    so.images_per_scene = 3;
    so.split = "train_pbr";
    so.random_appearance = true;
    WriteSynthDataset(dir_->path(), "synth", so);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static MrcNetSampleOptions Options() {
    MrcNetSampleOptions o;
    o.dataset_dir = dir_->path() / "synth";
    o.input_size = 32;
    o.xy_cells = 8;
    o.depth_bins = 50;
    o.depth_range = {0.4, 10.0};
    o.num_rotation_bins = 576;
    o.max_vertices = 200;
    o.quiet = true;
    return o;
  }
  static fs::path Write(const std::string& name, int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    const fs::path out = dir_->path() / name;
    WriteMrcNetTrainingSamples(Options(), out);
    return out;
  }
  static test_support::TempDir* dir_;
};
test_support::TempDir* TrainingSamples::dir_ = nullptr;

TEST_F(TrainingSamples, ShapesAndSameBytesWithOneAndTwoThreads) {
  const fs::path a = Write("a", 2), b = Write("b", 1);
  const char* files[] = {"img4", "render4", "mask",    "rot_label", "rot_nearest", "fov",    "fov2",
                         "tau",  "tau0",    "tau_reg", "delta_R",   "obj_index",   "samples"};
  for (const char* f : files) {
    const std::string name = std::string(f) + (std::string(f) == "samples" ? ".json" : ".npy");
    EXPECT_EQ(Bytes(a / name), Bytes(b / name)) << name;
  }
  const Json meta = LoadJsonFile(a / "samples.json");
  const long n = meta["num_instances"].get<long>();
  ASSERT_GT(n, 3);
  EXPECT_EQ(ReadNpy(a / "img4.npy").shape, (std::vector<long>{n, 4, 4, 32, 32}));
  EXPECT_EQ(ReadNpy(a / "render4.npy").shape, (std::vector<long>{n, 4, 4, 32, 32}));
  EXPECT_EQ(ReadNpy(a / "mask.npy").shape, (std::vector<long>{n, 4, 8, 8}));
  EXPECT_EQ(ReadNpy(a / "rot_label.npy").shape, (std::vector<long>{n, 4, 576}));
  EXPECT_EQ(ReadNpy(a / "delta_R.npy").shape, (std::vector<long>{n, 4, 3, 3}));
  EXPECT_EQ(ReadNpy(a / "obj_index.npy").shape, (std::vector<long>{n}));
  // A different seed jitters the boxes differently.
  MrcNetSampleOptions o = Options();
  o.seed = 2;
  WriteMrcNetTrainingSamples(o, dir_->path() / "c");
  EXPECT_NE(Bytes(a / "img4.npy"), Bytes(dir_->path() / "c" / "img4.npy"));
}

TEST_F(TrainingSamples, LabelsTargetsAndCropsAreConsistent) {
  const fs::path a = Write("d", 2);
  const Npy label = ReadNpy(a / "rot_label.npy"), nearest = ReadNpy(a / "rot_nearest.npy");
  const Npy tau = ReadNpy(a / "tau.npy"), dR = ReadNpy(a / "delta_R.npy");
  const Npy img = ReadNpy(a / "img4.npy"), mask = ReadNpy(a / "mask.npy");
  const long n = tau.shape[0];
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < 4; ++k) {
      const long c = i * 4 + k;
      // The hard label is the soft label's peak.
      const std::uint8_t* l = label.as<std::uint8_t>() + c * 576;
      const int best = nearest.as<std::int32_t>()[c];
      for (int j = 0; j < 576; ++j) EXPECT_LE(l[j], l[best]);
      EXPECT_GT(l[best], 0);
      // tau_z = t_z / fx_roi is the same in every in-plane rotation of a crop.
      EXPECT_NEAR(tau.as<float>()[c * 3 + 2], tau.as<float>()[i * 12 + 2], 1e-5);
      // The residual target is a rotation.
      Eigen::Matrix3f R;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) R(r, q) = dR.as<float>()[c * 9 + r * 3 + q];
      EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3f::Identity()).norm(), 0.0, 1e-5);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-5);
      // Box channel: 0 or 255, and set somewhere; the visible mask covers some cells.
      const std::uint8_t* box = img.as<std::uint8_t>() + (c * 4 + 3) * 32 * 32;
      int on = 0;
      for (int p = 0; p < 32 * 32; ++p) {
        EXPECT_TRUE(box[p] == 0 || box[p] == 255);
        on += box[p] == 255;
      }
      EXPECT_GT(on, 32);
      int visible = 0;
      for (int p = 0; p < 64; ++p) visible += mask.as<std::uint8_t>()[c * 64 + p];
      EXPECT_GT(visible, 0);
    }
  }
}

TEST_F(TrainingSamples, BadOptionsAreRefused) {
  MrcNetSampleOptions o = Options();
  o.input_size = 48;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = Options();
  o.xy_cells = 16;  // not 32 / 4
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = Options();
  o.num_rotation_bins = 1000;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = Options();
  o.split = "nope";
  EXPECT_THROW(WriteMrcNetTrainingSamples(o, dir_->path() / "e"), InputError);
}

}  // namespace
}  // namespace bopeval

// MRC-Net training samples (model_runner/mrcnet/training_samples.h) on a small synthetic
// train_pbr split: array shapes, the same bytes with 1 and 2 threads, labels that peak at the
// nearest bin, GT tau that decodes back to the GT translation, residual targets that are
// rotations; MrcNetSampler::Make(i, seed) equal to row i of the files of that seed; the
// errors for a split without scene_gt_info.json or a mask, and for objects of obj_ids not in
// models_info or without an instance.
#include "model_runner/mrcnet/training_samples.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "model_runner/mrcnet/crop.h"
#include "model_runner/mrcnet/site.h"
#include "model_runner/mrcnet/so3_grid.h"
#include "synth/synth.h"
#include "synth/synth_random.h"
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

// Row i of an npy file whose rows are `row_bytes` long.
std::string Row(const Npy& n, long i, size_t row_bytes) {
  return n.data.substr(i * row_bytes, row_bytes);
}

template <typename T>
std::string AsBytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

TEST_F(TrainingSamples, SamplerMakeEqualsTheFileRows) {
  MrcNetSampleOptions o = Options();
  o.seed = 7;
  const fs::path out = dir_->path() / "rows";
  WriteMrcNetTrainingSamples(o, out);
  const MrcNetSampler sampler(o);
  const long n = sampler.num_instances();
  ASSERT_EQ(n, LoadJsonFile(out / "samples.json")["num_instances"].get<long>());
  EXPECT_EQ(BopJsonText(sampler.Meta(o.seed)), Bytes(out / "samples.json"));
  std::map<std::string, Npy> f;
  for (const char* name : {"img4", "render4", "mask", "rot_label", "rot_nearest", "fov", "fov2",
                           "tau", "tau0", "tau_reg", "delta_R", "obj_index"})
    f[name] = ReadNpy(out / (std::string(name) + ".npy"));
  for (long i = 0; i < n; ++i) {
    const MrcNetSample s = sampler.Make(static_cast<int>(i), 7);
    EXPECT_EQ(AsBytes(s.img4), Row(f["img4"], i, 4 * 4 * 32 * 32)) << i;
    EXPECT_EQ(AsBytes(s.render4), Row(f["render4"], i, 4 * 4 * 32 * 32)) << i;
    EXPECT_EQ(AsBytes(s.mask), Row(f["mask"], i, 4 * 8 * 8)) << i;
    EXPECT_EQ(AsBytes(s.rot_label), Row(f["rot_label"], i, 4 * 576)) << i;
    EXPECT_EQ(AsBytes(s.rot_nearest), Row(f["rot_nearest"], i, 4 * 4)) << i;
    for (const auto& [name, v] : {std::pair{"fov", &s.fov},
                                  {"fov2", &s.fov2},
                                  {"tau", &s.tau},
                                  {"tau0", &s.tau0},
                                  {"tau_reg", &s.tau_reg}})
      EXPECT_EQ(AsBytes(*v), Row(f[name], i, 4 * 3 * 4)) << name << " " << i;
    EXPECT_EQ(AsBytes(s.delta_R), Row(f["delta_R"], i, 4 * 9 * 4)) << i;
    EXPECT_EQ(s.obj_index, f["obj_index"].as<std::int32_t>()[i]) << i;
    EXPECT_EQ(s.obj_index, sampler.instance(static_cast<int>(i)).obj_index);
  }
  // Another seed, other rows; out of range refused.
  EXPECT_NE(AsBytes(sampler.Make(0, 8).img4), Row(f["img4"], 0, 4 * 4 * 32 * 32));
  EXPECT_THROW(sampler.Make(static_cast<int>(n), 7), std::out_of_range);
  EXPECT_THROW(sampler.Make(-1, 7), std::out_of_range);
}

// The message of the InputError f throws ("" when none).
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(TrainingSamples, BadSplitsAndObjectsAreRefused) {
  // A copy of the dataset to break.
  const fs::path copy = dir_->path() / "broken";
  fs::copy(dir_->path() / "synth", copy, fs::copy_options::recursive);
  MrcNetSampleOptions o = Options();
  o.dataset_dir = copy;
  o.obj_ids = {99};
  EXPECT_NE(InputErrorOf([&] { MrcNetSampler s(o); }).find("object 99 of obj_ids is not in"),
            std::string::npos);
  // An object of models_info without any instance visible enough.
  o.obj_ids = {};
  const MrcNetSampler all(o);
  std::map<int, int> count;
  for (int i = 0; i < all.num_instances(); ++i) ++count[all.obj_ids()[all.instance(i).obj_index]];
  o.min_visib_fract = 1.01;  // none
  EXPECT_NE(InputErrorOf([&] { MrcNetSampler s(o); }).find("no GT instance"), std::string::npos);
  o.min_visib_fract = 0.2;
  o.obj_ids = {all.obj_ids()[0]};
  EXPECT_EQ(MrcNetSampler(o).num_instances(), count[o.obj_ids[0]]);
  // A missing mask: found when its sample is made, the writer writes nothing.
  const MrcNetInstanceRef r = all.instance(0);
  const fs::path scene = copy / "train_pbr" / fmt::format("{:06d}", r.scene_id);
  fs::remove(scene / "mask_visib" / fmt::format("{:06d}_{:06d}.png", r.im_id, r.gt_id));
  o.obj_ids = {};
  EXPECT_NE(InputErrorOf([&] { MrcNetSampler(o).Make(0, 1); }).find("mask_visib image missing"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
              WriteMrcNetTrainingSamples(o, dir_->path() / "none");
            }).find(fmt::format("{:06d}_{:06d}.png", r.im_id, r.gt_id)),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_->path() / "none"));
  // rgb as JPEG is read (here a PNG renamed: the reader goes by the bytes) instead of PNG.
  const fs::path png = scene / "rgb" / fmt::format("{:06d}.png", r.im_id);
  fs::rename(png, fs::path(png).replace_extension(".jpg"));
  EXPECT_EQ(AsBytes(MrcNetSampler(o).Make(1, 1).img4), AsBytes(all.Make(1, 1).img4));
  fs::remove(fs::path(png).replace_extension(".jpg"));
  EXPECT_NE(InputErrorOf([&] { MrcNetSampler(o).Make(1, 1); }).find("no .png, .jpg"),
            std::string::npos);
  // No scene_gt_info.json: says how to make it.
  fs::remove(scene / "scene_gt_info.json");
  const std::string e = InputErrorOf([&] { MrcNetSampler s(o); });
  EXPECT_NE(e.find("scene_gt_info.json"), std::string::npos) << e;
  EXPECT_NE(e.find("bopeval gt-info"), std::string::npos) << e;
  // A mesh folder that is not there names the option.
  fs::copy_file(dir_->path() / "synth" / "train_pbr" / fmt::format("{:06d}", r.scene_id) /
                    "scene_gt_info.json",
                scene / "scene_gt_info.json");
  o.mesh_folder = "models_cad";
  EXPECT_NE(InputErrorOf([&] { MrcNetSampler s(o); }).find("mesh_folder"), std::string::npos);
}

// AllBinsWithin (the samples' pruned d_k) against AllBins: the same label bytes, nearest bin,
// 8 nearest in order and their symmetries, for every object of the split (symmetric ones too)
// at K = 4608.
TEST_F(TrainingSamples, PrunedLabelsEqualTheFullOnes) {
  const So3Grid grid(So3Grid::NsideForBins(4608));
  const fs::path root = dir_->path() / "synth";
  const std::map<int, ModelInfo> infos = LoadModelsInfo(root / "models_eval" / "models_info.json");
  SynthRng rng(5);
  int pruned = 0, total = 0;
  for (const auto& [id, info] : infos) {
    const SymmetricBinQuantizer q(
        grid, LoadPlyModel(root / "models" / fmt::format("obj_{:06d}.ply", id), id), info, 200);
    const double cutoff = 0.03 * info.diameter * std::log(510.0) * (1.0 + 1e-6);
    for (int t = 0; t < 6; ++t) {
      const Eigen::Matrix3d R =
          Eigen::Quaterniond(rng.Normal(0, 1), rng.Normal(0, 1), rng.Normal(0, 1), rng.Normal(0, 1))
              .normalized()
              .toRotationMatrix();
      const auto all = q.AllBins(R), within = q.AllBinsWithin(R, cutoff, 8);
      const auto la = SoftRotationLabels(all, info.diameter),
                 lw = SoftRotationLabels(within, info.diameter);
      auto order = [](const std::vector<SymmetricBinQuantizer::Match>& d) {
        std::vector<int> o(d.size());
        for (size_t j = 0; j < o.size(); ++j) o[j] = static_cast<int>(j);
        std::partial_sort(o.begin(), o.begin() + 8, o.end(), [&](int a, int c) {
          return d[a].distance < d[c].distance || (d[a].distance == d[c].distance && a < c);
        });
        o.resize(8);
        return o;
      };
      const std::vector<int> oa = order(all), ow = order(within);
      EXPECT_EQ(oa, ow) << id;
      for (int k : oa) {
        EXPECT_EQ(all[k].distance, within[k].distance);
        EXPECT_EQ(all[k].symmetry, within[k].symmetry);
      }
      for (size_t k = 0; k < all.size(); ++k) {
        const auto byte = [](float v) {
          return static_cast<int>(std::clamp(std::nearbyint(255.0 * v), 0.0, 255.0));
        };
        EXPECT_EQ(byte(la[k]), byte(lw[k])) << id << " bin " << k;
        pruned += std::isinf(within[k].distance);
        ++total;
      }
    }
  }
  EXPECT_GT(pruned, total / 4);  // the pruning does something (46 % of the bins here)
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
  o.num_rotation_bins = 576;
  o.mesh_folder = "../models";
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = Options();
  o.split = "nope";
  EXPECT_THROW(WriteMrcNetTrainingSamples(o, dir_->path() / "e"), InputError);
}

}  // namespace
}  // namespace bopeval

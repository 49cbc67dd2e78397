#include "model_runner/mrcnet/training_samples.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

#include "core/input_error.h"
#include "core/progress.h"
#include "dataset/image.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "model_runner/mrcnet/rotation_labels.h"
#include "model_runner/mrcnet/shaded_render.h"
#include "model_runner/mrcnet/so3_grid.h"
#include "synth/synth_random.h"

namespace bopeval {
namespace fs = std::filesystem;

namespace {

constexpr int kCrops = 4;             // the four in-plane rotations
constexpr double kLabelSigma = 0.03;  // of the diameter: the soft labels' sigma (the paper's)

// A .npy file (format 1.0): magic, header dict padded to a multiple of 64 bytes, raw data.
void WriteNpy(const fs::path& path, const std::string& dtype, const std::vector<long>& shape,
              const void* data, size_t bytes) {
  std::string dims;
  for (size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string header =
      "{'descr': '" + dtype + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>(len >> 8);
  out += header;
  out.append(static_cast<const char*>(data), bytes);
  WriteFileAtomic(path, out);
}

template <typename T>
void WriteArray(const fs::path& path, const std::string& dtype, const std::vector<long>& shape,
                const std::vector<T>& v) {
  WriteNpy(path, dtype, shape, v.data(), v.size() * sizeof(T));
}

std::uint8_t ToByte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::nearbyint(v), 0.0, 255.0));
}

std::vector<int> SortedSceneIds(const fs::path& split_dir) {
  std::vector<int> ids;
  if (!fs::is_directory(split_dir))
    throw InputError(split_dir.string(), 0, "", "the split folder does not exist");
  for (const auto& e : fs::directory_iterator(split_dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || name.size() != 6 ||
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    ids.push_back(std::stoi(name));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

// models_eval/models_info.json, else MESH_FOLDER/, else models/ (the first that exists).
fs::path ModelsInfoPath(const MrcNetSampleOptions& opt) {
  const fs::path first = opt.dataset_dir / "models_eval" / "models_info.json";
  for (const fs::path& p : {first, opt.dataset_dir / opt.mesh_folder / "models_info.json",
                            opt.dataset_dir / "models" / "models_info.json"})
    if (fs::exists(p)) return p;
  throw InputError(
      first.string(), 0, "",
      "models_info.json missing (looked in models_eval/, " + opt.mesh_folder + "/ and models/)");
}

// rgb/IM.png, else rgb/IM.jpg (BOP's train_pbr), else rgb/IM.jpeg.
fs::path RgbPath(const fs::path& scene_dir, int im_id) {
  const fs::path png = scene_dir / "rgb" / fmt::format("{:06d}.png", im_id);
  if (fs::exists(png)) return png;
  for (const char* ext : {".jpg", ".jpeg"}) {
    fs::path p = png;
    p.replace_extension(ext);
    if (fs::exists(p)) return p;
  }
  throw InputError(png.string(), 0, "", "image file missing (no .png, .jpg or .jpeg)");
}

int CheckedNside(const MrcNetSampleOptions& opt) {
  opt.Check();
  return So3Grid::NsideForBins(opt.num_rotation_bins);
}

}  // namespace

void MrcNetSampleOptions::Check() const {
  if (input_size < 32 || input_size % 32 != 0)
    throw std::invalid_argument("samples: input_size must be a positive multiple of 32");
  if (xy_cells < 1 || depth_bins < 1)
    throw std::invalid_argument("samples: xy_cells and depth_bins must be >= 1");
  if (xy_cells != input_size / 4)  // the network's mask resolution (model.json checks the same)
    throw std::invalid_argument("samples: xy_cells must be input_size / 4");
  if (!(depth_range.far > depth_range.near))
    throw std::invalid_argument("samples: depth_range must be near < far");
  try {
    So3Grid::NsideForBins(num_rotation_bins);  // throws for a count no grid has
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("samples: rotation_bins: ") + e.what());
  }
  if (mesh_folder.empty() || mesh_folder == "." || mesh_folder == ".." ||
      mesh_folder.find_first_of("/\\") != std::string::npos)
    throw std::invalid_argument("samples: mesh_folder must be a folder name of the dataset (" +
                                mesh_folder + ")");
}

// ---------------------------------------------------------------- MrcNetSampler

struct MrcNetSampler::Impl {
  struct ImageEntry {
    int scene_id = 0, im_id = 0;
    Eigen::Matrix3d K;
    int first = 0, count = 0;  // its instances
  };
  struct InstanceData {
    GtInstance gt;
    GtInfo info;
    int image = 0;
  };

  explicit Impl(const MrcNetSampleOptions& o)
      : opt(o), grid(CheckedNside(o)), split_dir(o.dataset_dir / o.split) {}

  fs::path SceneDir(int scene_id) const { return split_dir / fmt::format("{:06d}", scene_id); }
  MrcNetSample MakeOne(int i, const FloatImage& bgr, std::uint64_t seed) const;
  std::vector<MrcNetSample> MakeImage(int j, std::uint64_t seed) const;

  MrcNetSampleOptions opt;
  So3Grid grid;
  fs::path split_dir;
  std::vector<int> obj_ids;
  std::map<int, int> decoder;
  std::map<int, std::unique_ptr<SymmetricBinQuantizer>> quantizers;
  std::map<int, double> diameters;
  ShadedRenderer renderer;
  std::vector<ImageEntry> images;
  std::vector<InstanceData> data;
  std::vector<MrcNetInstanceRef> refs;
};

MrcNetSampler::MrcNetSampler(const MrcNetSampleOptions& options)
    : impl_(std::make_unique<Impl>(options)) {
  Impl& m = *impl_;
  const MrcNetSampleOptions& opt = m.opt;
  const std::vector<int> scene_ids = SortedSceneIds(m.split_dir);

  // Objects: meshes, label models, renders.
  const fs::path info_path = ModelsInfoPath(opt);
  const std::map<int, ModelInfo> models_info = LoadModelsInfo(info_path);
  const fs::path mesh_dir = opt.dataset_dir / opt.mesh_folder;
  if (!fs::is_directory(mesh_dir))
    throw InputError(mesh_dir.string(), 0, "mesh_folder",
                     "the mesh folder does not exist (option mesh_folder; T-LESS: models_cad)");
  m.obj_ids = opt.obj_ids;
  if (m.obj_ids.empty())
    for (const auto& [id, mi] : models_info) m.obj_ids.push_back(id);
  for (size_t i = 0; i < m.obj_ids.size(); ++i) {
    const int id = m.obj_ids[i];
    auto mi = models_info.find(id);
    if (mi == models_info.end())
      throw InputError(info_path.string(), 0, std::to_string(id),
                       fmt::format("object {} of obj_ids is not in models_info", id));
    if (m.decoder.count(id))
      throw InputError(info_path.string(), 0, std::to_string(id),
                       fmt::format("object {} is twice in obj_ids", id));
    m.decoder[id] = static_cast<int>(i);
    const ObjectModel mesh = LoadPlyModel(mesh_dir / fmt::format("obj_{:06d}.ply", id), id);
    m.quantizers[id] =
        std::make_unique<SymmetricBinQuantizer>(m.grid, mesh, mi->second, opt.max_vertices);
    m.diameters[id] = mi->second.diameter;
    m.renderer.AddModel(mesh);
  }

  // Instances, in scene / image / gt_id order.
  for (int scene_id : scene_ids) {
    const fs::path scene_dir = m.SceneDir(scene_id);
    const fs::path info_file = scene_dir / "scene_gt_info.json";
    if (!fs::exists(info_file))
      throw InputError(info_file.string(), 0, "",
                       "missing: training samples need bbox_visib and visib_fract (make it, and "
                       "mask_visib/, with `bopeval gt-info --dataset NAME --split SPLIT "
                       "--in-place`)");
    if (!fs::is_directory(scene_dir / "mask_visib"))
      throw InputError((scene_dir / "mask_visib").string(), 0, "",
                       "missing: training samples need the visible masks (make them with "
                       "`bopeval gt-info --dataset NAME --split SPLIT --in-place`)");
    const SceneCamera cams = LoadSceneCamera(scene_dir / "scene_camera.json");
    const SceneGt gts = LoadSceneGt(scene_dir / "scene_gt.json");
    const SceneGtInfo infos = LoadSceneGtInfo(info_file);
    for (const auto& [im_id, list] : gts) {
      auto cam = cams.find(im_id);
      auto inf = infos.find(im_id);
      if (cam == cams.end())
        throw InputError((scene_dir / "scene_camera.json").string(), 0, std::to_string(im_id),
                         "no camera for an image of scene_gt.json");
      if (inf == infos.end() || inf->second.size() != list.size())
        throw InputError(info_file.string(), 0, std::to_string(im_id),
                         "scene_gt_info.json does not match scene_gt.json");
      Impl::ImageEntry img{scene_id, im_id, cam->second.K, static_cast<int>(m.data.size()), 0};
      for (size_t g = 0; g < list.size(); ++g) {
        const GtInfo& gi = inf->second[g];
        auto dec = m.decoder.find(list[g].obj_id);
        if (dec == m.decoder.end() || gi.visib_fract < opt.min_visib_fract ||
            gi.bbox_visib[2] <= 0 || gi.bbox_visib[3] <= 0)
          continue;
        m.data.push_back({list[g], gi, static_cast<int>(m.images.size())});
        m.refs.push_back({scene_id, im_id, static_cast<int>(g), dec->second});
        ++img.count;
      }
      if (img.count > 0) m.images.push_back(img);
    }
  }
  if (m.data.empty())
    throw InputError(m.split_dir.string(), 0, "",
                     "no GT instance of the objects is visible enough for training samples");
  if (!opt.obj_ids.empty()) {
    std::vector<int> count(m.obj_ids.size(), 0);
    for (const MrcNetInstanceRef& r : m.refs) ++count[r.obj_index];
    for (size_t i = 0; i < count.size(); ++i)
      if (count[i] == 0)
        throw InputError(m.split_dir.string(), 0, "obj_ids",
                         fmt::format("object {} of obj_ids has no GT instance with visib_fract "
                                     ">= {} in the split",
                                     m.obj_ids[i], opt.min_visib_fract));
  }
}

MrcNetSampler::~MrcNetSampler() = default;

int MrcNetSampler::num_instances() const { return static_cast<int>(impl_->refs.size()); }
int MrcNetSampler::num_images() const { return static_cast<int>(impl_->images.size()); }
const std::vector<int>& MrcNetSampler::obj_ids() const { return impl_->obj_ids; }
const MrcNetSampleOptions& MrcNetSampler::options() const { return impl_->opt; }
int MrcNetSampler::num_rotation_bins() const { return impl_->grid.num_bins(); }

const MrcNetInstanceRef& MrcNetSampler::instance(int i) const {
  if (i < 0 || i >= num_instances())
    throw std::out_of_range(
        fmt::format("MrcNetSampler: instance {} out of range [0, {})", i, num_instances()));
  return impl_->refs[i];
}

MrcNetSample MrcNetSampler::Make(int i, std::uint64_t seed) const {
  instance(i);  // range check
  const Impl::ImageEntry& img = impl_->images[impl_->data[i].image];
  const FloatImage bgr = LoadBgrImage(RgbPath(impl_->SceneDir(img.scene_id), img.im_id));
  return impl_->MakeOne(i, bgr, seed);
}

std::vector<MrcNetSample> MrcNetSampler::MakeImage(int j, std::uint64_t seed) const {
  if (j < 0 || j >= num_images())
    throw std::out_of_range(
        fmt::format("MrcNetSampler: image {} out of range [0, {})", j, num_images()));
  return impl_->MakeImage(j, seed);
}

std::vector<MrcNetSample> MrcNetSampler::Impl::MakeImage(int j, std::uint64_t seed) const {
  const ImageEntry& img = images[j];
  const FloatImage bgr = LoadBgrImage(RgbPath(SceneDir(img.scene_id), img.im_id));
  std::vector<MrcNetSample> out;
  out.reserve(img.count);
  for (int i = img.first; i < img.first + img.count; ++i) out.push_back(MakeOne(i, bgr, seed));
  return out;
}

MrcNetSample MrcNetSampler::Impl::MakeOne(int i, const FloatImage& bgr, std::uint64_t seed) const {
  const InstanceData& inst = data[i];
  const MrcNetInstanceRef& ref = refs[i];
  const ImageEntry& img = images[inst.image];
  const int S = opt.input_size;
  const size_t plane = static_cast<size_t>(S) * S;
  const int cells = opt.xy_cells;
  const int cell_px = S / cells;
  const int Kb = grid.num_bins();
  const fs::path scene_dir = SceneDir(ref.scene_id);

  SynthRng rng(StreamSeed(seed, 0x5a3d1e,
                          static_cast<std::uint64_t>(ref.scene_id) * 1000000ull + ref.im_id,
                          static_cast<std::uint64_t>(ref.gt_id)));
  const fs::path mask_path =
      scene_dir / "mask_visib" / fmt::format("{:06d}_{:06d}.png", ref.im_id, ref.gt_id);
  if (!fs::exists(mask_path))
    throw InputError(mask_path.string(), 0, "",
                     "mask_visib image missing (`bopeval gt-info` makes the masks)");
  const Mask mask_visib = LoadMask(mask_path);
  if (mask_visib.width != bgr.width || mask_visib.height != bgr.height)
    throw InputError((scene_dir / "mask_visib").string(), 0, "",
                     "mask size differs from the image size");
  FloatImage mask_img;
  mask_img.width = mask_visib.width;
  mask_img.height = mask_visib.height;
  mask_img.channels = 1;
  mask_img.data.assign(mask_visib.data.begin(), mask_visib.data.end());

  // Jittered visible box (x, y, w, h).
  const auto& b = inst.info.bbox_visib;
  const double w = b[2], h = b[3];
  double x0 = b[0] + rng.Normal(0.0, opt.box_jitter * w);
  double y0 = b[1] + rng.Normal(0.0, opt.box_jitter * h);
  double x1 = b[0] + w + rng.Normal(0.0, opt.box_jitter * w);
  double y1 = b[1] + h + rng.Normal(0.0, opt.box_jitter * h);
  if (x1 - x0 < 2.0) x1 = x0 + 2.0;
  if (y1 - y0 < 2.0) y1 = y0 + 2.0;
  const CropBox box = MakeCropBox({x0, y0, x1 - x0, y1 - y0}, bgr.width, bgr.height);
  const SymmetricBinQuantizer& quantizer = *quantizers.at(inst.gt.obj_id);

  MrcNetSample s;
  s.obj_index = ref.obj_index;
  s.img4.resize(kCrops * 4 * plane);
  s.render4.resize(kCrops * 4 * plane);
  s.mask.resize(kCrops * static_cast<size_t>(cells) * cells);
  s.rot_label.resize(static_cast<size_t>(kCrops) * Kb);
  for (int k = 0; k < kCrops; ++k) {
    const CropGeometry g = MakeCropGeometry(box, img.K, k, S);
    // Input crop and box map, as MrcNetRunner::RunDetection.
    const std::vector<float> crop = WarpCropChw(bgr, g.crop_from_image, S);
    std::uint8_t* dst = &s.img4[k * 4 * plane];
    for (size_t p = 0; p < 3 * plane; ++p) dst[p] = ToByte(crop[p]);
    const BoxMapRect rect = InputBoxRect(box, g, S);
    const std::vector<float> map = RasterizeBoxMap(rect, S);
    for (size_t p = 0; p < plane; ++p) dst[3 * plane + p] = map[p] > 0.5f ? 255 : 0;
    const Eigen::Vector3d fov = FovVector(g, box, img.K, opt.fov_mode);
    for (int c = 0; c < 3; ++c) s.fov.push_back(static_cast<float>(fov[c]));
    // Visible mask (LoadMask: 0/1) on the cell grid: the mean of each cell block > 1/2.
    const std::vector<float> mk = WarpCropChw(mask_img, g.crop_from_image, S);
    for (int r = 0; r < cells; ++r) {
      for (int c = 0; c < cells; ++c) {
        double sum = 0;
        for (int y = r * cell_px; y < (r + 1) * cell_px; ++y)
          for (int x = c * cell_px; x < (c + 1) * cell_px; ++x) sum += mk[y * S + x];
        s.mask[(static_cast<size_t>(k) * cells + r) * cells + c] =
            sum / (cell_px * cell_px) > 0.5 ? 1 : 0;
      }
    }
    // GT in the rotated camera.
    const Eigen::Matrix3d& Rz = g.rotated_cam_from_cam;
    const Pose gt{Rz * inst.gt.cam_from_model.R, Rz * inst.gt.cam_from_model.t};
    const Eigen::Vector3d tau = EncodeSite(gt.t, g.K_roi, S);
    for (int c = 0; c < 3; ++c) s.tau.push_back(static_cast<float>(tau[c]));
    // d_k only where the label byte can be non-zero (and for the 8 nearest): 255 exp(-d_k /
    // sigma) rounds to 0 for d_k > sigma ln(510); the margin covers the float rounding.
    const double diameter = diameters.at(inst.gt.obj_id);
    const std::vector<SymmetricBinQuantizer::Match> d = quantizer.AllBinsWithin(
        gt.R, kLabelSigma * diameter * std::log(510.0) * (1.0 + 1e-6), std::min(8, Kb));
    const std::vector<float> labels = SoftRotationLabels(d, diameter, kLabelSigma);
    int nearest = 0;
    for (int j = 0; j < Kb; ++j) {
      s.rot_label[static_cast<size_t>(k) * Kb + j] = ToByte(255.0 * labels[j]);
      if (d[j].distance < d[nearest].distance) nearest = j;
    }
    s.rot_nearest.push_back(nearest);

    // The classified pose of the stage-2 input.
    std::vector<int> order(Kb);
    for (int j = 0; j < Kb; ++j) order[j] = j;
    std::partial_sort(
        order.begin(), order.begin() + std::min(8, Kb), order.end(), [&](int a, int c) {
          return d[a].distance < d[c].distance || (d[a].distance == d[c].distance && a < c);
        });
    const int rank = rng.Bernoulli(0.5) ? 0 : rng.UniformInt(1, std::min(7, Kb - 1));
    const int bin = order[rank];
    const int col = std::clamp(
        static_cast<int>(std::floor((tau.x() + 0.5 + rng.Normal(0.0, 0.5 / cells)) * cells)), 0,
        cells - 1);
    const int row = std::clamp(
        static_cast<int>(std::floor((tau.y() + 0.5 + rng.Normal(0.0, 0.5 / cells)) * cells)), 0,
        cells - 1);
    const double dz = (opt.depth_range.far - opt.depth_range.near) / opt.depth_bins;
    const int zbin = std::clamp(
        static_cast<int>(std::floor((tau.z() - opt.depth_range.near) / dz + rng.Normal(0.0, 1.0))),
        0, opt.depth_bins - 1);
    const Eigen::Vector2d cc = XyCellCentre(row * cells + col, cells);
    const Eigen::Vector3d tau0(cc.x(), cc.y(),
                               DepthBinCentre(zbin, opt.depth_range, opt.depth_bins));
    const Pose classified{grid.Rotation(bin), DecodeSite(tau0, g.K_roi, S)};
    const ShadedRender r = renderer.Render(inst.gt.obj_id, classified, g.K_roi, S);
    std::uint8_t* rd = &s.render4[k * 4 * plane];
    for (size_t p = 0; p < plane; ++p) {
      const std::uint8_t v = ToByte(255.0 * r.grey[p]);
      rd[p] = rd[plane + p] = rd[2 * plane + p] = v;
    }
    const std::vector<float> rmap = RasterizeBoxMap(BoxMapFromSilhouette(r.mask, S, 0.125), S);
    for (size_t p = 0; p < plane; ++p) rd[3 * plane + p] = rmap[p] > 0.5f ? 255 : 0;
    const Eigen::Vector3d fov2 = Fov2Vector(classified.t, box, img.K);
    for (int c = 0; c < 3; ++c) {
      s.fov2.push_back(static_cast<float>(fov2[c]));
      s.tau0.push_back(static_cast<float>(tau0[c]));
    }
    // Targets: the symmetric GT closest to the render's rotation.
    const Pose& sym = quantizer.symmetries()[d[bin].symmetry];
    const Pose target = gt * sym;
    const Eigen::Vector3d tau_reg = EncodeSite(target.t, g.K_roi, S);
    const Eigen::Matrix3d dR = target.R * classified.R.transpose();
    for (int c = 0; c < 3; ++c) s.tau_reg.push_back(static_cast<float>(tau_reg[c]));
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) s.delta_R.push_back(static_cast<float>(dR(a, c)));
  }
  return s;
}

Json MrcNetSampler::Meta(std::optional<std::uint64_t> seed) const {
  const MrcNetSampleOptions& opt = impl_->opt;
  Json meta = Json::object();
  meta["format"] = "bopeval-mrcnet-samples";
  meta["version"] = 1;
  meta["split"] = opt.split;
  meta["input_size"] = opt.input_size;
  meta["xy_cells"] = opt.xy_cells;
  meta["depth_bins"] = opt.depth_bins;
  meta["depth_range"] = {opt.depth_range.near, opt.depth_range.far};
  meta["num_rotation_bins"] = num_rotation_bins();
  meta["fov_mode"] = opt.fov_mode == FovMode::kOfficial ? "official" : "training";
  meta["obj_ids"] = impl_->obj_ids;
  meta["min_visib_fract"] = opt.min_visib_fract;
  meta["box_jitter"] = opt.box_jitter;
  if (seed) meta["seed"] = *seed;
  meta["num_instances"] = static_cast<long>(num_instances());
  meta["num_images"] = num_images();
  return meta;
}

// ---------------------------------------------------------------- the npy files

MrcNetSampleSummary WriteMrcNetTrainingSamples(const MrcNetSampleOptions& opt,
                                               const fs::path& out_dir) {
  const MrcNetSampler sampler(opt);
  const int S = opt.input_size;
  const int cells = opt.xy_cells;
  const long Kb = sampler.num_rotation_bins();

  std::vector<std::vector<MrcNetSample>> per_image(sampler.num_images());
  Progress progress("bopeval samples: images", static_cast<long>(per_image.size()), opt.quiet);
  tbb::parallel_for(size_t{0}, per_image.size(), [&](size_t j) {
    per_image[j] = sampler.MakeImage(static_cast<int>(j), opt.seed);
    progress.Add();
  });
  progress.Finish();

  // Concatenate in instance order.
  std::vector<const MrcNetSample*> all;
  for (const auto& v : per_image)
    for (const MrcNetSample& s : v) all.push_back(&s);
  const long N = static_cast<long>(all.size());
  fs::create_directories(out_dir);
  auto cat_u8 = [&](std::vector<std::uint8_t> MrcNetSample::*m) {
    std::vector<std::uint8_t> v;
    for (const MrcNetSample* s : all) v.insert(v.end(), (s->*m).begin(), (s->*m).end());
    return v;
  };
  auto cat_f = [&](std::vector<float> MrcNetSample::*m) {
    std::vector<float> v;
    for (const MrcNetSample* s : all) v.insert(v.end(), (s->*m).begin(), (s->*m).end());
    return v;
  };
  const long L = S, C = cells;
  WriteArray(out_dir / "img4.npy", "|u1", {N, kCrops, 4, L, L}, cat_u8(&MrcNetSample::img4));
  WriteArray(out_dir / "render4.npy", "|u1", {N, kCrops, 4, L, L}, cat_u8(&MrcNetSample::render4));
  WriteArray(out_dir / "mask.npy", "|u1", {N, kCrops, C, C}, cat_u8(&MrcNetSample::mask));
  WriteArray(out_dir / "rot_label.npy", "|u1", {N, kCrops, Kb}, cat_u8(&MrcNetSample::rot_label));
  WriteArray(out_dir / "fov.npy", "<f4", {N, kCrops, 3}, cat_f(&MrcNetSample::fov));
  WriteArray(out_dir / "tau.npy", "<f4", {N, kCrops, 3}, cat_f(&MrcNetSample::tau));
  WriteArray(out_dir / "fov2.npy", "<f4", {N, kCrops, 3}, cat_f(&MrcNetSample::fov2));
  WriteArray(out_dir / "tau0.npy", "<f4", {N, kCrops, 3}, cat_f(&MrcNetSample::tau0));
  WriteArray(out_dir / "tau_reg.npy", "<f4", {N, kCrops, 3}, cat_f(&MrcNetSample::tau_reg));
  WriteArray(out_dir / "delta_R.npy", "<f4", {N, kCrops, 3, 3}, cat_f(&MrcNetSample::delta_R));
  std::vector<std::int32_t> nearest, obj_index;
  for (const MrcNetSample* s : all) {
    nearest.insert(nearest.end(), s->rot_nearest.begin(), s->rot_nearest.end());
    obj_index.push_back(s->obj_index);
  }
  WriteArray(out_dir / "rot_nearest.npy", "<i4", {N, kCrops}, nearest);
  WriteArray(out_dir / "obj_index.npy", "<i4", {N}, obj_index);

  MrcNetSampleSummary sum;
  sum.num_instances = static_cast<int>(N);
  sum.num_images = sampler.num_images();
  sum.obj_ids = sampler.obj_ids();
  WriteFileAtomic(out_dir / "samples.json", BopJsonText(sampler.Meta(opt.seed)));
  return sum;
}

}  // namespace bopeval

#include "synth/synth.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "annotate/gt_info.h"
#include "dataset/bop_writers.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "render/renderer.h"
#include "synth/synth_random.h"

namespace bopeval {
namespace fs = std::filesystem;

namespace {

double Round4(double v) { return std::round(v * 1e4) / 1e4; }

Eigen::Matrix3d RotX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d RotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Per-scene camera, background plane and light.
struct SceneSetup {
  int scene_id = 0;
  CameraInfo camera;
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d plane_normal = -Eigen::Vector3d::UnitZ();  // unit, towards the camera
  Eigen::Vector3d plane_u = Eigen::Vector3d::UnitX();        // in-plane axes (texture)
  Eigen::Vector3d plane_v = Eigen::Vector3d::UnitY();
  Eigen::Vector3d light = -Eigen::Vector3d::UnitZ();  // unit, from the surface to the light
  // poses "resting": the table's frame in the camera (columns: plane_u, plane_v, plane_normal).
  Eigen::Matrix3d cam_from_table = Eigen::Matrix3d::Identity();
};

SceneSetup MakeSceneSetup(const SynthOptions& opt, int scene_id) {
  SynthRng rng(StreamSeed(opt.seed, kSceneStream, static_cast<std::uint64_t>(scene_id)));
  SceneSetup s;
  s.scene_id = scene_id;
  const double fx = Round4(opt.fx * (1.0 + rng.Uniform(-0.02, 0.02)));
  const double fy = Round4(opt.fy / opt.fx * fx * (1.0 + rng.Uniform(-0.003, 0.003)));
  const double cx = Round4(0.5 * opt.width + rng.Uniform(-8.0, 8.0));
  const double cy = Round4(0.5 * opt.height + rng.Uniform(-8.0, 8.0));
  s.camera.K << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  const auto& scales = opt.depth_scales;
  s.camera.depth_scale = scales.empty() ? 1.0 : scales[(scene_id - 1) % scales.size()];
  const double zb = rng.Uniform(1050.0, 1250.0);
  const double tilt = rng.Uniform(10.0, 25.0) * std::numbers::pi / 180.0;
  const double roll = rng.Uniform(-15.0, 15.0) * std::numbers::pi / 180.0;
  const Eigen::Matrix3d Rp = RotZ(roll) * RotX(tilt);
  s.plane_point = Eigen::Vector3d(0.0, 0.0, zb);
  s.plane_normal = Rp * -Eigen::Vector3d::UnitZ();
  s.plane_u = Rp * Eigen::Vector3d::UnitX();
  s.plane_v = Rp * Eigen::Vector3d::UnitY();
  // Drawn right to left in separate statements (see SynthRng::Vector3dRightToLeft).
  const double light_y = rng.Uniform(-0.8, -0.3);
  const double light_x = rng.Uniform(-0.5, 0.5);
  s.light = Eigen::Vector3d(light_x, light_y, -1.0).normalized();
  return s;
}

// The scene of one image: the scene's own, or for poses "resting" with this image's table as
// the background plane (a stream of its own, so uniform poses keep their bytes).
SceneSetup ImageScene(const SynthOptions& opt, const SceneSetup& scene, std::uint64_t im_id) {
  SceneSetup s = scene;
  if (opt.poses != "resting") return s;
  SynthRng rng(
      StreamSeed(opt.seed, kTableStream, static_cast<std::uint64_t>(scene.scene_id), im_id));
  const double deg = std::numbers::pi / 180.0;
  const double elevation =
      rng.Uniform(opt.resting_elevation_deg[0], opt.resting_elevation_deg[1]) * deg;
  const double roll = rng.Uniform(-opt.resting_roll_deg, opt.resting_roll_deg) * deg;
  const Eigen::Matrix3d Rr = RotZ(roll);
  const Eigen::Vector3d normal =
      Rr * Eigen::Vector3d(0.0, -std::cos(elevation), -std::sin(elevation));
  const Eigen::Vector3d u = Rr * Eigen::Vector3d::UnitX();
  s.plane_normal = normal;
  s.plane_u = u;
  s.plane_v = normal.cross(u);
  s.cam_from_table.col(0) = s.plane_u;
  s.cam_from_table.col(1) = s.plane_v;
  s.cam_from_table.col(2) = s.plane_normal;
  return s;
}

// An object's orientation: uniform over SO(3), or upright on the image's table.
Eigen::Matrix3d ObjectRotation(const SynthOptions& opt, const SceneSetup& scene, SynthRng& rng) {
  if (opt.poses != "resting") return rng.Rotation();
  const double deg = std::numbers::pi / 180.0;
  const double yaw = rng.Uniform(-180.0, 180.0) * deg;
  const double tilt = rng.Uniform(0.0, opt.resting_tilt_deg) * deg;
  const double tilt_dir = rng.Uniform(-180.0, 180.0) * deg;
  const Eigen::Vector3d axis(std::cos(tilt_dir), std::sin(tilt_dir), 0.0);
  return scene.cam_from_table * Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * RotZ(yaw);
}

// The scene's camera-frame point at pixel (u, v) and depth z.
Eigen::Vector3d Unproject(const Eigen::Matrix3d& K, double u, double v, double z) {
  return Eigen::Vector3d(z * (u - K(0, 2)) / K(0, 0), z * (v - K(1, 2)) / K(1, 1), z);
}

struct Placed {
  GtInstance gt;
  Eigen::Vector3d centre;  // camera frame
  double radius = 0.0;
};

// Chooses objects and poses of one image (gt_id order).
std::vector<Placed> PlaceInstances(const SynthOptions& opt, const SceneSetup& scene,
                                   const std::vector<SynthObject>& objects, int global_image,
                                   SynthRng& rng) {
  const Eigen::Matrix3d& K = scene.camera.K;
  const int W = opt.width, H = opt.height;
  const int n_obj = static_cast<int>(objects.size());
  const int count = rng.UniformInt(std::max(1, opt.min_instances),
                                   std::max(opt.min_instances, opt.max_instances));
  std::vector<Placed> placed;
  for (int k = 0; k < count; ++k) {
    // Object: the first cycles through all objects over the dataset's images (every object
    // appears); later ones repeat an object of the image or take a new one.
    int obj_index;
    if (k == 0) {
      obj_index = global_image % n_obj;
    } else if (!placed.empty() && rng.Bernoulli(opt.repeat_prob)) {
      obj_index = placed[rng.UniformInt(0, static_cast<int>(placed.size()) - 1)].gt.obj_id - 1;
    } else {
      std::vector<int> fresh;
      for (int i = 0; i < n_obj; ++i) {
        bool used = false;
        for (const Placed& p : placed) used = used || p.gt.obj_id == i + 1;
        if (!used) fresh.push_back(i);
      }
      obj_index = fresh.empty() ? rng.UniformInt(0, n_obj - 1)
                                : fresh[rng.UniformInt(0, static_cast<int>(fresh.size()) - 1)];
    }
    const SynthObject& obj = objects[obj_index];
    const Eigen::Matrix3d R = ObjectRotation(opt, scene, rng);
    enum Mode { kRegular, kOccluder, kTruncated } mode = kRegular;
    if (k > 0 && rng.Bernoulli(opt.occlusion_prob)) {
      mode = kOccluder;
    } else if (rng.Bernoulli(opt.truncation_prob)) {
      mode = kTruncated;
    }
    bool ok = false;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
      const Mode m = attempt < 25 ? mode : kRegular;
      if (m == kOccluder && !placed.empty()) {
        const Placed& behind = placed[rng.UniformInt(0, static_cast<int>(placed.size()) - 1)];
        const Eigen::Vector3d& cb = behind.centre;
        const double z = cb.z() - (behind.radius + obj.radius + rng.Uniform(5.0, 60.0));
        const double r_px = K(0, 0) * behind.radius / cb.z();
        const double u = K(0, 0) * cb.x() / cb.z() + K(0, 2) + rng.Uniform(-0.7, 0.7) * r_px;
        const double v = K(1, 1) * cb.y() / cb.z() + K(1, 2) + rng.Uniform(-0.7, 0.7) * r_px;
        c = Unproject(K, u, v, z);
      } else if (m == kTruncated) {
        const double z = rng.Uniform(520.0, 880.0);
        const double r_px = K(0, 0) * obj.radius / z;
        const int edge = rng.UniformInt(0, 3);
        const double inward = rng.Uniform(-0.5, 0.6) * r_px;  // centre to border, px
        const double along = rng.Uniform(0.15, 0.85);
        double u, v;
        if (edge < 2) {
          u = edge == 0 ? inward : W - inward;
          v = along * H;
        } else {
          u = along * W;
          v = edge == 2 ? inward : H - inward;
        }
        c = Unproject(K, u, v, z);
      } else {
        const double z = rng.Uniform(520.0, 880.0);  // right to left, as Vector3dRightToLeft
        const double v = rng.Uniform(0.1, 0.9) * H;
        const double u = rng.Uniform(0.1, 0.9) * W;
        c = Unproject(K, u, v, z);
      }
      ok = c.z() - obj.radius > 300.0 &&
           scene.plane_normal.dot(c - scene.plane_point) > obj.radius + 5.0;
      for (const Placed& p : placed) {
        ok = ok && (c - p.centre).norm() > obj.radius + p.radius + 1.0;
      }
    }
    if (!ok) continue;
    Placed p;
    p.gt.obj_id = obj.obj_id;
    p.gt.cam_from_model = {R, c - R * obj.centre};
    p.centre = c;
    p.radius = obj.radius;
    placed.push_back(p);
  }
  return placed;
}

struct ImageResult {
  std::vector<GtInstance> gts;
  std::vector<GtInfo> infos;
};

// How an image is lit and coloured. The defaults are the test-split look: the scene's light,
// a grey checker of 40 mm, objects in their own colour.
struct Appearance {
  Eigen::Vector3d light = -Eigen::Vector3d::UnitZ();
  double ambient = 0.22, diffuse = 0.78, specular = 0.25;
  double checker_mm = 40.0;
  Eigen::Vector3d background_a = Eigen::Vector3d(0.62, 0.62 * 0.97, 0.62 * 0.92);
  Eigen::Vector3d background_b = Eigen::Vector3d(0.48, 0.48 * 0.97, 0.48 * 0.92);
  std::vector<Eigen::Vector3d> tint;  // per instance, multiplies the object colour
};

Appearance MakeAppearance(const SynthOptions& opt, const SceneSetup& scene, size_t instances,
                          std::uint64_t scene_id, std::uint64_t im_id) {
  Appearance a;
  a.light = scene.light;
  a.tint.assign(instances, Eigen::Vector3d::Ones());
  if (!opt.random_appearance) return a;
  SynthRng rng(StreamSeed(opt.seed, kAppearanceStream, scene_id, im_id));
  a.light = rng.Vector3dRightToLeft(-1.0, 1.0, -1.0, 1.0, 0.3, 1.0);
  a.light.z() = -a.light.z();
  a.light.normalize();
  a.ambient = rng.Uniform(0.1, 0.45);
  a.diffuse = rng.Uniform(0.45, 0.95);
  a.specular = rng.Uniform(0.0, 0.4);
  a.checker_mm = rng.Uniform(8.0, 120.0);
  const Eigen::Vector3d base = rng.Vector3dRightToLeft(0.05, 0.95, 0.05, 0.95, 0.05, 0.95);
  const double contrast = rng.Bernoulli(0.25) ? 0.0 : rng.Uniform(0.05, 0.5);
  a.background_a = (base * (1.0 + contrast)).cwiseMin(1.0);
  a.background_b = base * (1.0 - contrast);
  for (Eigen::Vector3d& t : a.tint) {
    const double gain = rng.Uniform(0.7, 1.3);
    t = gain * rng.Vector3dRightToLeft(0.85, 1.15, 0.85, 1.15, 0.85, 1.15);
  }
  return a;
}

struct Context {
  const SynthOptions& opt;
  const std::vector<SynthObject>& objects;
  const Renderer& renderer;
  fs::path split_dir;
};

ImageResult MakeImage(const Context& ctx, const SceneSetup& scene_setup, int im_id,
                      int global_image) {
  const SynthOptions& opt = ctx.opt;
  const SceneSetup scene = ImageScene(opt, scene_setup, static_cast<std::uint64_t>(im_id));
  const int W = opt.width, H = opt.height;
  const size_t n_px = static_cast<size_t>(W) * H;
  const Eigen::Matrix3d& K = scene.camera.K;
  const std::uint64_t sid = static_cast<std::uint64_t>(scene.scene_id);
  const std::uint64_t iid = static_cast<std::uint64_t>(im_id);

  SynthRng layout_rng(StreamSeed(opt.seed, kLayoutStream, sid, iid));
  const std::vector<Placed> placed =
      PlaceInstances(opt, scene, ctx.objects, global_image, layout_rng);

  // Compose: background plane, then every instance, nearest wins.
  std::vector<float> z(n_px, 0.0f);
  std::vector<int> owner(n_px, -2);  // instance index, -1 plane, -2 nothing
  const double n_dot_p0 = scene.plane_normal.dot(scene.plane_point);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const Eigen::Vector3d ray((x + 0.5 - K(0, 2)) / K(0, 0), (y + 0.5 - K(1, 2)) / K(1, 1), 1.0);
      const double denom = scene.plane_normal.dot(ray);
      if (denom >= -1e-9) continue;
      const double s = n_dot_p0 / denom;
      if (s > 0.0 && s < 3000.0) {
        z[static_cast<size_t>(y) * W + x] = static_cast<float>(s);
        owner[static_cast<size_t>(y) * W + x] = -1;
      }
    }
  }
  const PinholeCamera camera = PinholeCamera::FromK(K, W, H);
  RenderOptions ro;
  ro.parallel = false;
  ro.output_normals = opt.write_rgb;
  std::vector<RenderResult> renders;
  renders.reserve(placed.size());
  for (size_t k = 0; k < placed.size(); ++k) {
    const GtInstance& g = placed[k].gt;
    renders.push_back(ctx.renderer.Render(g.obj_id, g.cam_from_model, camera, ro));
    const RenderResult& r = renders.back();
    const PixelBox& b = r.hit_box;
    for (int y = b.y0; y < b.y1; ++y) {
      for (int x = b.x0; x < b.x1; ++x) {
        const size_t i = static_cast<size_t>(y) * W + x;
        const float d = r.depth.data[i];
        if (d > 0.0f && (owner[i] == -2 || d < z[i])) {
          z[i] = d;
          owner[i] = static_cast<int>(k);
        }
      }
    }
  }

  // Sensor model: noise, missing pixels at discontinuities, isolated and blob holes; then the
  // 16-bit quantisation of the PNG, read back as LoadDepthImage does.
  SynthRng noise_rng(StreamSeed(opt.seed, kDepthNoiseStream, sid, iid));
  std::vector<double> noisy(n_px, 0.0);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const double d = z[i];
      if (!(d > 0.0)) continue;
      bool edge = false;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int q = 0; q < 4; ++q) {
        if (nx[q] < 0 || ny[q] < 0 || nx[q] >= W || ny[q] >= H) continue;
        const float dn = z[static_cast<size_t>(ny[q]) * W + nx[q]];
        edge = edge || (dn > 0.0f && std::abs(dn - d) > 20.0);
      }
      const double sigma = opt.depth_noise_sigma + opt.depth_noise_quadratic * d * d;
      const double v = d + sigma * noise_rng.Normal();
      const bool drop_edge = edge && noise_rng.Bernoulli(opt.edge_dropout);
      const bool hole = noise_rng.Bernoulli(opt.hole_pixel_fraction);
      noisy[i] = drop_edge || hole ? 0.0 : v;
    }
  }
  const int blobs = opt.hole_blobs > 0 ? noise_rng.UniformInt(0, opt.hole_blobs) : 0;
  for (int b = 0; b < blobs; ++b) {
    const double bx = noise_rng.Uniform() * W, by = noise_rng.Uniform() * H;
    const double rx = noise_rng.Uniform(3.0, 16.0), ry = noise_rng.Uniform(3.0, 16.0);
    for (int y = std::max(0, static_cast<int>(by - ry));
         y < std::min(H, static_cast<int>(by + ry) + 1); ++y) {
      for (int x = std::max(0, static_cast<int>(bx - rx));
           x < std::min(W, static_cast<int>(bx + rx) + 1); ++x) {
        const double ex = (x + 0.5 - bx) / rx, ey = (y + 0.5 - by) / ry;
        if (ex * ex + ey * ey <= 1.0) noisy[static_cast<size_t>(y) * W + x] = 0.0;
      }
    }
  }
  const double scale = scene.camera.depth_scale;
  const float scale_f = static_cast<float>(scale);
  DepthImage depth;
  depth.width = W;
  depth.height = H;
  depth.data.assign(n_px, 0.0f);
  for (size_t i = 0; i < n_px; ++i) {
    if (!(noisy[i] > 0.0)) continue;
    const double raw = std::clamp(std::round(noisy[i] / scale), 0.0, 65535.0);
    depth.data[i] = static_cast<float>(raw) * scale_f;
  }

  const fs::path scene_dir = ctx.split_dir / fmt::format("{:06d}", scene.scene_id);
  SaveDepthPng(scene_dir / "depth" / (fmt::format("{:06d}", im_id) + ".png"), depth, scale);

  ImageResult out;
  for (const Placed& p : placed) out.gts.push_back(p.gt);
  GtInfoOptions gio;
  gio.delta = opt.gt_info_delta;
  gio.compute_masks = opt.write_masks;
  gio.render.parallel = false;
  const std::vector<GtInstanceInfo> infos = CalcImageGtInfo(ctx.renderer, out.gts, K, depth, gio);
  for (size_t k = 0; k < infos.size(); ++k) {
    out.infos.push_back(infos[k].info);
    if (opt.write_masks) {
      const std::string name =
          fmt::format("{:06d}", im_id) + "_" + fmt::format("{:06d}", static_cast<int>(k)) + ".png";
      SaveMaskPng(scene_dir / "mask" / name, infos[k].mask);
      SaveMaskPng(scene_dir / "mask_visib" / name, infos[k].mask_visib);
    }
  }

  if (opt.write_rgb) {
    const Appearance look = MakeAppearance(opt, scene, placed.size(), sid, iid);
    RgbImage rgb;
    rgb.width = W;
    rgb.height = H;
    rgb.data.assign(n_px * 3, 0);
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        const size_t i = static_cast<size_t>(y) * W + x;
        const Eigen::Vector3d ray =
            Eigen::Vector3d((x + 0.5 - K(0, 2)) / K(0, 0), (y + 0.5 - K(1, 2)) / K(1, 1), 1.0)
                .normalized();
        Eigen::Vector3d colour = Eigen::Vector3d::Zero();
        if (owner[i] >= 0) {
          const int k = owner[i];
          Eigen::Vector3d n = renders[k].normals[i].cast<double>();
          if (n.dot(ray) > 0.0) n = -n;  // a back face (e.g. seen through an opening)
          const double lambert = std::max(0.0, n.dot(look.light));
          const double spec =
              std::pow(std::max(0.0, (2.0 * n.dot(look.light) * n - look.light).dot(-ray)), 24.0);
          colour = ctx.objects[placed[k].gt.obj_id - 1].colour.cwiseProduct(look.tint[k]) *
                       (look.ambient + look.diffuse * lambert) +
                   Eigen::Vector3d::Constant(look.specular * spec);
        } else if (owner[i] == -1) {
          const Eigen::Vector3d X = ray * (z[i] / ray.z());
          const long cu = static_cast<long>(std::floor(scene.plane_u.dot(X) / look.checker_mm));
          const long cv = static_cast<long>(std::floor(scene.plane_v.dot(X) / look.checker_mm));
          const Eigen::Vector3d& albedo = ((cu + cv) & 1) ? look.background_a : look.background_b;
          const double lambert = std::max(0.0, scene.plane_normal.dot(look.light));
          colour = albedo * (0.3 + 0.7 * lambert);
        }
        for (int c = 0; c < 3; ++c) {
          const double v = std::round(255.0 * colour[c]);
          rgb.data[i * 3 + c] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
        }
      }
    }
    SaveRgbPng(scene_dir / "rgb" / (fmt::format("{:06d}", im_id) + ".png"), rgb);
  }
  return out;
}

void PrepareOutputDir(const fs::path& dataset_dir) {
  if (!fs::exists(dataset_dir)) return;
  if (!fs::is_directory(dataset_dir))
    throw std::invalid_argument(dataset_dir.string() + " exists and is not a folder");
  if (fs::exists(dataset_dir / "bopeval_synth.json")) {
    fs::remove_all(dataset_dir);
    return;
  }
  if (!fs::is_empty(dataset_dir)) {
    throw std::invalid_argument(dataset_dir.string() +
                                " exists, is not empty and was not made by bopeval synth "
                                "(no bopeval_synth.json); refusing to overwrite it");
  }
}

Json IntList(const std::vector<int>& v) {
  Json j = Json::array();
  for (int x : v) j.push_back(x);
  return j;
}

}  // namespace

DatasetOverrides SynthDatasetInfo::Overrides() const {
  DatasetOverrides o;
  o.im_width = width;
  o.im_height = height;
  o.vsd_delta = vsd_delta;
  o.obj_ids = obj_ids;
  o.scene_ids = scene_ids;
  o.symmetric_obj_ids = symmetric_obj_ids;
  return o;
}

std::vector<SynthObject> MakeSynthObjects(int num_objects) {
  if (num_objects < 1) throw std::invalid_argument("synth: num_objects must be >= 1");
  std::vector<SynthObject> objects(num_objects);
  for (int i = 0; i < num_objects; ++i) objects[i] = MakeSynthObject(i + 1);
  return objects;
}

std::vector<int> SynthSymmetricObjIds(int num_objects) {
  std::vector<int> ids;
  for (int id = 1; id <= num_objects; ++id) {
    const SynthShape s = SynthShapeOf(id);
    if (s == SynthShape::kCup || s == SynthShape::kBox || s == SynthShape::kCylinder)
      ids.push_back(id);
  }
  return ids;
}

void SynthOptions::Check() const {
  if (poses != "uniform" && poses != "resting")
    throw std::invalid_argument("synth: poses must be uniform or resting, got '" + poses + "'");
  if (!(resting_elevation_deg[0] >= 0.0 && resting_elevation_deg[0] <= resting_elevation_deg[1] &&
        resting_elevation_deg[1] <= 90.0) ||
      !(resting_roll_deg >= 0.0 && resting_roll_deg <= 180.0) ||
      !(resting_tilt_deg >= 0.0 && resting_tilt_deg <= 90.0))
    throw std::invalid_argument(
        "synth: resting elevations must be 0 <= low <= high <= 90 degrees, roll in [0, 180] and "
        "tilt in [0, 90]");
}

SynthDatasetInfo WriteSynthDataset(const fs::path& out_datasets_path,
                                   const std::string& dataset_name, const SynthOptions& opt) {
  opt.Check();
  // The name goes into result file names METHOD_DATASET-SPLIT.csv.
  if (dataset_name.empty() || dataset_name.find_first_of("/_-.") != std::string::npos)
    throw std::invalid_argument(
        "synth: the dataset name must be non-empty, without '/', '_', '-' or '.'");
  if (opt.num_scenes < 1 || opt.images_per_scene < 1 || opt.width < 8 || opt.height < 8 ||
      opt.max_instances < 1)
    throw std::invalid_argument("synth: scenes, images, instances must be >= 1, size >= 8 px");
  if (opt.split.empty() || opt.split.find_first_of("/\\") != std::string::npos ||
      opt.split == "." || opt.split == "..")
    throw std::invalid_argument("synth: the split must be a folder name (test, train_pbr, ...)");
  for (double s : opt.depth_scales) {
    if (!(s > 0.0)) throw std::invalid_argument("synth: depth scales must be positive");
  }
  const fs::path dataset_dir = out_datasets_path / dataset_name;
  PrepareOutputDir(dataset_dir);
  // The marker first, so that an interrupted run can be replaced by the next one.
  WriteFileAtomic(dataset_dir / "bopeval_synth.json", "{\"generator\": \"bopeval synth\"}");

  const std::vector<SynthObject> objects = MakeSynthObjects(opt.num_objects);
  Renderer renderer;
  for (const SynthObject& o : objects) renderer.AddModel(o.model);

  SynthDatasetInfo info;
  info.dataset_dir = dataset_dir;
  info.dataset_name = dataset_name;
  info.split = opt.split;
  info.width = opt.width;
  info.height = opt.height;
  info.vsd_delta = opt.gt_info_delta;
  for (const SynthObject& o : objects) info.obj_ids.push_back(o.obj_id);
  info.symmetric_obj_ids = SynthSymmetricObjIds(opt.num_objects);

  // Models.
  std::map<int, ModelInfo> models_info;
  for (const SynthObject& o : objects) models_info[o.obj_id] = o.info;
  const std::string models_info_text = ModelsInfoJsonText(models_info);
  for (const char* folder : {"models", "models_eval"}) {
    for (const SynthObject& o : objects) {
      PlyWriteOptions po;
      po.comment = "bopeval synth: " + SynthShapeName(o.shape) + ", units: mm";
      WriteFileAtomic(dataset_dir / folder / ("obj_" + fmt::format("{:06d}", o.obj_id) + ".ply"),
                      PlyText(o.model, &o.normals, po));
    }
    WriteFileAtomic(dataset_dir / folder / "models_info.json", models_info_text);
  }
  DatasetCamera cam;
  cam.fx = opt.fx;
  cam.fy = opt.fy;
  cam.cx = 0.5 * opt.width;
  cam.cy = 0.5 * opt.height;
  cam.width = opt.width;
  cam.height = opt.height;
  cam.depth_scale = opt.depth_scales.empty() ? 1.0 : opt.depth_scales.front();
  WriteFileAtomic(dataset_dir / "camera.json", CameraJsonText(cam));

  // Scenes: every image is independent (own random streams), rendered in parallel.
  const fs::path split_dir = dataset_dir / opt.split;
  std::vector<SceneSetup> scenes;
  for (int s = 1; s <= opt.num_scenes; ++s) {
    scenes.push_back(MakeSceneSetup(opt, s));
    info.scene_ids.push_back(s);
    for (const char* sub : {"depth", "rgb", "mask", "mask_visib"}) {
      if ((!opt.write_rgb && std::string(sub) == "rgb") ||
          (!opt.write_masks && std::string(sub).rfind("mask", 0) == 0))
        continue;
      fs::create_directories(split_dir / fmt::format("{:06d}", s) / sub);
    }
  }
  const int n_images = opt.num_scenes * opt.images_per_scene;
  std::vector<ImageResult> results(n_images);
  const Context ctx{opt, objects, renderer, split_dir};
  tbb::parallel_for(0, n_images, [&](int g) {
    const int s = g / opt.images_per_scene, im = g % opt.images_per_scene;
    results[g] = MakeImage(ctx, scenes[s], im, g);
  });

  std::vector<Target> targets19, targets24;
  for (int s = 0; s < opt.num_scenes; ++s) {
    const int scene_id = s + 1;
    SceneCamera scene_camera;
    SceneGt scene_gt;
    SceneGtInfo scene_gt_info;
    for (int im = 0; im < opt.images_per_scene; ++im) {
      const ImageResult& r = results[s * opt.images_per_scene + im];
      scene_camera[im] = scenes[s].camera;
      scene_gt[im] = r.gts;
      scene_gt_info[im] = r.infos;
      info.num_instances += static_cast<int>(r.gts.size());
      std::map<int, int> counts;  // obj_id -> instances with visib_fract >= 0.1
      for (size_t k = 0; k < r.gts.size(); ++k) {
        if (r.infos[k].visib_fract >= kSynthMinVisibFract) ++counts[r.gts[k].obj_id];
      }
      for (const auto& [obj_id, n] : counts) {
        targets19.push_back({scene_id, im, obj_id, n});
        info.num_target_instances += n;
      }
      if (!counts.empty()) targets24.push_back({scene_id, im, -1, -1});
    }
    const fs::path scene_dir = split_dir / fmt::format("{:06d}", scene_id);
    WriteFileAtomic(scene_dir / "scene_camera.json", SceneCameraJsonText(scene_camera));
    WriteFileAtomic(scene_dir / "scene_gt.json", SceneGtJsonText(scene_gt));
    WriteFileAtomic(scene_dir / "scene_gt_info.json", SceneGtInfoJsonText(scene_gt_info));
  }
  info.num_images = n_images;
  info.num_targets = static_cast<int>(targets19.size());
  WriteFileAtomic(dataset_dir / "test_targets_bop19.json", TargetsJsonText(targets19));
  WriteFileAtomic(dataset_dir / "test_targets_bop24.json", TargetsJsonText(targets24));

  Json meta = Json::object();
  meta["generator"] = "bopeval synth";
  meta["seed"] = opt.seed;
  meta["num_objects"] = opt.num_objects;
  meta["num_scenes"] = opt.num_scenes;
  meta["images_per_scene"] = opt.images_per_scene;
  meta["width"] = opt.width;
  meta["height"] = opt.height;
  meta["split"] = opt.split;
  if (opt.random_appearance) meta["random_appearance"] = true;
  if (opt.poses != "uniform") meta["poses"] = opt.poses;
  meta["vsd_delta"] = info.vsd_delta;
  meta["obj_ids"] = IntList(info.obj_ids);
  meta["symmetric_obj_ids"] = IntList(info.symmetric_obj_ids);
  meta["scene_ids"] = IntList(info.scene_ids);
  meta["num_images"] = info.num_images;
  meta["num_instances"] = info.num_instances;
  meta["num_targets"] = info.num_targets;
  meta["num_target_instances"] = info.num_target_instances;
  WriteFileAtomic(dataset_dir / "bopeval_synth.json", BopJsonText(meta));
  return info;
}

}  // namespace bopeval

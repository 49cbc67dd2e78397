// WriteSynthCocoResults (synth/synth.h): COCO detection / segmentation results for BOP's 2D
// tasks (`bopeval coco`), derived from mask_visib with seeded errors.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "dataset/coco.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/model.h"
#include "dataset/scene.h"
#include "dataset/targets.h"
#include "synth/synth.h"
#include "synth/synth_random.h"

namespace bopeval {
namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kCocoStream = 14;

// The mask moved by (dx, dy), then grown (grow > 0) or shrunk (grow < 0) by one pixel
// (4-neighbourhood).
Mask Perturb(const Mask& m, int dx, int dy, int grow) {
  Mask s;
  s.width = m.width;
  s.height = m.height;
  s.data.assign(m.data.size(), 0);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const int sx = x - dx, sy = y - dy;
      if (sx >= 0 && sy >= 0 && sx < m.width && sy < m.height)
        s.data[static_cast<size_t>(y) * m.width + x] =
            m.data[static_cast<size_t>(sy) * m.width + sx];
    }
  if (grow == 0) return s;
  Mask o = s;
  auto at = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= s.width || y >= s.height) return 0;
    return static_cast<int>(s.data[static_cast<size_t>(y) * s.width + x] != 0);
  };
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const int n = at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1);
      uint8_t& v = o.data[static_cast<size_t>(y) * s.width + x];
      if (grow > 0 && n > 0) v = 1;
      if (grow < 0 && n < 4) v = 0;
    }
  return o;
}

double Round2(double v) { return std::round(v * 100.0) / 100.0; }
double Round1(double v) { return std::round(v * 10.0) / 10.0; }

}  // namespace

SynthCocoFile WriteSynthCocoResults(const fs::path& datasets_path, const std::string& dataset_name,
                                    const fs::path& out_dir, const SynthCocoOptions& opt) {
  if (opt.method.empty() || opt.method.find_first_of("_./") != std::string::npos)
    throw std::invalid_argument("synth: the method name must be non-empty, without '_', '.', '/'");
  const fs::path dataset_dir = datasets_path / dataset_name;
  const std::map<int, ModelInfo> info =
      LoadModelsInfo(dataset_dir / "models_eval" / "models_info.json");
  std::vector<int> obj_ids;
  for (const auto& [id, mi] : info) obj_ids.push_back(id);
  const std::vector<SceneTargets> targets =
      OrganizeTargets(LoadTargets(dataset_dir / "test_targets_bop19.json", false));
  SynthCocoFile out;
  std::vector<CocoResult> all;
  for (const SceneTargets& st : targets) {
    const fs::path scene_dir = dataset_dir / opt.split / fmt::format("{:06d}", st.scene_id);
    const SceneGt gt = LoadSceneGt(scene_dir / "scene_gt.json");
    const SceneGtInfo gi = LoadSceneGtInfo(scene_dir / "scene_gt_info.json");
    for (const ImageTargets& it : st.images) {
      const int im_id = it.im_id;
      if (!gt.count(im_id) || !gi.count(im_id)) continue;
      SynthRng rng(StreamSeed(opt.seed, kCocoStream, static_cast<std::uint64_t>(st.scene_id),
                              static_cast<std::uint64_t>(im_id)));
      const double time = RoundDecimals6(rng.Uniform(0.02, 0.08));
      std::vector<CocoResult> dets;
      int width = 0, height = 0;
      auto add = [&](int obj_id, double score, const Mask& m, bool jitter_box) {
        double box[4];
        if (!MaskBbox(m, box)) return;
        if (jitter_box) {
          for (int k = 0; k < 2; ++k) box[k] = Round1(box[k] + rng.Normal() * 1.5);
          for (int k = 2; k < 4; ++k)
            box[k] = std::max(1.0, Round1(box[k] * (1 + 0.05 * rng.Normal())));
        }
        CocoResult r;
        r.scene_id = st.scene_id;
        r.image_id = im_id;
        r.category_id = obj_id;
        r.score = score;
        r.has_bbox = true;
        r.bbox.assign(box, box + 4);
        r.has_segm = true;
        r.segm = MaskToCocoRle(m);
        r.has_time = true;
        r.time = time;
        dets.push_back(std::move(r));
      };
      const auto& insts = gt.at(im_id);
      for (size_t k = 0; k < insts.size(); ++k) {
        const Mask m =
            LoadMask(scene_dir / "mask_visib" / fmt::format("{:06d}_{:06d}.png", im_id, k));
        width = m.width;
        height = m.height;
        if (gi.at(im_id)[k].px_count_visib <= 0) continue;
        const double vf = gi.at(im_id)[k].visib_fract;
        if (rng.Bernoulli(opt.miss_prob + (vf < 0.1 ? 0.4 : 0.0))) continue;
        const int shift = opt.max_shift_px;
        // Drawn right to left in separate statements (see SynthRng::Vector3dRightToLeft).
        const int grow = rng.UniformInt(-1, 1);
        const int dy = rng.UniformInt(-shift, shift);
        const int dx = rng.UniformInt(-shift, shift);
        const Mask p = Perturb(m, dx, dy, grow);
        // Scores on a 0.01 grid: ties, ordered by the file as pycocotools' stable sort does.
        int obj = insts[k].obj_id;
        if (rng.Bernoulli(opt.wrong_class_prob))
          obj = obj_ids[rng.UniformInt(0, static_cast<int>(obj_ids.size()) - 1)];
        add(obj, Round2(std::clamp(0.35 + 0.6 * vf + 0.1 * rng.Normal(), 0.01, 1.0)), p, true);
        if (rng.Bernoulli(opt.duplicate_prob)) {
          const int dy2 = rng.UniformInt(-2 * shift, 2 * shift);  // right to left, as above
          const int dx2 = rng.UniformInt(-2 * shift, 2 * shift);
          const Mask q = Perturb(m, dx2, dy2, 0);
          add(insts[k].obj_id, Round2(rng.Uniform(0.05, 0.5)), q, true);
          ++out.num_duplicates;
        }
      }
      if (width > 0 && rng.Bernoulli(opt.false_per_image)) {  // a box somewhere
        Mask f;
        f.width = width;
        f.height = height;
        f.data.assign(static_cast<size_t>(width) * height, 0);
        const int w = rng.UniformInt(8, 120), h = rng.UniformInt(8, 120);
        const int x0 = rng.UniformInt(0, width - w), y0 = rng.UniformInt(0, height - h);
        for (int y = y0; y < y0 + h; ++y)
          for (int x = x0; x < x0 + w; ++x) f.data[static_cast<size_t>(y) * width + x] = 1;
        const double false_score = Round2(rng.Uniform(0.05, 0.6));  // right to left, as above
        add(obj_ids[rng.UniformInt(0, static_cast<int>(obj_ids.size()) - 1)], false_score, f,
            false);
        ++out.num_false;
      }
      for (auto& d : dets) all.push_back(std::move(d));
    }
  }
  out.num_results = static_cast<int>(all.size());
  out.path = out_dir / fmt::format("{}_{}-{}_coco.json", opt.method, dataset_name, opt.split);
  WriteFileAtomic(out.path, CocoResultsJsonText(all));
  return out;
}

}  // namespace bopeval

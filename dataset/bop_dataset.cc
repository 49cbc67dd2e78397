#include "dataset/bop_dataset.h"

#include <fmt/format.h>

namespace bopeval {

std::filesystem::path BopPaths::Model(int obj_id) const {
  return ModelsEvalDir() / fmt::format("obj_{:06d}.ply", obj_id);
}
std::filesystem::path BopPaths::SceneDir(int scene_id) const {
  return SplitDir() / fmt::format("{:06d}", scene_id);
}
std::filesystem::path BopPaths::Depth(int scene_id, int im_id) const {
  return SceneDir(scene_id) / "depth" / fmt::format("{:06d}{}", im_id, params_.depth_ext);
}
std::filesystem::path BopPaths::Rgb(int scene_id, int im_id) const {
  const char* folder = params_.name == "itodd" ? "gray" : "rgb";
  return SceneDir(scene_id) / folder / fmt::format("{:06d}{}", im_id, params_.rgb_ext);
}
std::filesystem::path BopPaths::Mask(int scene_id, int im_id, int gt_id) const {
  return SceneDir(scene_id) / "mask" / fmt::format("{:06d}_{:06d}.png", im_id, gt_id);
}
std::filesystem::path BopPaths::MaskVisib(int scene_id, int im_id, int gt_id) const {
  return SceneDir(scene_id) / "mask_visib" / fmt::format("{:06d}_{:06d}.png", im_id, gt_id);
}

}  // namespace bopeval

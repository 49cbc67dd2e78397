#include "dataset/bop_dataset.h"

#include <fmt/format.h>

#include <stdexcept>

namespace bopeval {

std::filesystem::path BopPaths::Model(int obj_id) const {
  return ModelsEvalDir() / fmt::format("obj_{:06d}.ply", obj_id);
}
std::filesystem::path BopPaths::SceneDir(int scene_id) const {
  return SplitDir() / fmt::format("{:06d}", scene_id);
}
std::filesystem::path BopPaths::SceneFile(int scene_id, const char* stem) const {
  return SceneDir(scene_id) /
         fmt::format("{}{}.json", stem, params_.Layout(scene_id).annotation_suffix);
}
std::filesystem::path BopPaths::Depth(int scene_id, int im_id) const {
  const SensorLayout l = params_.Layout(scene_id);
  if (l.depth_dir.empty())
    throw std::invalid_argument(
        fmt::format("dataset '{}': sensor '{}' has no depth images", params_.name, l.sensor));
  return SceneDir(scene_id) / l.depth_dir / fmt::format("{:06d}{}", im_id, l.depth_ext);
}
std::filesystem::path BopPaths::Rgb(int scene_id, int im_id) const {
  const SensorLayout l = params_.Layout(scene_id);
  return SceneDir(scene_id) / l.image_dir / fmt::format("{:06d}{}", im_id, l.image_ext);
}
std::filesystem::path BopPaths::Mask(int scene_id, int im_id, int gt_id) const {
  return SceneDir(scene_id) / ("mask" + params_.Layout(scene_id).annotation_suffix) /
         fmt::format("{:06d}_{:06d}.png", im_id, gt_id);
}
std::filesystem::path BopPaths::MaskVisib(int scene_id, int im_id, int gt_id) const {
  return SceneDir(scene_id) / ("mask_visib" + params_.Layout(scene_id).annotation_suffix) /
         fmt::format("{:06d}_{:06d}.png", im_id, gt_id);
}

}  // namespace bopeval

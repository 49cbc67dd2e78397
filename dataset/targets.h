// test_targets_bop19.json (scene, image, object, inst_count) and
// test_targets_bop24.json (scene, image).
#pragma once

#include <filesystem>
#include <vector>

namespace bopeval {

struct Target {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = -1;      // -1 in BOP'24 image-only targets
  int inst_count = -1;  // -1 when absent
};

// Targets organised as bop_toolkit does: scenes in first-appearance order,
// images in first-appearance order within a scene, objects in order within
// an image; a later duplicate entry overwrites the earlier one in place.
struct ImageTargets {
  int im_id = 0;
  std::vector<Target> objects;  // empty for image-only targets
};
struct SceneTargets {
  int scene_id = 0;
  std::vector<ImageTargets> images;
};

// require_inst_count: BOP'19 localization needs obj_id and inst_count.
std::vector<Target> LoadTargets(const std::filesystem::path& path, bool require_inst_count);
std::vector<SceneTargets> OrganizeTargets(const std::vector<Target>& targets);

}  // namespace bopeval

// BOP'22 default detections (CosyPose Mask R-CNN, bop22_default_detections_and_segmentations):
// a JSON list of {scene_id, image_id, category_id, score, bbox [x, y, w, h], segmentation,
// time}. segmentation is not read (MRC-Net never uses it).
#pragma once

#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "model_runner/runner.h"

namespace bopeval {

// Throws InputError naming the file and the field ("[12].bbox") on a missing file, bad JSON,
// a missing or mistyped field, a non-finite number or a negative box size.
std::vector<Detection> LoadDetections(const std::filesystem::path& path);

// Throws InputError naming the file and "[i].category_id" for the first detection whose
// object is not in obj_ids; what names the known objects.
void CheckDetectionObjects(const std::vector<Detection>& detections,
                           const std::vector<int>& obj_ids, const std::string& file,
                           const std::string& known_as = "the dataset's objects");

// Detections grouped per (scene_id, im_id), images in sorted order, file order inside.
std::map<std::pair<int, int>, std::vector<Detection>> GroupDetectionsByImage(
    const std::vector<Detection>& detections);

}  // namespace bopeval

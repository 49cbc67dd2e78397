// BOP'22 default detections (CosyPose Mask R-CNN, bop22_default_detections_and_segmentations):
// a JSON list of {scene_id, image_id, category_id, score, bbox [x, y, w, h], segmentation,
// time}. segmentation is not read (MRC-Net never uses it).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dataset/image.h"

namespace bopeval {

// COCO uncompressed RLE (pycocotools' / bop_toolkit's binary_mask_to_rle): run lengths of
// the mask in column-major order, starting with a (possibly empty) run of zeros.
struct CocoRle {
  int height = 0, width = 0;
  std::vector<long> counts;
};
CocoRle MaskToCocoRle(const Mask& mask);
Mask CocoRleToMask(const CocoRle& rle);

// One record of a BOP'22 default-detections file (e.g. detections_bop22_default/
// cosypose_maskrcnn_pbr/challenge2022-524061_lmo-test.json). The file's image_id and
// category_id are im_id and obj_id here, as everywhere else in bopeval.
struct Detection {
  int scene_id = 0;
  int im_id = 0;   // image_id
  int obj_id = 0;  // category_id
  double score = 0.0;
  std::array<double, 4> bbox{0, 0, 0, 0};  // x, y, w, h (pixels)
  // Written when present (synth); LoadDetections does not read it (no runner uses it).
  std::optional<CocoRle> segmentation;
  double time = -1.0;  // detector time (s), the same for all detections of an image; -1: absent
  int index = 0;       // position in the file (set by LoadDetections)
};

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

// As the real files: one line (json.dumps, no trailing newline), keys in the order scene_id,
// image_id, category_id, score, bbox, segmentation {"counts", "size": [h, w]}, time.
std::string DetectionsJsonText(const std::vector<Detection>& detections);

}  // namespace bopeval

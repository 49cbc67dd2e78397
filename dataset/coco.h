// COCO files of BOP's 2D tasks (object detection, instance segmentation; data_specs/coco_files.md):
// the results JSON (a list of {scene_id, image_id, category_id, score, bbox, segmentation,
// time}), the per-scene GT scene_gt_coco.json, and the RLE codec of pycocotools' maskApi.c
// (compressed "counts" strings: LEB128-like, 6 bits a character, counts after the second as
// differences).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dataset/detections.h"  // CocoRle
#include "dataset/image.h"

namespace bopeval {

// maskApi.c rleToString: the compressed counts string of an RLE.
std::string RleToString(const CocoRle& rle);
// maskApi.c rleFrString. Returns nullopt for a character outside '0'..'o' or a string cut
// in the middle of a count; counts are not checked against height * width here.
std::optional<CocoRle> RleFromString(const std::string& counts, int height, int width);
// Sum of the counts (must equal height * width for a valid mask).
long RleLength(const CocoRle& rle);
// maskApi.c rleArea: pixels that are set.
long RleArea(const CocoRle& rle);
// maskApi.c rleToBbox (pycocotools 2.0.11): [x, y, w, h] of the set pixels, zeros when none.
std::array<double, 4> RleToBbox(const CocoRle& rle);

enum class CocoAnnType { kBbox, kSegm, kAny };
CocoAnnType ParseCocoAnnType(const std::string& text);  // "bbox" | "segm"; invalid_argument
const char* CocoAnnTypeName(CocoAnnType type);

// One element of a COCO results file, as read (values kept as given).
struct CocoResult {
  size_t index = 0;  // position in the file
  int scene_id = 0;
  int image_id = 0;
  int category_id = 0;
  double score = 0.0;
  bool has_bbox = false;     // the key is present
  std::vector<double> bbox;  // x, y, w, h; empty for []
  bool has_segm = false;     // the key is present (an RLE object)
  bool segm_empty = false;   // {} (bop_toolkit skips it for segm)
  CocoRle segm;
  bool has_time = false;
  double time = -1.0;
};

// One defect of a results file: the file, the element (index, also as JSON pointer "/12"),
// the field ("bbox", "segmentation.counts", ...) and what is wrong. element is -1 for a
// problem of the whole file.
struct CocoProblem {
  std::string file;
  long element = -1;
  std::string field;
  std::string message;
  int line = 0;  // for a JSON syntax error
  // "/12/bbox" ("/12" for the element, the field alone for the whole file).
  std::string Pointer() const;
  // "FILE: field '/12/bbox': what" (the one-line error of the command).
  std::string Line() const;
};

// Every problem of a COCO results file (not only the first): unreadable or malformed JSON,
// not a list, an empty list, an element that is not an object, missing or mistyped scene_id /
// image_id / category_id (integers) / score (a finite number), category_id not in
// known_obj_ids (when it is not empty), bbox not 4 finite numbers with w, h >= 0,
// segmentation not {"counts": string or list of counts, "size": [h, w]} or counts not
// covering h * w pixels, time not a number, and times of one image differing by more than
// 1 ms (bop_toolkit's check_consistent_timings). type kBbox needs a bbox in every element,
// kSegm a segmentation, kAny one of the two.
std::vector<CocoProblem> CheckCocoResults(const std::filesystem::path& path,
                                          const std::vector<int>& known_obj_ids,
                                          CocoAnnType type = CocoAnnType::kAny);

// Reads a results file; throws InputError with the first problem CheckCocoResults finds.
std::vector<CocoResult> LoadCocoResults(const std::filesystem::path& path,
                                        const std::vector<int>& known_obj_ids, CocoAnnType type);

// The GT of one scene (scene_gt_coco.json or computed as calc_gt_coco.py does).
struct CocoGtImage {
  long long id = 0;
  int width = 0, height = 0;
};
struct CocoGtAnnotation {
  long long id = 0;
  long long image_id = 0;
  int category_id = 0;
  bool iscrowd = false;  // "iscrowd" (absent: 0)
  bool ignore = false;   // "ignore" (absent: 0; calc_gt_coco.py: visib_fract < 0.1)
  double area = 0.0;
  std::array<double, 4> bbox{0, 0, 0, 0};
  bool has_segm = false;  // an RLE (polygons are not read)
  bool segm_is_polygon = false;
  CocoRle segm;
};
struct CocoGtCategory {
  int id = 0;
  std::string name, supercategory;
  bool operator==(const CocoGtCategory& o) const {
    return id == o.id && name == o.name && supercategory == o.supercategory;
  }
};
struct CocoGt {
  std::vector<CocoGtCategory> categories;
  std::vector<CocoGtImage> images;
  std::vector<CocoGtAnnotation> annotations;
};

// Reads scene_gt_coco.json; InputError naming the file and the field ("annotations/3/area").
CocoGt LoadCocoGt(const std::filesystem::path& path);

// calc_gt_coco.py for one scene: an image per entry of scene_gt (restricted to images, when
// not empty), size width x height; an annotation per GT instance with visible pixels (and, for
// amodal boxes, pixels in mask/): id counting from 1, iscrowd 0, area = the mask_visib pixels,
// bbox from mask/ (amodal) or mask_visib/ (modal), segmentation the RLE of mask_visib.
// categories: obj_ids.
CocoGt ComputeSceneCocoGt(const std::filesystem::path& scene_dir, const std::vector<int>& im_ids,
                          const std::vector<int>& obj_ids, const std::string& dataset_name,
                          int width, int height, bool amodal);

// The JSON of a scene_gt_coco.json in calc_gt_coco.py's layout (info, licenses, categories,
// images, annotations with uncompressed RLE), without the dates.
std::string CocoGtJsonText(const CocoGt& gt, const std::string& dataset_name);

// Results as a JSON list, one element a line: scene_id, image_id, category_id, score, bbox,
// segmentation {"counts": compressed string, "size": [h, w]}, time.
std::string CocoResultsJsonText(const std::vector<CocoResult>& results);

}  // namespace bopeval

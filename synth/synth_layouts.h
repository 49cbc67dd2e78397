// Synthetic datasets in the multi-sensor layouts of BOP-H3 and BOP-Industrial (hot3d, ipd,
// xyzibd, itoddmv; data_specs/multi_sensor.md), for tests against bop_toolkit.
//
// WriteSynthLayoutDataset writes a `bopeval synth` dataset (synth/synth.h) and its
// predictions, then rewrites them in the layout of the named dataset, with the ids of
// bop_toolkit's table: object i becomes the table's i-th object id (every object of the table
// has a model), scene i the table's i-th test scene (hot3d: Quest3 scenes 1288, 1289, ... and
// Aria scenes 3365, 3366, ... alternately), per-sensor annotation files
// (scene_camera_{sensor}.json, scene_gt_{sensor}.json, scene_gt_info_{sensor}.json,
// mask_{sensor}/, mask_visib_{sensor}/, depth_{sensor}/; hot3d: _{modality} and no depth) and
// for hot3d `cam_model` cameras instead of cam_K (Quest3 images alternately
// CameraModelType.FISHEYE624 with 16 parameters and PinholePlane, Aria images
// CameraModelType.FISHEYE624 with 15, built around the rendered pinhole camera). Images are
// rendered at 640 x 480 whatever the table's size (only gt-info reads them: give it
// --im-width 640 --im-height 480); no RGB images and no detections are written. The depth of
// itoddmv is written as PNG (bop_toolkit's calc_gt_info.py falls back from .tif to .png).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "synth/synth.h"

namespace bopeval {

// The layouts `bopeval synth --layout` writes.
std::vector<std::string> SynthLayoutNames();

struct SynthLayoutFiles {
  std::filesystem::path dataset_dir;  // <out>/<layout>/
  std::filesystem::path csv;          // <out>/results/synth_<layout>-test.csv
  std::vector<int> obj_ids, scene_ids;
  int num_images = 0, num_rows = 0;
};

// Writes <out>/<layout>/ and <out>/results/synth_<layout>-test.csv (split "test"; options'
// num_objects and split are ignored). Throws std::invalid_argument for an unknown layout, or
// more scenes than the table's test split has (itoddmv: 1).
SynthLayoutFiles WriteSynthLayoutDataset(const std::filesystem::path& out,
                                         const std::string& layout, SynthOptions options,
                                         const SynthPredictionOptions& predictions = {});

}  // namespace bopeval

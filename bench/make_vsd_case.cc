// Writes a synthetic BOP dataset with predictions for bench_vsd at sizes `bopeval synth` does
// not offer (image size, instances per image), e.g. the T-LESS-size case of bench/README.md:
//   make_vsd_case OUT --scenes 50 --images 20 --objects 30 --width 720 --height 540
//     --min-instances 8 --max-instances 12
// (OUT/synth/ and OUT/results/synth_synth-test.csv; evaluate with --im-width/--im-height).
#include <fmt/format.h>

#include <string>

#include "synth/synth.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr,
               "usage: make_vsd_case OUT [--scenes N] [--images N] [--objects N] [--width W] "
               "[--height H] [--min-instances N] [--max-instances N] [--seed S]\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  bopeval::SynthOptions so;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::stoi(argv[i + 1]);
    if (a == "--scenes")
      so.num_scenes = v;
    else if (a == "--images")
      so.images_per_scene = v;
    else if (a == "--objects")
      so.num_objects = v;
    else if (a == "--width")
      so.width = v;
    else if (a == "--height")
      so.height = v;
    else if (a == "--min-instances")
      so.min_instances = v;
    else if (a == "--max-instances")
      so.max_instances = v;
    else if (a == "--seed")
      so.seed = static_cast<std::uint64_t>(v);
    else {
      fmt::print(stderr, "make_vsd_case: unknown option {}\n", a);
      return 2;
    }
  }
  const bopeval::SynthDatasetInfo info = bopeval::WriteSynthDataset(out, "synth", so);
  bopeval::SynthPredictionOptions po;
  po.seed = so.seed;
  const bopeval::SynthPredictionFiles pred =
      bopeval::WriteSynthPredictions(out, "synth", out / "results", po);
  fmt::print("{}: {} images {}x{}, {} instances, {} targets; {} ({} rows)\n",
             info.dataset_dir.string(), info.num_images, info.width, info.height,
             info.num_instances, info.num_targets, pred.csv.string(), pred.num_rows);
  return 0;
}

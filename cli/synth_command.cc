#include "cli/synth_command.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cli/command.h"
#include "core/input_error.h"
#include "synth/synth.h"
#include "synth/synth_layouts.h"

namespace bopeval {

namespace {

// `--layout`: a dataset in a BOP-H3 / BOP-Industrial layout and its predictions.
std::string RunSynthLayout(const SynthCommandArgs& a, const SynthOptions& so) {
  SynthPredictionOptions po;
  po.seed = a.seed;
  const SynthLayoutFiles f = WriteSynthLayoutDataset(a.out, a.layout, so, po);
  return fmt::format(
      "dataset      {} ({} layout, objects {}, scenes {}, {} images)\n"
      "predictions  {} ({} rows)\n"
      "evaluate:    bopeval eval --datasets-path {} --results {} --errors mssd,mspd\n",
      f.dataset_dir.string(), a.layout, fmt::join(f.obj_ids, ","), fmt::join(f.scene_ids, ","),
      f.num_images, f.csv.string(), f.num_rows, a.out, f.csv.string());
}

}  // namespace

std::string RunSynth(const SynthCommandArgs& a) {
  namespace fs = std::filesystem;
  using Clock = std::chrono::steady_clock;
  auto stage = [&](const char* what, Clock::time_point t0) {
    if (!a.quiet) {
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      std::fprintf(stderr, "bopeval synth: %s (%.2f s)\n", what, s);
    }
  };
  const fs::path out(a.out);
  SynthOptions so;
  so.seed = a.seed;
  so.num_scenes = a.scenes;
  so.images_per_scene = a.images;
  so.num_objects = a.objects;
  so.split = a.split;
  so.random_appearance = a.random_appearance;
  so.poses = a.poses;
  if (!a.layout.empty()) return RunSynthLayout(a, so);
  auto t0 = Clock::now();
  const SynthDatasetInfo info = WriteSynthDataset(out, a.dataset, so);
  stage("dataset", t0);

  SynthPredictionOptions po;
  po.seed = a.seed;
  po.split = so.split;
  t0 = Clock::now();
  const SynthPredictionFiles pred = WriteSynthPredictions(out, a.dataset, out / "results", po);
  stage("predictions", t0);

  SynthDetectionOptions dopt;
  dopt.seed = a.seed;
  dopt.split = so.split;
  t0 = Clock::now();
  const SynthDetectionFile det = WriteSynthDetections(out, a.dataset, out / "detections", dopt);
  stage("detections", t0);

  SynthCocoOptions copt;
  copt.seed = a.seed;
  copt.split = so.split;
  t0 = Clock::now();
  const SynthCocoFile coco = WriteSynthCocoResults(out, a.dataset, out / "results", copt);
  stage("coco results", t0);

  std::string kinds;
  for (const auto& [kind, n] : pred.kind_counts) kinds += fmt::format(" {} {},", kind, n);
  if (!kinds.empty()) kinds.pop_back();
  std::string text;
  text += fmt::format(
      "dataset      {} ({} objects, {} scenes, {} images, {} instances, {} targets "
      "with {} instances, {}x{})\n",
      info.dataset_dir.string(), info.obj_ids.size(), info.scene_ids.size(), info.num_images,
      info.num_instances, info.num_targets, info.num_target_instances, info.width, info.height);
  text += fmt::format("predictions  {} ({} rows, {} misses;{})\n", pred.csv.string(), pred.num_rows,
                      pred.num_misses, kinds);
  text += fmt::format("labels       {}\n", pred.labels.string());
  text += fmt::format("detections   {} ({} detections, {} false)\n", det.path.string(),
                      det.num_detections, det.num_false);
  text += fmt::format("coco results {} ({} results, {} duplicates, {} false)\n", coco.path.string(),
                      coco.num_results, coco.num_duplicates, coco.num_false);
  text += fmt::format(
      "evaluate:    bopeval eval --datasets-path {} --results {}{}\n", out.string(),
      pred.csv.string(),
      // "synth" is in the dataset table (ids and symmetries from the files); other names
      // are unknown datasets and need the overrides.
      a.dataset == "synth" && info.width == 640 && info.height == 480
          ? std::string()
          : fmt::format(" --im-width {} --im-height {} --vsd-delta {} --sym-obj-ids {}", info.width,
                        info.height, info.vsd_delta, fmt::join(info.symmetric_obj_ids, ",")));
  return text;
}

namespace {

class SynthCommand : public Command {
 public:
  explicit SynthCommand(CLI::App* parent)
      : Command(parent, "synth",
                "Write a synthetic BOP dataset with predictions and detections (for testing)") {
    app_->add_option("--out", args_.out,
                     "Output folder: DIR/<dataset>/ (a --datasets-path), DIR/results/, "
                     "DIR/detections/")
        ->required();
    app_->add_option("--dataset", args_.dataset, "Dataset name (folder and result file name)")
        ->capture_default_str();
    app_->add_option("--seed", args_.seed, "Random seed (same seed, same bytes)")
        ->capture_default_str();
    app_->add_option("--scenes", args_.scenes, "Test scenes")
        ->capture_default_str()
        ->check(CLI::Range(1, 999999));
    app_->add_option("--images", args_.images, "Images per scene")
        ->capture_default_str()
        ->check(CLI::Range(1, 999999));
    app_->add_option("--objects", args_.objects,
                     "Objects (1 cup, 2 box, 3 bracket, 4 stone, 5 mug, 6 cylinder, 7+ repeat "
                     "the kinds at other sizes)")
        ->capture_default_str()
        ->check(CLI::Range(1, 999));
    app_->add_option("--split", args_.split, "Split folder (test, train_pbr, ...)")
        ->capture_default_str();
    app_->add_flag("--random-appearance", args_.random_appearance,
                   "Training look: random light, background and object tint per image");
    app_->add_option("--poses", args_.poses,
                     "Object orientations: uniform (over SO(3)) or resting (upright on a table "
                     "seen from 25-85 degrees above, as in LM-O or YCB-V)")
        ->capture_default_str()
        ->check(CLI::IsMember({"uniform", "resting"}));
    app_->add_option("--layout", args_.layout,
                     "A dataset in a multi-sensor layout with bop_toolkit's ids: hot3d, ipd, "
                     "xyzibd, itoddmv (DIR/<layout>/, DIR/results/synth_<layout>-test.csv)");
    AddThreadsAndQuiet("No progress lines on stderr");
  }

 private:
  int Execute() override {
    SynthCommandArgs a = args_;
    a.quiet = quiet_;
    std::fputs(RunSynth(a).c_str(), stdout);
    return 0;
  }
  SynthCommandArgs args_;
};

}  // namespace

void AddSynthCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<SynthCommand>(app));
}

}  // namespace bopeval

// `bopeval mrcnet-samples`: MRC-Net training samples of a BOP split
// (model_runner/mrcnet/training_samples.h), read by model_runner/mrcnet/train/train_mrcnet.py.
#include <fmt/format.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli/command.h"
#include "model_runner/mrcnet/training_samples.h"

namespace bopeval {
namespace {

class MrcNetSamplesCommand : public Command {
 public:
  explicit MrcNetSamplesCommand(CLI::App* parent)
      : Command(parent, "mrcnet-samples",
                "MRC-Net training crops, labels and stage-2 renders of a BOP split") {
    app_->add_option("--dataset-dir", dataset_dir_, "BOP dataset folder (models/, SPLIT/)")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--split", o_.split, "Split")->capture_default_str();
    app_->add_option("--out", out_, "Output folder (npy files, samples.json)")->required();
    app_->add_option("--input-size", o_.input_size, "Crop side S")->capture_default_str();
    app_->add_option("--xy-cells", o_.xy_cells, "xy cells per side")->capture_default_str();
    app_->add_option("--depth-bins", o_.depth_bins, "Depth bins")->capture_default_str();
    app_->add_option("--depth-range", depth_range_, "tau_z range: NEAR FAR")
        ->expected(2)
        ->capture_default_str();
    app_->add_option("--rotation-bins", o_.num_rotation_bins, "K: 576, 1944 or 4608")
        ->capture_default_str();
    app_->add_option("--fov-mode", fov_mode_, "official or training")->capture_default_str();
    app_->add_option("--obj-ids", o_.obj_ids, "Objects (decoder order); default all");
    app_->add_option("--min-visib-fract", o_.min_visib_fract, "Skip less visible instances")
        ->capture_default_str();
    app_->add_option("--seed", o_.seed, "Random seed (box jitter, stage-2 poses)")
        ->capture_default_str();
    AddThreadsAndQuiet();
  }

 private:
  int Execute() override {
    o_.dataset_dir = dataset_dir_;
    o_.depth_range = {depth_range_.at(0), depth_range_.at(1)};
    if (fov_mode_ == "official")
      o_.fov_mode = FovMode::kOfficial;
    else if (fov_mode_ == "training")
      o_.fov_mode = FovMode::kTraining;
    else
      throw std::invalid_argument("--fov-mode must be official or training");
    o_.quiet = quiet_;
    const MrcNetSampleSummary s = WriteMrcNetTrainingSamples(o_, out_);
    std::printf("samples  %s (%d instances x 4 crops from %d images)\n", out_.c_str(),
                s.num_instances, s.num_images);
    return 0;
  }

  MrcNetSampleOptions o_;
  std::string dataset_dir_, out_, fov_mode_ = "training";
  std::vector<double> depth_range_ = {0.2, 5.0};
};

}  // namespace

void AddMrcNetSamplesCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<MrcNetSamplesCommand>(app));
}

}  // namespace bopeval

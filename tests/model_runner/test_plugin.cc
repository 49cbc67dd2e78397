// A runner plugin for the plugin-loading test: registers "constant", which returns the identity
// rotation at 1 m in front of the camera for every detection.
#include "model_runner/runner.h"

namespace {

class ConstantRunner : public bopeval::PoseRunner {
 public:
  void Configure(const bopeval::RunnerConfig& config) override { tta_ = config.tta; }
  bopeval::ImageResult Run(const bopeval::ImageRequest& request) override {
    bopeval::ImageResult r;
    for (const bopeval::Detection& d : request.detections) {
      bopeval::Estimate e;
      e.obj_id = d.obj_id;
      e.score = d.score;
      e.cam_from_model.t = Eigen::Vector3d(0, 0, tta_ ? 1000.0 : 500.0);
      r.estimates.push_back(e);
    }
    r.time_s = 0.25;
    return r;
  }

 private:
  bool tta_ = true;
};

}  // namespace

BOPEVAL_DEFINE_RUNNER_PLUGIN(registry) {
  registry->Register(
      "constant", [] { return std::make_unique<ConstantRunner>(); }, "test plugin");
}

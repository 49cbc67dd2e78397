// libtorch backend of the MRC-Net runner (`--option backend=torch`): runs the TorchScript
// traces export_mrcnet.py --torchscript writes next to the ONNX graphs. Compiled only when
// CMake finds libtorch with -DBOPEVAL_WITH_TORCH=ON (BOPEVAL_HAVE_TORCH); no torch header
// leaks out of torch_backend.cc.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace bopeval {

// Sets libtorch's intra-op thread count (0: leave libtorch's default).
void SetTorchThreads(int threads);

// One traced module (torch::jit::load, eval mode, run under inference mode on the CPU).
class TorchNet {
 public:
  // Throws InputError naming the file when it is missing or not a TorchScript module.
  explicit TorchNet(const std::filesystem::path& file);
  ~TorchNet();
  TorchNet(const TorchNet&) = delete;
  TorchNet& operator=(const TorchNet&) = delete;

  // inputs: float32 blobs in the order of the module's forward arguments (read, not copied).
  // Returns the first num_outputs tensors of the module's output (a tensor or a tuple) as
  // float32 blobs of the same shapes. Throws InputError naming the file when the module fails
  // or returns fewer tensors.
  std::vector<cv::Mat> Forward(const std::vector<cv::Mat>& inputs, size_t num_outputs);

 private:
  struct Impl;
  std::filesystem::path file_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bopeval

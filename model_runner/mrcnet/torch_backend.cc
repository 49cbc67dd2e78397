#include "model_runner/mrcnet/torch_backend.h"

#include <ATen/Parallel.h>
#include <fmt/format.h>
#include <torch/script.h>

#include <cstring>

#include "core/input_error.h"

namespace bopeval {

void SetTorchThreads(int threads) {
  if (threads > 0) at::set_num_threads(threads);
}

struct TorchNet::Impl {
  torch::jit::script::Module module;
};

TorchNet::TorchNet(const std::filesystem::path& file)
    : file_(file), impl_(std::make_unique<Impl>()) {
  if (!std::filesystem::exists(file))
    throw InputError(file.string(), 0, "",
                     "TorchScript file missing (export it with export_mrcnet.py --torchscript)");
  try {
    impl_->module = torch::jit::load(file.string(), torch::kCPU);
    impl_->module.eval();
  } catch (const std::exception& e) {
    throw InputError(file.string(), 0, "",
                     fmt::format("not a readable TorchScript module: {}", e.what()));
  }
}

TorchNet::~TorchNet() = default;

std::vector<cv::Mat> TorchNet::Forward(const std::vector<cv::Mat>& inputs, size_t num_outputs) {
  std::vector<cv::Mat> outs;
  try {
    c10::InferenceMode guard;
    std::vector<torch::jit::IValue> args;
    for (const cv::Mat& m : inputs) {
      CV_Assert(m.type() == CV_32F && m.isContinuous());
      std::vector<int64_t> shape(m.size.p, m.size.p + m.dims);
      args.emplace_back(torch::from_blob(const_cast<float*>(m.ptr<float>()), shape,
                                         torch::TensorOptions().dtype(torch::kFloat32)));
    }
    const torch::jit::IValue out = impl_->module.forward(args);
    std::vector<at::Tensor> tensors;
    if (out.isTensor()) {
      tensors.push_back(out.toTensor());
    } else if (out.isTuple()) {
      for (const auto& v : out.toTupleRef().elements()) tensors.push_back(v.toTensor());
    } else {
      throw std::runtime_error("the module returns neither a tensor nor a tuple");
    }
    if (tensors.size() < num_outputs)
      throw std::runtime_error(
          fmt::format("the module returns {} tensors, {} needed", tensors.size(), num_outputs));
    for (size_t i = 0; i < num_outputs; ++i) {
      const at::Tensor t = tensors[i].to(torch::kFloat32).contiguous();
      std::vector<int> sz(t.sizes().begin(), t.sizes().end());
      if (sz.size() < 2) sz.push_back(1);
      cv::Mat m(static_cast<int>(sz.size()), sz.data(), CV_32F);
      std::memcpy(m.ptr<float>(), t.data_ptr<float>(), t.numel() * sizeof(float));
      outs.push_back(std::move(m));
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(
        file_.string(), 0, "",
        fmt::format("libtorch failed to run the module (inputs {}): {}", inputs.size(), e.what()));
  }
  return outs;
}

}  // namespace bopeval

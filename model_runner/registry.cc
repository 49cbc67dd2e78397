#include "model_runner/registry.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include "core/input_error.h"
#include "model_runner/clf_ceiling_runner.h"
#include "model_runner/csv_runner.h"
#include "model_runner/mrcnet/mrcnet_runner.h"

namespace bopeval {

void RegisterBuiltinRunners(RunnerRegistry* registry) {
  registry->Register(
      "csv", [] { return std::make_unique<CsvRunner>(); },
      "existing predictions: --model FILE.csv (BOP19 results CSV), passed through");
  registry->Register(
      "command", [] { return std::make_unique<CommandRunner>(); },
      "an external program that writes a BOP19 CSV: --option command='PROG {detections} {out}'");
  registry->Register(
      "mrcnet", [] { return std::make_unique<MrcNetRunner>(); },
      "MRC-Net (CVPR 2024) through OpenCV dnn: --model DIR (export_mrcnet.py output)");
  registry->Register(
      "clf-ceiling", [] { return std::make_unique<ClfCeilingRunner>(); },
      "MRC-Net classification ceiling, no network: the GT snapped to the nearest rotation bin "
      "(symmetry-aware), xy cell and depth bin (--option K=576|1944|4608, or --model DIR)");
}

void LoadRunnerPlugin(const std::filesystem::path& library, RunnerRegistry* registry) {
  const std::string file = library.string();
  // A bare name would be searched in the library path; make relative paths explicit.
  const std::string open_path =
      library.has_parent_path() ? file : (std::filesystem::path(".") / library).string();
  void* handle = dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    throw InputError(file, 0, "", fmt::format("cannot load runner plugin: {}", err ? err : "?"));
  }
  using AbiFn = int (*)();
  using RegisterFn = void (*)(RunnerRegistry*);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, kPluginAbiSymbol));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, kPluginRegisterSymbol));
  if (!abi || !reg) {
    dlclose(handle);
    throw InputError(file, 0, !abi ? kPluginAbiSymbol : kPluginRegisterSymbol,
                     "not a bopeval runner plugin: missing exported C symbol (use "
                     "BOPEVAL_DEFINE_RUNNER_PLUGIN from model_runner/runner.h)");
  }
  if (abi() != kRunnerAbiVersion) {
    const int v = abi();
    dlclose(handle);
    throw InputError(
        file, 0, kPluginAbiSymbol,
        fmt::format("plugin built for runner ABI {}, this bopeval has {}", v, kRunnerAbiVersion));
  }
  reg(registry);
}

}  // namespace bopeval

// Built-in runners and plugin loading.
#pragma once

#include <filesystem>

#include "model_runner/runner.h"

namespace bopeval {

// Registers the built-in runners: "csv", "command", "mrcnet" and "clf-ceiling".
void RegisterBuiltinRunners(RunnerRegistry* registry);

// dlopen()s a runner plugin and calls its bopeval_register_runners(registry). The library
// stays loaded for the life of the process. Throws InputError naming the library when it
// cannot be loaded, lacks an entry point or was built for another kRunnerAbiVersion.
void LoadRunnerPlugin(const std::filesystem::path& library, RunnerRegistry* registry);

}  // namespace bopeval

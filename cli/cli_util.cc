#include "cli/cli_util.h"

#include <cstdio>
#include <stdexcept>

#include "core/input_error.h"
#include "core/progress.h"

namespace bopeval {

namespace {
const char* Nl() { return ProgressLineOpen() ? "\n" : ""; }
}  // namespace

int GuardedRun(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%sbopeval: error: %s\n", Nl(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%sbopeval: error: %s\n", Nl(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%sbopeval: internal error: %s\n", Nl(), e.what());
    return 3;
  }
}

std::unique_ptr<tbb::global_control> LimitThreads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads);
}

}  // namespace bopeval

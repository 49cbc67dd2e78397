// Shared plumbing of the bopeval subcommands.
#pragma once

#include <tbb/global_control.h>

#include <functional>
#include <memory>

namespace bopeval {

// Runs a subcommand body and maps failures to exit codes: bad input
// (InputError, std::invalid_argument) → one line "bopeval: error: ..." and 2,
// anything else → "bopeval: internal error: ..." and 3. Returns body()'s code.
int GuardedRun(const std::function<int()>& body);

// Limits TBB to `threads` workers for the lifetime of the returned object
// (threads <= 0: no limit).
std::unique_ptr<tbb::global_control> LimitThreads(int threads);

}  // namespace bopeval

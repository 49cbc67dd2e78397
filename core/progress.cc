#include "core/progress.h"

#include <fmt/format.h>

#include <cstdio>

namespace bopeval {
namespace {
std::atomic<bool> g_line_open{false};
}  // namespace

bool ProgressLineOpen() { return g_line_open.load(); }

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::Add(long n) {
  const long done = done_.fetch_add(n) + n;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  Print(done, false);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (quiet_) return;
  std::lock_guard<std::mutex> lock(mu_);
  Print(done_.load(), true);
}

void Progress::Print(long done, bool final) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "\r%s %ld/%ld (%.1f s)%s", label_.c_str(), done, total_, s,
               final ? "\n" : "");
  std::fflush(stderr);
  g_line_open = !final;
}

}  // namespace bopeval

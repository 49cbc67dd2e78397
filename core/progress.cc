#include "core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace bopeval {
namespace {
std::atomic<bool> g_line_open{false};
}  // namespace

bool ProgressLineOpen() { return g_line_open.load(); }

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) == 1) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::Add(long n) {
  const long done = done_.fetch_add(n) + n;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  // A terminal gets one line rewritten in place; a log (CI) a plain line every 10 s.
  if (now - last_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(10000)))
    return;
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
  std::string eta;
  if (!final && done > 0 && done < total_)
    eta = fmt::format(", ETA {:.0f} s", s / static_cast<double>(done) * (total_ - done));
  if (tty_) {
    std::fprintf(stderr, "\r%s %ld/%ld (%.1f s%s)%s", label_.c_str(), done, total_, s, eta.c_str(),
                 final ? "\x1b[K\n" : "\x1b[K");
    g_line_open = !final;
  } else {
    std::fprintf(stderr, "%s %ld/%ld (%.1f s%s)\n", label_.c_str(), done, total_, s, eta.c_str());
  }
  std::fflush(stderr);
}

}  // namespace bopeval

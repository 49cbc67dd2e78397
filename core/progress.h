// Progress on stderr, "<label> 12/80 (3.1 s, ETA 17 s)": on a terminal one line rewritten in
// place (\r) every 200 ms, otherwise (a CI log) a plain line every 10 s, and the final count
// either way; nothing when quiet. Thread-safe Add().
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace bopeval {

// True while a progress line is on stderr without its final newline (an error
// message then starts on a new line).
bool ProgressLineOpen();

class Progress {
 public:
  Progress(std::string label, long total, bool quiet);
  ~Progress();
  void Add(long n = 1);
  void Finish();

 private:
  void Print(long done, bool final);
  std::string label_;
  long total_;
  bool quiet_;
  bool tty_ = false;  // stderr is a terminal: one line updated in place; else a line per 10 s
  bool finished_ = false;
  std::atomic<long> done_{0};
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace bopeval

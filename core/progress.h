// A progress line on stderr ("\r<label> 12/80"), silent when quiet or when
// stderr is not a terminal and the task is short. Thread-safe Add().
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
  bool finished_ = false;
  std::atomic<long> done_{0};
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace bopeval

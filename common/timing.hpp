#pragma once
// Wall-clock stopwatch and per-stage statistics (mean, p95) for the run summaries.
#include <chrono>
#include <string>
#include <vector>

namespace sp {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  void reset() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

class StageStats {
 public:
  void add(double ms) { samples_.push_back(ms); }
  std::size_t count() const { return samples_.size(); }
  double mean() const;
  double percentile(double p) const;  // p in [0, 100], nearest rank
  double total() const;

 private:
  std::vector<double> samples_;
};

}  // namespace sp

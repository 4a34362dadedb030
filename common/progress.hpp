#pragma once
// A progress bar on stderr with items/s; redraws in place on a terminal, prints every 10 % otherwise.
#include <chrono>
#include <cstddef>
#include <string>

namespace sp {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, bool enabled = true);
  void update(std::size_t done, const std::string& extra = {});
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_, tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace sp

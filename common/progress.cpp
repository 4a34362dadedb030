#include "common/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace sp {

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(fileno(stderr))),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::update(std::size_t done, const std::string& extra) {
  if (!enabled_ || total_ == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
  const double frac = double(done) / double(total_);
  if (tty_) {
    if (done != total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    constexpr int width = 30;
    const int fill = int(frac * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu %.1f/s %s", label_.c_str(), fill,
                 "##############################", width - fill, "", done, total_, rate, extra.c_str());
    std::fflush(stderr);
  } else {
    const int decile = int(frac * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s %3d%% %zu/%zu %.1f/s %s\n", label_.c_str(), decile * 10, done, total_, rate,
                 extra.c_str());
  }
}

void ProgressBar::finish() {
  if (enabled_ && tty_) std::fprintf(stderr, "\n");
  enabled_ = false;
}

}  // namespace sp

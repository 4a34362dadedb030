#include "common/timing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sp {

double StageStats::total() const { return std::accumulate(samples_.begin(), samples_.end(), 0.0); }

double StageStats::mean() const { return samples_.empty() ? 0.0 : total() / double(samples_.size()); }

double StageStats::percentile(double p) const {
  if (samples_.empty()) return 0.0;
  std::vector<double> s = samples_;
  std::sort(s.begin(), s.end());
  const auto rank = std::size_t(std::ceil(p / 100.0 * double(s.size())));
  return s[std::clamp<std::size_t>(rank, 1, s.size()) - 1];
}

}  // namespace sp

#include "data/scan_stats.hpp"

#include <algorithm>
#include <cmath>
#include "data/rings.hpp"
#include "data/stats_table.hpp"

namespace sp {
namespace {
constexpr int kRangeBins = 8;    // 10 m each, the last open-ended
constexpr int kReflBins = 10;

using stats_table::median;
}  // namespace

ScanStats compute_scan_stats(const PointCloud& cloud, double ground_z) {
  ScanStats s;
  s.points = cloud.size();
  s.range_hist.assign(kRangeBins, 0.0);
  s.reflectance_hist.assign(kReflBins, 0.0);
  if (cloud.empty()) return s;

  const RingSplit split = split_rings_by_azimuth(cloud);
  s.rings = split.ring_count;
  std::vector<double> per_ring(std::size_t(split.ring_count), 0.0);
  for (int r : split.ring_of_point) per_ring[std::size_t(r)] += 1.0;
  s.ring_points_min = *std::min_element(per_ring.begin(), per_ring.end());
  s.ring_points_max = *std::max_element(per_ring.begin(), per_ring.end());
  s.ring_points_median = median(per_ring);

  std::vector<double> ranges;
  ranges.reserve(cloud.size());
  double refl_sum = 0;
  std::size_t ground = 0;
  for (const auto& p : cloud) {
    const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    ranges.push_back(r);
    s.range_hist[std::size_t(std::min(kRangeBins - 1, int(r / 10.0)))] += 1;
    s.reflectance_hist[std::size_t(std::clamp(int(p.intensity * kReflBins), 0, kReflBins - 1))] += 1;
    refl_sum += p.intensity;
    if (p.z < ground_z) ++ground;
  }
  const double n = double(cloud.size());
  for (auto& h : s.range_hist) h /= n;
  for (auto& h : s.reflectance_hist) h /= n;
  s.range_min = *std::min_element(ranges.begin(), ranges.end());
  s.range_max = *std::max_element(ranges.begin(), ranges.end());
  s.range_median = median(ranges);
  s.reflectance_mean = refl_sum / n;
  s.ground_fraction = double(ground) / n;
  return s;
}

std::string format_scan_stats(const std::vector<std::string>& names, const std::vector<ScanStats>& stats) {
  std::string out = "| statistic |";
  for (const auto& n : names) out += " " + n + " |";
  out += "\n|---|";
  for (std::size_t i = 0; i < names.size(); ++i) out += "---|";
  out += "\n";
  using stats_table::fmt;
  auto row = [&](const std::string& label, auto value_of) { stats_table::row(out, label, stats, value_of); };
  row("points", [&](const ScanStats& s) { return std::to_string(s.points); });
  row("rings", [&](const ScanStats& s) { return std::to_string(s.rings); });
  row("points/ring min / median / max", [&](const ScanStats& s) {
    return fmt("%.0f", s.ring_points_min) + " / " + fmt("%.0f", s.ring_points_median) + " / " +
           fmt("%.0f", s.ring_points_max);
  });
  row("range min / median / max (m)", [&](const ScanStats& s) {
    return fmt("%.1f", s.range_min) + " / " + fmt("%.1f", s.range_median) + " / " + fmt("%.1f", s.range_max);
  });
  for (int b = 0; b < kRangeBins; ++b) {
    const std::string label = b + 1 < kRangeBins ? "range " + std::to_string(b * 10) + "-" +
                                                       std::to_string(b * 10 + 10) + " m"
                                                 : "range >= " + std::to_string(b * 10) + " m";
    row(label, [&](const ScanStats& s) { return fmt("%.1f %%", 100.0 * s.range_hist[std::size_t(b)]); });
  }
  for (int b = 0; b < kReflBins; ++b) {
    const std::string label = "reflectance " + fmt("%.1f", b / 10.0) + "-" + fmt("%.1f", (b + 1) / 10.0);
    row(label, [&](const ScanStats& s) { return fmt("%.1f %%", 100.0 * s.reflectance_hist[std::size_t(b)]); });
  }
  row("reflectance mean", [&](const ScanStats& s) { return fmt("%.3f", s.reflectance_mean); });
  row("ground fraction (z < -1.5 m)", [&](const ScanStats& s) { return fmt("%.1f %%", 100.0 * s.ground_fraction); });
  return out;
}

}  // namespace sp

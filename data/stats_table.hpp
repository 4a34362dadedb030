#pragma once
// The realism report's helpers (data/scan_stats.hpp, data/surface_stats.hpp): a median and the Markdown
// rows with one column per scan.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace sp::stats_table {

// The median of v (the upper one of an even count); 0 for none.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// printf-style formatting of one number.
inline std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Appends "| label | value_of(s) | ... |" for every scan's statistics s.
template <class Stats, class ValueOf>
void row(std::string& out, const std::string& label, const std::vector<Stats>& stats, ValueOf value_of) {
  out += "| " + label + " |";
  for (const auto& s : stats) out += " " + value_of(s) + " |";
  out += "\n";
}

}  // namespace sp::stats_table

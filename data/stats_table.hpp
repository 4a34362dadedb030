#pragma once
// The realism report's Markdown rows: one column per scan (data/scan_stats.hpp, data/surface_stats.hpp).
#include <cstdio>
#include <string>
#include <vector>

namespace sp::stats_table {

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

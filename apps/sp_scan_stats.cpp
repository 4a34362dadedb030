// sp_scan_stats: the realism report. Prints the statistics of KITTI .bin scans side by side
// (points, points per ring, range and reflectance histograms, ground fraction).
//   sp_scan_stats A.bin [B.bin ...] [--name NAME ...] [--xyz]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "data/kitti_io.hpp"
#include "data/scan_stats.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Scan statistics side by side (realism report)"};
  std::vector<std::string> files, names;
  bool xyz = false;
  app.add_option("files", files, "KITTI .bin scans")->required()->check(CLI::ExistingFile);
  app.add_option("--name", names, "column names (default: file names)");
  app.add_flag("--xyz", xyz, "12-byte xyz-only points");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<sp::ScanStats> stats;
    for (std::size_t i = 0; i < files.size(); ++i) {
      stats.push_back(sp::compute_scan_stats(sp::read_velodyne_bin(files[i], xyz ? sp::BinFormat::xyz : sp::BinFormat::xyzi)));
      if (names.size() <= i) names.push_back(std::filesystem::path(files[i]).filename().string());
    }
    std::fputs(sp::format_scan_stats(names, stats).c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_scan_stats: error: %s\n", e.what());
    return 1;
  }
}

// sp_scan_stats: the realism report. Prints the statistics of KITTI .bin scans side by side
// (points, points per ring, range and reflectance histograms, ground fraction).
//   sp_scan_stats A.bin [B.bin ...] [--name NAME ...] [--xyz]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "data/scan_stats.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Scan statistics side by side (realism report)"};
  std::vector<std::string> files, names;
  bool xyz = false;
  app.add_option("files", files, "KITTI .bin scans")->required()->check(CLI::ExistingFile);
  // One value an occurrence, so that a scan given after --name NAME stays a scan.
  app.add_option("--name", names, "column name of the next scan in order (repeat; default: file names)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--xyz", xyz, "12-byte xyz-only points");
  CLI11_PARSE(app, argc, argv);
  try {
    if (names.size() > files.size())
      throw sp::Error(std::to_string(names.size()) + " --name values for " + std::to_string(files.size()) + " scans");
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

// sp_scan_stats: the realism report. Prints the statistics of KITTI .bin scans side by side: points,
// points per ring, range and reflectance histograms, ground fraction (data/scan_stats.hpp), and the
// statistics that decide registration (data/surface_stats.hpp).
//   sp_scan_stats A.bin [B.bin ...] [--name NAME ...] [--xyz] [--correct-elevation DEG]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "data/elevation_correction.hpp"
#include "data/scan_stats.hpp"
#include "data/surface_stats.hpp"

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
  double correct_deg = 0.0;
  app.add_option("--correct-elevation", correct_deg,
                 "raise every point by DEG first (KITTI's 0.205 deg artefact; default 0: the scans as stored)")
      ->check(CLI::Range(-2.0, 2.0));
  CLI11_PARSE(app, argc, argv);
  try {
    if (names.size() > files.size())
      throw sp::Error(std::to_string(names.size()) + " --name values for " + std::to_string(files.size()) + " scans");
    std::vector<sp::ScanStats> stats;
    std::vector<sp::SurfaceStats> surfaces;
    for (std::size_t i = 0; i < files.size(); ++i) {
      sp::PointCloud cloud = sp::read_velodyne_bin(files[i], xyz ? sp::BinFormat::xyz : sp::BinFormat::xyzi);
      sp::correct_elevation(cloud, correct_deg);
      stats.push_back(sp::compute_scan_stats(cloud));
      surfaces.push_back(sp::compute_surface_stats(cloud));
      if (names.size() <= i) names.push_back(std::filesystem::path(files[i]).filename().string());
    }
    std::fputs((sp::format_scan_stats(names, stats) + sp::format_surface_stats(surfaces)).c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_scan_stats: error: %s\n", e.what());
    return 1;
  }
}

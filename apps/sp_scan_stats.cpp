// sp_scan_stats: the realism report. Prints the statistics of KITTI .bin scans side by side: points,
// points per ring, range and reflectance histograms, ground fraction (data/scan_stats.hpp), and the
// statistics that decide registration (data/surface_stats.hpp).
//   sp_scan_stats A.bin [B.bin ...] [--name NAME ...] [--xyz] [--correct-elevation DEG] [--range-image OUT.png]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "data/elevation_correction.hpp"
#include "data/scan_stats.hpp"
#include "data/rings.hpp"
#include "data/surface_stats.hpp"
#include "evaluation/map_plot.hpp"

namespace {

// The scans as range images one above the other: a row a ring (drawn kRowPixels high), a column every
// kColumnStep degrees of azimuth from the front, shaded by log range (light near, dark far) with missing
// returns black, so that per-ring offsets, gaps and the scene's texture can be compared by eye.
void write_range_images(const std::string& path, const std::vector<sp::PointCloud>& clouds) {
  constexpr int kRings = 64, kRowPixels = 3, kGap = 6;
  constexpr double kColumnStep = 0.36;  // two HDL-64E columns a pixel
  const int width = int(std::lround(360.0 / kColumnStep));
  sp::MapRaster img;
  img.width = width;
  img.height = int(clouds.size()) * (kRings * kRowPixels + kGap);
  img.rgb.assign(std::size_t(img.width) * std::size_t(img.height) * 3, 255);
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    const sp::RingSplit split = sp::split_rings_by_azimuth(clouds[k]);
    const int top = int(k) * (kRings * kRowPixels + kGap);
    for (int y = top; y < top + kRings * kRowPixels; ++y)
      std::fill_n(img.rgb.begin() + long(std::size_t(y) * std::size_t(width) * 3), width * 3, 0);
    for (std::size_t i = 0; i < clouds[k].size(); ++i) {
      const auto& p = clouds[k][i];
      const int ring = split.ring_of_point[i];
      if (ring >= kRings) continue;
      double az = std::atan2(double(p.y), double(p.x)) * 180.0 / M_PI;
      if (az < 0) az += 360.0;
      const int x = std::min(width - 1, int(az / kColumnStep));
      const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
      const auto shade = std::uint8_t(std::clamp(255.0 - 200.0 * std::log(std::max(r, 2.0) / 2.0) / std::log(40.0), 40.0, 255.0));
      for (int dy = 0; dy < kRowPixels; ++dy) {
        const std::size_t at = (std::size_t(top + ring * kRowPixels + dy) * std::size_t(width) + std::size_t(x)) * 3;
        img.rgb[at] = img.rgb[at + 1] = img.rgb[at + 2] = shade;
      }
    }
  }
  sp::write_png(path, img);
}

}  // namespace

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
      ->check(CLI::Range(-sp::kMaxElevationCorrectionDeg, sp::kMaxElevationCorrectionDeg));
  std::string range_image;
  app.add_option("--range-image", range_image, "also write the scans as range images, one above the other (PNG)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (names.size() > files.size())
      throw sp::Error(std::to_string(names.size()) + " --name values for " + std::to_string(files.size()) + " scans");
    std::vector<sp::ScanStats> stats;
    std::vector<sp::SurfaceStats> surfaces;
    std::vector<sp::PointCloud> clouds;
    for (std::size_t i = 0; i < files.size(); ++i) {
      sp::PointCloud cloud = sp::read_velodyne_bin(files[i], xyz ? sp::BinFormat::xyz : sp::BinFormat::xyzi);
      sp::correct_elevation(cloud, correct_deg);
      stats.push_back(sp::compute_scan_stats(cloud));
      surfaces.push_back(sp::compute_surface_stats(cloud));
      if (!range_image.empty()) clouds.push_back(std::move(cloud));
      if (names.size() <= i) names.push_back(std::filesystem::path(files[i]).filename().string());
    }
    if (!range_image.empty()) write_range_images(range_image, clouds);
    std::fputs((sp::format_scan_stats(names, stats) + sp::format_surface_stats(surfaces)).c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_scan_stats: error: %s\n", e.what());
    return 1;
  }
}

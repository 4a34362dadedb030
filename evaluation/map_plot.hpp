#pragma once
// A top-down picture of a run's map with the trajectories over it (sp_eval --map): the first check a
// mapping engineer makes before trusting a pose file (are the walls straight and single, does a revisit
// land on the same facades?). The map and the poses are in the same frame, sp_odom's output frame (the
// camera frame with calib.txt), drawn as the devkit draws trajectories: x to the right, z up the page.
#include <cstdint>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "evaluation/plots.hpp"

namespace sp {

struct MapPlotConfig {
  double metres_per_pixel = 0.25;  // sp_odom --save-map keeps a point every 0.2 m
  int max_pixels = 2400;           // the longer side; a coarser scale where the drive is larger
  int margin_pixels = 20;
};

struct MapRaster {
  int width = 0, height = 0;
  double metres_per_pixel = 0;
  double x0 = 0, z1 = 0;            // the output frame's x and z at the top-left pixel's corner
  std::vector<std::uint8_t> rgb;    // row-major, 3 bytes a pixel, top row first
};

// The map's points counted per pixel, shaded by log(count) (a facade seen from above collects many points
// a pixel and shows dark, the ground few and light), each trajectory (x, z pairs as trajectory_series
// makes them) drawn over it in its colour.
MapRaster rasterize_map(const PointCloud& map, const std::vector<PlotSeries>& trajectories,
                        const MapPlotConfig& cfg = {});

// Writes the raster as an 8-bit RGB PNG (libpng); sp::Error naming the file when it cannot be written.
void write_png(const std::string& path, const MapRaster& raster);

// An SVG of the picture: the PNG (by file name, beside it) with a legend and a scale bar.
std::string map_svg(const std::string& png_name, const MapRaster& raster, const std::vector<PlotSeries>& trajectories);

}  // namespace sp

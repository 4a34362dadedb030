#include "evaluation/map_plot.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "common/error.hpp"

namespace sp {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

Rgb parse_color(const std::string& css) {
  unsigned r = 0, g = 0, b = 0;
  if (css.size() == 7 && css[0] == '#' && std::sscanf(css.c_str() + 1, "%02x%02x%02x", &r, &g, &b) == 3)
    return {std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)};
  return {0, 0, 0};
}

}  // namespace

MapRaster rasterize_map(const PointCloud& map, const std::vector<PlotSeries>& trajectories, const MapPlotConfig& cfg) {
  double x0 = 1e300, x1 = -1e300, z0 = 1e300, z1 = -1e300;
  const auto extend = [&](double x, double z) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), z0 = std::min(z0, z), z1 = std::max(z1, z);
  };
  for (const PointXYZI& p : map) extend(p.x, p.z);
  for (const PlotSeries& s : trajectories)
    for (const auto& [x, z] : s.points) extend(x, z);
  if (x0 > x1) x0 = z0 = 0, x1 = z1 = 1;  // nothing to draw: a blank picture
  MapRaster r;
  const double span = std::max(x1 - x0, z1 - z0);
  const int inner = std::max(1, cfg.max_pixels - 2 * cfg.margin_pixels);
  r.metres_per_pixel = std::max(cfg.metres_per_pixel, span / inner);
  const double margin = cfg.margin_pixels * r.metres_per_pixel;
  r.x0 = x0 - margin;
  r.z1 = z1 + margin;
  r.width = int(std::ceil((x1 - x0 + 2 * margin) / r.metres_per_pixel)) + 1;
  r.height = int(std::ceil((z1 - z0 + 2 * margin) / r.metres_per_pixel)) + 1;
  const auto pixel = [&](double x, double z, int& col, int& row) {
    col = std::clamp(int((x - r.x0) / r.metres_per_pixel), 0, r.width - 1);
    row = std::clamp(int((r.z1 - z) / r.metres_per_pixel), 0, r.height - 1);
  };

  std::vector<std::uint32_t> count(std::size_t(r.width) * r.height, 0);
  for (const PointXYZI& p : map) {
    int col, row;
    pixel(p.x, p.z, col, row);
    ++count[std::size_t(row) * r.width + col];
  }
  // Shade by log(count) relative to a high percentile, so that one dense pole does not wash out the rest.
  std::vector<std::uint32_t> occupied;
  for (std::uint32_t c : count)
    if (c > 0) occupied.push_back(c);
  double top = 1;
  if (!occupied.empty()) {
    const std::size_t k = std::size_t(0.98 * double(occupied.size() - 1));
    std::nth_element(occupied.begin(), occupied.begin() + std::ptrdiff_t(k), occupied.end());
    top = std::max<double>(1, occupied[k]);
  }
  r.rgb.assign(std::size_t(r.width) * r.height * 3, 255);
  for (std::size_t i = 0; i < count.size(); ++i) {
    if (count[i] == 0) continue;
    const double shade = std::min(1.0, std::log1p(double(count[i])) / std::log1p(top));
    const auto v = std::uint8_t(std::lround(215.0 * (1.0 - shade)));  // 215: a single point still shows
    r.rgb[3 * i] = r.rgb[3 * i + 1] = r.rgb[3 * i + 2] = v;
  }
  // The trajectories over the map, 2 pixels wide.
  for (const PlotSeries& s : trajectories) {
    const Rgb c = parse_color(s.color);
    for (std::size_t k = 1; k < s.points.size(); ++k) {
      const auto [xa, za] = s.points[k - 1];
      const auto [xb, zb] = s.points[k];
      const double len = std::hypot(xb - xa, zb - za) / r.metres_per_pixel;
      const int steps = std::max(1, int(std::ceil(2 * len)));
      for (int j = 0; j <= steps; ++j) {
        const double t = double(j) / steps;
        int col, row;
        pixel(xa + t * (xb - xa), za + t * (zb - za), col, row);
        for (int dr = 0; dr < 2; ++dr)
          for (int dc = 0; dc < 2; ++dc) {
            const int rr = std::min(row + dr, r.height - 1), cc = std::min(col + dc, r.width - 1);
            std::uint8_t* px = &r.rgb[(std::size_t(rr) * r.width + cc) * 3];
            px[0] = c.r, px[1] = c.g, px[2] = c.b;
          }
      }
    }
  }
  return r;
}

void write_png(const std::string& path, const MapRaster& raster) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw Error(path + ": cannot write");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error(path + ": cannot create the PNG writer");
  }
  // libpng reports errors by longjmp; no C++ object with a destructor lives between here and the writes.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(path + ": writing the PNG failed");
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, png_uint_32(raster.width), png_uint_32(raster.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int row = 0; row < raster.height; ++row)
    png_write_row(png, raster.rgb.data() + std::size_t(row) * raster.width * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

std::string map_svg(const std::string& png_name, const MapRaster& raster, const std::vector<PlotSeries>& trajectories) {
  // A scale bar of a round length near a fifth of the picture's width.
  const double width_m = raster.width * raster.metres_per_pixel;
  const double base = std::pow(10.0, std::floor(std::log10(width_m / 5)));
  const double bar = 5 * base <= width_m / 5 ? 5 * base : 2 * base <= width_m / 5 ? 2 * base : base;
  const double bar_px = bar / raster.metres_per_pixel;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"" +
                    std::to_string(raster.width) + "\" height=\"" + std::to_string(raster.height + 40) + "\">\n";
  svg += "<image x=\"0\" y=\"0\" width=\"" + std::to_string(raster.width) + "\" height=\"" +
         std::to_string(raster.height) + "\" xlink:href=\"" + png_name + "\" href=\"" + png_name + "\"/>\n";
  const int y = raster.height + 25;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "<line x1=\"10\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"black\" stroke-width=\"3\"/>"
                "<text x=\"%.1f\" y=\"%d\" font-family=\"sans-serif\" font-size=\"13\">%g m</text>\n",
                y, 10 + bar_px, y, 16 + bar_px, y + 5, bar);
  svg += buf;
  double x = 40 + bar_px + 60;
  for (const PlotSeries& s : trajectories) {
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%.1f\" y=\"%d\" width=\"14\" height=\"4\" fill=\"%s\"/>"
                  "<text x=\"%.1f\" y=\"%d\" font-family=\"sans-serif\" font-size=\"13\">",
                  x, y - 2, s.color.c_str(), x + 20, y + 5);
    svg += buf + s.name + "</text>\n";
    x += 40 + 8.0 * double(s.name.size());
  }
  return svg + "</svg>\n";
}

}  // namespace sp

#include "evaluation/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/config.hpp"
#include "evaluation/map_plot.hpp"

namespace sp {
namespace {

std::string num(double v) {
  if (std::abs(v) < 1e-9) v = 0.0;  // no "-0" tick labels
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// "Nice" tick step for a range (1, 2, 5 x 10^k).
double tick_step(double range, int target = 6) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}

}  // namespace

const char* series_color(std::size_t i) {
  static const char* palette[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"};
  return palette[i % (sizeof palette / sizeof *palette)];
}

std::string svg_line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                           const std::vector<PlotSeries>& series, bool equal_aspect, int width, int height) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (const auto& [x, y] : s.points) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (!equal_aspect) y0 = std::min(y0, 0.0);
  auto pad = [](double& a, double& b) {
    const double d = std::max(b - a, 1e-9);
    a -= 0.05 * d, b += 0.05 * d;
  };
  pad(x0, x1), pad(y0, y1);
  const double ml = 70, mr = 20, mt = 40, mb = 55;
  const double pw = width - ml - mr, ph = height - mt - mb;
  if (equal_aspect) {  // grow the smaller range so that one metre is as long on both axes
    const double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph;
    if (sx > sy) {
      const double c = 0.5 * (y0 + y1), h = 0.5 * sx * ph;
      y0 = c - h, y1 = c + h;
    } else {
      const double c = 0.5 * (x0 + x1), h = 0.5 * sy * pw;
      x0 = c - h, x1 = c + h;
    }
  }
  auto X = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return mt + ph - (y - y0) / (y1 - y0) * ph; };
  std::string o = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
                  std::to_string(height) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<text x=\"" + num(width / 2.0) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" + escape(title) + "</text>\n";
  // Grid and ticks.
  const double xs = tick_step(x1 - x0), ys = tick_step(y1 - y0);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1; x += xs) {
    o += "<line x1=\"" + num(X(x)) + "\" y1=\"" + num(mt) + "\" x2=\"" + num(X(x)) + "\" y2=\"" + num(mt + ph) +
         "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + num(X(x)) + "\" y=\"" + num(mt + ph + 16) + "\" text-anchor=\"middle\">" + num(x) + "</text>\n";
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1; y += ys) {
    o += "<line x1=\"" + num(ml) + "\" y1=\"" + num(Y(y)) + "\" x2=\"" + num(ml + pw) + "\" y2=\"" + num(Y(y)) +
         "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + num(ml - 6) + "\" y=\"" + num(Y(y) + 4) + "\" text-anchor=\"end\">" + num(y) + "</text>\n";
  }
  o += "<rect x=\"" + num(ml) + "\" y=\"" + num(mt) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
       "\" fill=\"none\" stroke=\"black\"/>\n";
  o += "<text x=\"" + num(ml + pw / 2) + "\" y=\"" + num(height - 12.0) + "\" text-anchor=\"middle\">" + escape(x_label) + "</text>\n";
  o += "<text transform=\"translate(16," + num(mt + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + escape(y_label) + "</text>\n";
  // Series, then the legend on a white box above them (a legend over a line must stay readable).
  std::size_t longest = 0;
  for (const auto& s : series) {
    longest = std::max(longest, s.name.size());
    std::string pts;
    for (const auto& [x, y] : s.points) pts += num(X(x)) + "," + num(Y(y)) + " ";
    o += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.8\"" +
         (s.dashed ? " stroke-dasharray=\"6,3\"" : "") + " points=\"" + pts + "\"/>\n";
    if (s.points.size() <= 30)
      for (const auto& [x, y] : s.points)
        o += "<circle cx=\"" + num(X(x)) + "\" cy=\"" + num(Y(y)) + "\" r=\"3\" fill=\"" + s.color + "\"/>\n";
  }
  if (!series.empty())
    o += "<rect x=\"" + num(ml + 4) + "\" y=\"" + num(mt + 4) + "\" width=\"" + num(44 + 7.0 * double(longest)) +
         "\" height=\"" + num(8 + 16.0 * double(series.size())) +
         "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbbbbb\"/>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const double ly = mt + 16 + 16.0 * double(k);
    o += "<line x1=\"" + num(ml + 10) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(ml + 34) + "\" y2=\"" + num(ly - 4) +
         "\" stroke=\"" + s.color + "\" stroke-width=\"2\"" + (s.dashed ? " stroke-dasharray=\"6,3\"" : "") +
         "/><text x=\"" + num(ml + 40) + "\" y=\"" + num(ly) + "\">" + escape(s.name) + "</text>\n";
  }
  return o + "</svg>\n";
}

PlotSeries trajectory_series(const std::string& name, const std::string& color, const std::vector<Pose>& camera_poses) {
  PlotSeries s{name, color, {}, false};
  for (std::size_t i = 0; i < camera_poses.size(); i += 3)
    s.points.push_back({camera_poses[i].translation().x(), camera_poses[i].translation().z()});
  if (!camera_poses.empty() && (camera_poses.size() - 1) % 3 != 0)
    s.points.push_back({camera_poses.back().translation().x(), camera_poses.back().translation().z()});
  return s;
}

std::string trajectory_svg(const std::string& title, const std::vector<PlotSeries>& series) {
  return svg_line_chart(title, "x [m]", "z [m]", series, true, 640, 640);
}

std::string error_vs_length_svg(const std::vector<ErrorCurvePoint>& curve, bool rotation) {
  PlotSeries s{rotation ? "rotation error" : "translation error", "#1f77b4", {}, false};
  for (const auto& p : curve) s.points.push_back({p.x, rotation ? p.r_err * 180.0 / M_PI * 100.0 : p.t_err * 100.0});
  return svg_line_chart(rotation ? "Rotation error vs path length" : "Translation error vs path length",
                        "path length [m]", rotation ? "rotation error [deg/100 m]" : "translation error [%]", {s});
}

std::string error_vs_speed_svg(const std::vector<ErrorCurvePoint>& curve, bool rotation) {
  PlotSeries s{rotation ? "rotation error" : "translation error", "#1f77b4", {}, false};
  for (const auto& p : curve) s.points.push_back({p.x * 3.6, rotation ? p.r_err * 180.0 / M_PI * 100.0 : p.t_err * 100.0});
  return svg_line_chart(rotation ? "Rotation error vs speed" : "Translation error vs speed", "speed [km/h]",
                        rotation ? "rotation error [deg/100 m]" : "translation error [%]", {s});
}

void write_evaluation_plots(const std::string& dir, const std::string& title, const std::vector<Pose>& gt,
                            const std::vector<Pose>& result, const std::vector<SegmentError>& errors,
                            const KittiMetricConfig& config, const PointCloud* map) {
  std::filesystem::create_directories(dir);
  const auto d = std::filesystem::path(dir);
  const std::vector<PlotSeries> paths = {trajectory_series("Ground Truth", "#d62728", gt),
                                         trajectory_series("Estimate", "#1f77b4", result)};
  write_text_file((d / "trajectory.svg").string(), trajectory_svg(title, paths));
  std::string map_html;
  if (map != nullptr) {
    const MapRaster raster = rasterize_map(*map, paths);
    write_png((d / "map.png").string(), raster);
    write_text_file((d / "map.svg").string(), map_svg("map.png", raster, paths));
    map_html = "<br><img src=\"map.svg\">";
  }
  const auto by_len = errors_by_length(errors, config);
  const auto by_speed = errors_by_speed(errors);
  write_text_file((d / "tl.svg").string(), error_vs_length_svg(by_len, false));
  write_text_file((d / "rl.svg").string(), error_vs_length_svg(by_len, true));
  write_text_file((d / "ts.svg").string(), error_vs_speed_svg(by_speed, false));
  write_text_file((d / "rs.svg").string(), error_vs_speed_svg(by_speed, true));
  write_text_file((d / "index.html").string(),
                  "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + escape(title) +
                      "</title></head><body style=\"font-family:sans-serif\"><h1>" + escape(title) +
                      "</h1><img src=\"trajectory.svg\"><br><img src=\"tl.svg\"><img src=\"rl.svg\"><br>"
                      "<img src=\"ts.svg\"><img src=\"rs.svg\">" + map_html + "</body></html>\n");
}

}  // namespace sp

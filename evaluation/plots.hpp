#pragma once
// Plots as standalone SVG (viewable in any browser) and an HTML page that gathers them: the top-down
// trajectory (ground truth vs one or several estimates, like the paper's Figure 4), error vs segment
// length and error vs speed (the devkit's plots).
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"
#include "evaluation/kitti_metric.hpp"

namespace sp {

struct PlotSeries {
  std::string name;
  std::string color;  // CSS colour
  std::vector<std::pair<double, double>> points;
  bool dashed = false;
};

// A line chart; `equal_aspect` keeps metres square (trajectories).
std::string svg_line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                           const std::vector<PlotSeries>& series, bool equal_aspect = false, int width = 640,
                           int height = 480);

// Top-down path in the camera frame as the devkit draws it: x (right) against z (forward), every 3rd pose.
PlotSeries trajectory_series(const std::string& name, const std::string& color, const std::vector<Pose>& camera_poses);

std::string trajectory_svg(const std::string& title, const std::vector<PlotSeries>& series);
std::string error_vs_length_svg(const std::vector<ErrorCurvePoint>& curve, bool rotation);
std::string error_vs_speed_svg(const std::vector<ErrorCurvePoint>& curve, bool rotation);

// Writes DIR/trajectory.svg, DIR/tl.svg, DIR/rl.svg, DIR/ts.svg, DIR/rs.svg and DIR/index.html; with a
// map (sp_odom --save-map, in the poses' frame) also DIR/map.png and DIR/map.svg (evaluation/map_plot.hpp).
void write_evaluation_plots(const std::string& dir, const std::string& title, const std::vector<Pose>& gt,
                            const std::vector<Pose>& result, const std::vector<SegmentError>& errors,
                            const KittiMetricConfig& config = {}, const PointCloud* map = nullptr);

// Colour palette for several estimates.
const char* series_color(std::size_t i);

}  // namespace sp

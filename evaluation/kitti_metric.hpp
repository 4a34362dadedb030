#pragma once
// The KITTI odometry devkit metric (evaluate_odometry.cpp, see ../shared/reference/kitti.md):
// segments of 100..800 m starting every 10th frame, the strict last-frame rule, errors per segment, and
// averages pooled over all segments (and sequences).
#include <vector>

#include "common/pose.hpp"

namespace sp {

struct SegmentError {
  int first_frame = 0;   // index into the evaluated pose lists
  double r_err = 0;      // rad / m
  double t_err = 0;      // m / m
  double length = 0;     // m
  double speed = 0;      // m / s
};

struct KittiMetricConfig {
  std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  int step_size = 10;          // a segment starts every step_size evaluated frames
  double frame_period = 0.1;   // s between consecutive evaluated frames (0.1 * delta with frame skipping)
};

// Cumulative ground-truth path length at every frame.
std::vector<double> trajectory_distances(const std::vector<Pose>& gt);

// The first frame l > first with dist[l] > dist[first] + len (strict); -1 when the sequence ends before.
int last_frame_from_segment_length(const std::vector<double>& dist, int first, double len);

// Throws sp::Error when the two lists differ in length.
std::vector<SegmentError> sequence_errors(const std::vector<Pose>& gt, const std::vector<Pose>& result,
                                          const KittiMetricConfig& config = {});

struct KittiSummary {
  double t_rel = 0;   // %
  double r_rel = 0;   // deg / 100 m
  int segments = 0;
  struct PerLength {
    double length, t_rel, r_rel;
    int segments;
  };
  std::vector<PerLength> per_length;
};

// Pooled averages as the devkit prints them: t_rel = 100 * mean(t_err), r_rel = mean(r_err) * 180/pi * 100.
KittiSummary summarize(const std::vector<SegmentError>& errors, const KittiMetricConfig& config = {});

// The devkit's plot data: mean errors per segment length (when at least 3 segments) and per speed bin
// (centres 2, 4, ..., 24 m/s, segments within 2 m/s of the centre, at least 3).
struct ErrorCurvePoint {
  double x, t_err, r_err;  // x: length (m) or speed (m/s)
};
std::vector<ErrorCurvePoint> errors_by_length(const std::vector<SegmentError>& errors, const KittiMetricConfig& config = {});
std::vector<ErrorCurvePoint> errors_by_speed(const std::vector<SegmentError>& errors);

}  // namespace sp

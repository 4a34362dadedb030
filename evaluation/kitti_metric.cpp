#include "evaluation/kitti_metric.hpp"

#include <cmath>
#include <string>

#include "common/error.hpp"

namespace sp {

std::vector<double> trajectory_distances(const std::vector<Pose>& gt) {
  std::vector<double> dist;
  dist.reserve(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i)
    dist.push_back(i == 0 ? 0.0 : dist.back() + (gt[i].translation() - gt[i - 1].translation()).norm());
  return dist;
}

int last_frame_from_segment_length(const std::vector<double>& dist, int first, double len) {
  for (std::size_t i = std::size_t(first); i < dist.size(); ++i)
    if (dist[i] > dist[std::size_t(first)] + len) return int(i);
  return -1;
}

std::vector<SegmentError> sequence_errors(const std::vector<Pose>& gt, const std::vector<Pose>& result,
                                          const KittiMetricConfig& cfg) {
  if (gt.size() != result.size())
    throw Error("ground truth has " + std::to_string(gt.size()) + " poses but the result has " +
                std::to_string(result.size()));
  if (cfg.step_size < 1) throw Error("segment step size must be >= 1");
  const std::vector<double> dist = trajectory_distances(gt);
  std::vector<SegmentError> errors;
  for (int first = 0; first < int(gt.size()); first += cfg.step_size) {
    for (double len : cfg.lengths) {
      const int last = last_frame_from_segment_length(dist, first, len);
      if (last < 0) continue;
      const Pose delta_gt = gt[std::size_t(first)].inverse() * gt[std::size_t(last)];
      const Pose delta_res = result[std::size_t(first)].inverse() * result[std::size_t(last)];
      const Pose E = delta_res.inverse() * delta_gt;
      SegmentError e;
      e.first_frame = first;
      e.r_err = rotation_angle(E.linear()) / len;
      e.t_err = E.translation().norm() / len;
      e.length = len;
      e.speed = len / (cfg.frame_period * double(last - first + 1));
      errors.push_back(e);
    }
  }
  return errors;
}

KittiSummary summarize(const std::vector<SegmentError>& errors, const KittiMetricConfig& cfg) {
  KittiSummary s;
  s.segments = int(errors.size());
  double t = 0, r = 0;
  for (const auto& e : errors) t += e.t_err, r += e.r_err;
  if (!errors.empty()) {
    s.t_rel = 100.0 * t / double(errors.size());
    s.r_rel = r / double(errors.size()) * 180.0 / M_PI * 100.0;
  }
  for (double len : cfg.lengths) {
    double tl = 0, rl = 0;
    int n = 0;
    for (const auto& e : errors)
      if (e.length == len) tl += e.t_err, rl += e.r_err, ++n;
    s.per_length.push_back({len, n ? 100.0 * tl / n : 0.0, n ? rl / n * 180.0 / M_PI * 100.0 : 0.0, n});
  }
  return s;
}

std::vector<ErrorCurvePoint> errors_by_length(const std::vector<SegmentError>& errors, const KittiMetricConfig& cfg) {
  std::vector<ErrorCurvePoint> out;
  for (double len : cfg.lengths) {
    double t = 0, r = 0;
    int n = 0;
    for (const auto& e : errors)
      if (std::abs(e.length - len) < 1.0) t += e.t_err, r += e.r_err, ++n;
    if (n > 2) out.push_back({len, t / n, r / n});
  }
  return out;
}

std::vector<ErrorCurvePoint> errors_by_speed(const std::vector<SegmentError>& errors) {
  std::vector<ErrorCurvePoint> out;
  for (double speed = 2; speed < 25; speed += 2) {
    double t = 0, r = 0;
    int n = 0;
    for (const auto& e : errors)
      if (std::abs(e.speed - speed) < 2.0) t += e.t_err, r += e.r_err, ++n;
    if (n > 2) out.push_back({speed, t / n, r / n});
  }
  return out;
}

}  // namespace sp

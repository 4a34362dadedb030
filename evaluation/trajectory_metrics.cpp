#include "evaluation/trajectory_metrics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.hpp"

namespace sp {

ErrorStats error_stats(std::vector<double> v) {
  ErrorStats s;
  s.count = int(v.size());
  if (v.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double x : v) sum += x, sum2 += x * x, s.max = std::max(s.max, x);
  s.mean = sum / double(v.size());
  s.rmse = std::sqrt(sum2 / double(v.size()));
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

namespace {
void check_sizes(const std::vector<Pose>& gt, const std::vector<Pose>& result) {
  if (gt.size() != result.size())
    throw Error("ground truth has " + std::to_string(gt.size()) + " poses but the result has " +
                std::to_string(result.size()));
}
}  // namespace

AteResult absolute_trajectory_error(const std::vector<Pose>& gt, const std::vector<Pose>& result) {
  check_sizes(gt, result);
  AteResult out;
  if (gt.size() >= 3) {
    Eigen::Matrix3Xd src(3, result.size()), dst(3, gt.size());
    for (std::size_t i = 0; i < gt.size(); ++i) src.col(long(i)) = result[i].translation(), dst.col(long(i)) = gt[i].translation();
    out.T_gt_result.matrix() = Eigen::umeyama(src, dst, false);
  }
  std::vector<double> e;
  for (std::size_t i = 0; i < gt.size(); ++i)
    e.push_back((out.T_gt_result * result[i].translation() - gt[i].translation()).norm());
  out.translation = error_stats(std::move(e));
  return out;
}

RpeResult relative_pose_error(const std::vector<Pose>& gt, const std::vector<Pose>& result, int step) {
  check_sizes(gt, result);
  if (step < 1) throw Error("RPE step must be >= 1");
  std::vector<double> t, r;
  for (std::size_t i = 0; i + std::size_t(step) < gt.size(); ++i) {
    const Pose E = (result[i].inverse() * result[i + std::size_t(step)]).inverse() * (gt[i].inverse() * gt[i + std::size_t(step)]);
    t.push_back(E.translation().norm());
    r.push_back(rotation_angle(E.linear()) * 180.0 / M_PI);
  }
  return {error_stats(std::move(t)), error_stats(std::move(r))};
}

}  // namespace sp

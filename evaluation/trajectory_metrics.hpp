#pragma once
// What users of evo expect beside the KITTI metric: absolute trajectory error after an SE(3) Umeyama
// alignment, and the relative pose error between consecutive evaluated frames.
#include <vector>

#include "common/pose.hpp"

namespace sp {

struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, max = 0;
  int count = 0;
};
ErrorStats error_stats(std::vector<double> values);

struct AteResult {
  Pose T_gt_result = Pose::Identity();  // the alignment applied to the result
  ErrorStats translation;               // m
};
// Rigid (no scale) least-squares alignment of the result positions onto the ground truth.
AteResult absolute_trajectory_error(const std::vector<Pose>& gt, const std::vector<Pose>& result);

struct RpeResult {
  ErrorStats translation;  // m per step
  ErrorStats rotation;     // deg per step
};
// Errors of the relative motion between evaluated frames k and k + step.
RpeResult relative_pose_error(const std::vector<Pose>& gt, const std::vector<Pose>& result, int step = 1);

}  // namespace sp

#pragma once
// The registration benchmark of the paper's Table 1 (the DeepVCP protocol, ../shared/reference/kitti.md):
// pair selection, per-pair errors and the summary (mean / max errors, runtime, success recall).
#include <string>
#include <vector>

#include "common/pose.hpp"

namespace sp {

struct RegistrationPair {
  std::size_t source, target;
};

// Sources every `source_step` frames (from `skip_first` on); targets: every other frame whose
// ground-truth position lies within `radius` of the source's.
std::vector<RegistrationPair> select_registration_pairs(const std::vector<Pose>& gt, std::size_t source_step = 30,
                                                        double radius = 5.0, std::size_t skip_first = 0);

// theta = 2 asin(||R - R_gt||_F / sqrt(8)), the paper's chordal form of the geodesic angle (radians).
double rotation_error_chordal(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_gt);

struct PairResult {
  double rotation_error_deg = 0, translation_error_m = 0, runtime_ms = 0;
  bool ok = true;  // false when the method refused to return a pose (counted as a failure)
};

struct RegistrationSummary {
  double rot_mean = 0, rot_max = 0, trans_mean = 0, trans_max = 0, time_mean_ms = 0;
  double recall = 0;  // fraction with translation < 2 m and rotation < 5 deg
  int pairs = 0, refused = 0;
};
RegistrationSummary summarize_registration(const std::vector<PairResult>& results, double max_trans_m = 2.0,
                                           double max_rot_deg = 5.0);

}  // namespace sp

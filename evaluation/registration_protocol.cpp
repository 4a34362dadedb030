#include "evaluation/registration_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace sp {

std::vector<RegistrationPair> select_registration_pairs(const std::vector<Pose>& gt, std::size_t step, double radius,
                                                        std::size_t skip_first) {
  std::vector<RegistrationPair> pairs;
  for (std::size_t s = skip_first; s < gt.size(); s += std::max<std::size_t>(step, 1))
    for (std::size_t t = skip_first; t < gt.size(); ++t)
      if (t != s && (gt[t].translation() - gt[s].translation()).norm() <= radius) pairs.push_back({s, t});
  return pairs;
}

double rotation_error_chordal(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_gt) {
  const double x = std::min(1.0, (R - R_gt).norm() / std::sqrt(8.0));
  return 2.0 * std::asin(x);
}

RegistrationSummary summarize_registration(const std::vector<PairResult>& results, double max_trans, double max_rot) {
  RegistrationSummary s;
  s.pairs = int(results.size());
  int ok = 0, counted = 0;
  for (const auto& r : results) {
    s.time_mean_ms += r.runtime_ms;
    if (!r.ok) {
      ++s.refused;
      continue;
    }
    ++counted;
    s.rot_mean += r.rotation_error_deg, s.trans_mean += r.translation_error_m;
    s.rot_max = std::max(s.rot_max, r.rotation_error_deg);
    s.trans_max = std::max(s.trans_max, r.translation_error_m);
    if (r.translation_error_m < max_trans && r.rotation_error_deg < max_rot) ++ok;
  }
  if (counted) s.rot_mean /= counted, s.trans_mean /= counted;
  if (s.pairs) s.time_mean_ms /= s.pairs, s.recall = double(ok) / s.pairs;
  return s;
}

}  // namespace sp

#include "matcher/analysis/ground_truth.hpp"

#include <limits>

#include "common/error.hpp"

namespace sp {

GroundTruth label_ground_truth(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                               const Pose& T_a_b, const GroundTruthConfig& cfg) {
  if (cfg.unmatched_distance < cfg.match_distance)
    throw Error("ground truth: unmatched_distance (" + std::to_string(cfg.unmatched_distance) +
                ") must not be below match_distance (" + std::to_string(cfg.match_distance) + ")");
  const Eigen::Index n = kp_a.cols(), m = kp_b.cols();
  const Eigen::Matrix3f R = T_a_b.linear().cast<float>();
  const Eigen::Vector3f t = T_a_b.translation().cast<float>();
  const Eigen::Matrix3Xf b_in_a = (R * kp_b).colwise() + t;
  // n x m squared distances: 500 x 500 is a quarter of a million, cheaper than building trees.
  const Eigen::MatrixXf d2 = (kp_a.colwise().squaredNorm().transpose().replicate(1, m) +
                              b_in_a.colwise().squaredNorm().replicate(n, 1) - 2.f * kp_a.transpose() * b_in_a)
                                 .cwiseMax(0.f);
  std::vector<Eigen::Index> nn_a(std::size_t(n), -1), nn_b(std::size_t(m), -1);
  std::vector<float> best_a(std::size_t(n), std::numeric_limits<float>::infinity());
  std::vector<float> best_b(std::size_t(m), std::numeric_limits<float>::infinity());
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      const float v = d2(i, j);
      if (v < best_a[std::size_t(i)]) best_a[std::size_t(i)] = v, nn_a[std::size_t(i)] = j;
      if (v < best_b[std::size_t(j)]) best_b[std::size_t(j)] = v, nn_b[std::size_t(j)] = i;
    }
  const float match2 = float(cfg.match_distance * cfg.match_distance);
  const float unmatched2 = float(cfg.unmatched_distance * cfg.unmatched_distance);
  GroundTruth gt;
  std::vector<char> matched_b(std::size_t(m), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = nn_a[std::size_t(i)];
    if (j >= 0 && nn_b[std::size_t(j)] == i && best_a[std::size_t(i)] < match2) {
      gt.matches.emplace_back(int(i), int(j));
      matched_b[std::size_t(j)] = 1;
    } else if (best_a[std::size_t(i)] > unmatched2) {
      gt.unmatched_a.push_back(int(i));
    } else {
      ++gt.ignored_a;
    }
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    if (matched_b[std::size_t(j)]) continue;
    if (best_b[std::size_t(j)] > unmatched2) gt.unmatched_b.push_back(int(j));
    else ++gt.ignored_b;
  }
  return gt;
}

}  // namespace sp

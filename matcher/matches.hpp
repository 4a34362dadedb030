#pragma once
// Matches from the assignment (paper Sec. 3.3 / SuperGlue): mutual argmax over the inner n x m block of
// log P, confidence = P, kept at P >= min_confidence (paper: 0.6 before the SVD).
#include <Eigen/Core>
#include <vector>

#include "matcher/matcher_config.hpp"

namespace sp {

struct Match {
  int a = 0, b = 0;        // key-point indices in scan A and scan B
  float confidence = 0;    // P_ab
};

// log_p: (n+1) x (m+1) with the dustbins last.
std::vector<Match> extract_matches(const Eigen::MatrixXf& log_p, const MatchingConfig& cfg);

}  // namespace sp

#include "matcher/matches.hpp"

#include <cmath>

namespace sp {

std::vector<Match> extract_matches(const Eigen::MatrixXf& log_p, const MatchingConfig& cfg) {
  std::vector<Match> out;
  const Eigen::Index n = log_p.rows() - 1, m = log_p.cols() - 1;
  if (n <= 0 || m <= 0) return out;
  const auto inner = log_p.topLeftCorner(n, m);
  std::vector<Eigen::Index> best_b(static_cast<std::size_t>(n)), best_a(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < n; ++i) inner.row(i).maxCoeff(&best_b[std::size_t(i)]);
  for (Eigen::Index j = 0; j < m; ++j) inner.col(j).maxCoeff(&best_a[std::size_t(j)]);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = best_b[std::size_t(i)];
    if (best_a[std::size_t(j)] != i) continue;  // not mutual
    const float p = std::exp(inner(i, j));
    if (p >= float(cfg.min_confidence)) out.push_back({int(i), int(j), p});
  }
  return out;
}

}  // namespace sp

#pragma once
// Optimal transport with a dustbin (paper Sec. 3.3, Eq. 14; normalisation as in SuperGlue):
//   Z = [[S, a 1], [a 1^T, a]]           (n+1) x (m+1), a = the learned dustbin scalar
//   marginals: 1 for every key-point, n (resp. m) for the dustbins, all divided by n + m:
//   log_mu = [-log(n+m) x n, log(m) - log(n+m)],  log_nu = [-log(n+m) x m, log(n) - log(n+m)]
//   u = log_mu - logsumexp_j(Z + v),  v = log_nu - logsumexp_i(Z + u), from u = v = 0
//   log P = Z + u + v + log(n+m)         (rows of P then sum to 1, the dustbin row to m; likewise columns)
//
// Scaling domain (fast path): K = exp(Z - max Z) once, then u = mu / (K v), v = nu / (K^T u): two
// matrix-vector products an iteration instead of (n+1)(m+1) exponentials. It is exact in real arithmetic;
// in float it is safe while max Z - min Z stays below cfg.max_scaling_range (exp underflow), so beyond that,
// or when it produces a non-finite value, the log-domain iteration runs instead (always T iterations).
#include <Eigen/Core>

#include "matcher/matcher_config.hpp"

namespace sp {

struct SinkhornStats {
  bool log_domain = false;  // the fallback ran
  float score_range = 0;    // max Z - min Z
  int iterations = 0;       // run (SinkhornConfig::tolerance may end the scaling iteration before T)
};

class Sinkhorn {
 public:
  explicit Sinkhorn(SinkhornConfig cfg) : cfg_(cfg) {}
  // scores: n x m; log_p: (n+1) x (m+1). Buffers are reused between calls of one instance.
  SinkhornStats solve(const Eigen::MatrixXf& scores, float bin_score, Eigen::MatrixXf& log_p);

 private:
  void build_couplings(const Eigen::MatrixXf& scores, float bin_score);
  bool scaling_domain(Eigen::MatrixXf& log_p, int& iterations);
  void log_domain(Eigen::MatrixXf& log_p);

  SinkhornConfig cfg_;
  Eigen::MatrixXf Z_, K_;
  Eigen::VectorXf log_mu_, log_nu_, u_, v_, tmp_u_, tmp_v_;
  float norm_ = 0;
};

}  // namespace sp

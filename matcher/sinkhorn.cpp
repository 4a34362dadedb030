#include "matcher/sinkhorn.hpp"

#include <cmath>

#include "matcher/kernels.hpp"

namespace sp {

void Sinkhorn::build_couplings(const Eigen::MatrixXf& scores, float bin_score) {
  const Eigen::Index n = scores.rows(), m = scores.cols();
  Z_.resize(n + 1, m + 1);
  Z_.topLeftCorner(n, m) = scores;
  Z_.col(m).setConstant(bin_score);
  Z_.row(n).setConstant(bin_score);
  norm_ = -std::log(float(n + m));
  log_mu_.setConstant(n + 1, norm_);
  log_mu_(n) = std::log(float(m)) + norm_;
  log_nu_.setConstant(m + 1, norm_);
  log_nu_(m) = std::log(float(n)) + norm_;
}

bool Sinkhorn::scaling_domain(Eigen::MatrixXf& log_p, int& iterations) {
  const int rows = int(Z_.rows()), cols = int(Z_.cols());
  const float zmax = Z_.maxCoeff();
  K_ = (Z_.array() - zmax).matrix();
  kernels::exp_inplace(K_.data(), rows * cols);
  const Eigen::VectorXf mu = log_mu_.array().exp(), nu = log_nu_.array().exp();
  u_.resize(rows);
  v_.setOnes(cols);
  tmp_u_.resize(rows);
  tmp_v_.resize(cols);
  const float tolerance = float(cfg_.tolerance);
  for (int t = 0; t < cfg_.iterations; ++t) {
    kernels::matvec(K_.data(), rows, cols, v_.data(), tmp_u_.data());
    // The rows of the current P sum to u (K v): once within the tolerance of mu, P is converged (its
    // columns sum to nu since v's update). The test costs no product: K v is the next update's.
    if (t > 0 && tolerance > 0 &&
        ((u_.cwiseProduct(tmp_u_) - mu).cwiseAbs().array() <= tolerance * mu.array()).all()) {
      break;
    }
    iterations = t + 1;
    u_ = mu.cwiseQuotient(tmp_u_);
    kernels::matvec_transposed(K_.data(), rows, cols, u_.data(), tmp_v_.data());
    v_ = nu.cwiseQuotient(tmp_v_);
  }
  if (!u_.allFinite() || !v_.allFinite() || (u_.array() <= 0).any() || (v_.array() <= 0).any()) return false;
  // log P = (Z - zmax) + log u + log v - norm: the exp(zmax) factors of u cancel (see header).
  const Eigen::VectorXf lu = u_.array().log(), lv = v_.array().log();
  log_p = Z_.array() - zmax - norm_;
  log_p.colwise() += lu;
  log_p.rowwise() += lv.transpose();
  return log_p.allFinite();
}

void Sinkhorn::log_domain(Eigen::MatrixXf& log_p) {
  const Eigen::Index rows = Z_.rows(), cols = Z_.cols();
  u_.setZero(rows);
  v_.setZero(cols);
  Eigen::MatrixXf& t = K_;  // scratch of Z's size
  Eigen::VectorXf mx(rows);
  Eigen::RowVectorXf my(cols);
  for (int it = 0; it < cfg_.iterations; ++it) {
    // u_i = log_mu_i - logsumexp_j (Z_ij + v_j), vectorised exp over the whole matrix
    t = Z_;
    t.rowwise() += v_.transpose();
    mx = t.rowwise().maxCoeff();
    t.colwise() -= mx;
    kernels::exp_inplace(t.data(), int(rows * cols));
    u_ = log_mu_.array() - (mx.array() + t.rowwise().sum().array().log());
    t = Z_;
    t.colwise() += u_;
    my = t.colwise().maxCoeff();
    t.rowwise() -= my;
    kernels::exp_inplace(t.data(), int(rows * cols));
    v_ = log_nu_.array() - (my.transpose().array() + t.colwise().sum().transpose().array().log());
  }
  log_p = Z_.array() - norm_;
  log_p.colwise() += u_;
  log_p.rowwise() += v_.transpose();
}

SinkhornStats Sinkhorn::solve(const Eigen::MatrixXf& scores, float bin_score, Eigen::MatrixXf& log_p) {
  build_couplings(scores, bin_score);
  SinkhornStats stats;
  stats.score_range = Z_.maxCoeff() - Z_.minCoeff();
  const bool scaling_safe = !cfg_.force_log_domain && stats.score_range < float(cfg_.max_scaling_range);
  if (!(scaling_safe && scaling_domain(log_p, stats.iterations))) {
    stats.log_domain = true;
    stats.iterations = cfg_.iterations;
    log_domain(log_p);
  }
  return stats;
}

}  // namespace sp

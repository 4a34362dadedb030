// Sinkhorn (paper Sec. 3.3): marginals, scaling domain = log domain, the overflow fallback, and mutual
// matches from P.
#include <gtest/gtest.h>

#include <random>

#include "matcher/matches.hpp"
#include "matcher/sinkhorn.hpp"

namespace sp {
namespace {

Eigen::MatrixXf random_scores(int n, int m, float spread, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, spread);
  Eigen::MatrixXf s(n, m);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) s(i, j) = g(rng);
  return s;
}

// Rows of P sum to 1 and columns to 1, dustbin row to m and column to n (paper Eq. 14).
void expect_marginals(const Eigen::MatrixXf& log_p, double tol) {
  const Eigen::Index n = log_p.rows() - 1, m = log_p.cols() - 1;
  const Eigen::MatrixXd P = log_p.cast<double>().array().exp();
  const Eigen::VectorXd rows = P.rowwise().sum(), cols = P.colwise().sum().transpose();
  for (Eigen::Index i = 0; i < n; ++i) ASSERT_NEAR(rows(i), 1.0, tol) << "row " << i;
  for (Eigen::Index j = 0; j < m; ++j) ASSERT_NEAR(cols(j), 1.0, tol) << "column " << j;
  EXPECT_NEAR(rows(n), double(m), tol * double(m));
  EXPECT_NEAR(cols(m), double(n), tol * double(n));
}

TEST(MatcherSinkhorn, MarginalsAndLogDomainAgree) {
  const Eigen::MatrixXf s = random_scores(120, 90, 2.f, 1);
  SinkhornConfig cfg;
  Eigen::MatrixXf fast, slow;
  Sinkhorn a(cfg);
  EXPECT_FALSE(a.solve(s, 1.f, fast).log_domain);
  cfg.force_log_domain = true;
  Sinkhorn b(cfg);
  EXPECT_TRUE(b.solve(s, 1.f, slow).log_domain);
  expect_marginals(fast, 1e-3);
  expect_marginals(slow, 1e-3);
  EXPECT_LT((fast.array().exp() - slow.array().exp()).abs().maxCoeff(), 1e-4f);
  EXPECT_LT((fast - slow).cwiseAbs().maxCoeff(), 1e-2f);  // log P where P is not negligible agrees too
}

// The tolerance ends the scaling iteration once the rows meet their marginals: fewer than T iterations, P
// within the tolerance of the marginals and of the fixed-T solution; tolerance 0 runs T (the paper).
TEST(MatcherSinkhorn, TheToleranceEndsTheIterationWhenConverged) {
  const Eigen::MatrixXf s = random_scores(300, 280, 2.f, 3);
  SinkhornConfig cfg;
  ASSERT_DOUBLE_EQ(cfg.tolerance, 1e-4);
  Eigen::MatrixXf early, fixed;
  const SinkhornStats e = Sinkhorn(cfg).solve(s, 1.f, early);
  cfg.tolerance = 0;
  const SinkhornStats f = Sinkhorn(cfg).solve(s, 1.f, fixed);
  EXPECT_EQ(f.iterations, cfg.iterations);
  EXPECT_GT(e.iterations, 1);
  EXPECT_LT(e.iterations, cfg.iterations);
  expect_marginals(early, 2e-4);
  EXPECT_LT((early.array().exp() - fixed.array().exp()).abs().maxCoeff(), 1e-3);
}

TEST(MatcherSinkhorn, WideScoreRangeFallsBackToLogDomain) {
  const Eigen::MatrixXf s = random_scores(60, 70, 12.f, 2);  // range ~ 90: exp(Z - max) would underflow
  Eigen::MatrixXf log_p;
  SinkhornConfig cfg;
  cfg.iterations = 1000;  // peaked scores converge slowly
  Sinkhorn sk(cfg);
  const SinkhornStats st = sk.solve(s, 1.f, log_p);
  EXPECT_TRUE(st.log_domain);
  EXPECT_GT(st.score_range, 80.f);
  ASSERT_TRUE(log_p.allFinite());
  expect_marginals(log_p, 1e-3);
}

TEST(MatcherSinkhorn, PermutedColumnsPermuteP) {
  const Eigen::MatrixXf s = random_scores(50, 40, 2.f, 3);
  std::vector<int> perm(40);
  for (int j = 0; j < 40; ++j) perm[std::size_t(j)] = (j * 7 + 3) % 40;
  Eigen::MatrixXf sp(50, 40);
  for (int j = 0; j < 40; ++j) sp.col(j) = s.col(perm[std::size_t(j)]);
  Eigen::MatrixXf a, b;
  Sinkhorn sk(SinkhornConfig{});
  sk.solve(s, 1.f, a);
  sk.solve(sp, 1.f, b);
  for (int j = 0; j < 40; ++j) EXPECT_LT((b.col(j) - a.col(perm[std::size_t(j)])).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((b.col(40) - a.col(40)).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(MatcherMatches, MutualArgmaxAndThreshold) {
  // A clear diagonal for the first 30 of 40 x 40, the rest noise: the diagonal matches survive.
  Eigen::MatrixXf s = random_scores(40, 40, 0.1f, 4);
  for (int i = 0; i < 30; ++i) s(i, i) = 12.f;
  Eigen::MatrixXf log_p;
  Sinkhorn(SinkhornConfig{}).solve(s, 1.f, log_p);
  MatchingConfig paper;
  paper.min_confidence = 0.6;  // the paper's threshold (the shipped default is lower, matcher_config.hpp)
  const std::vector<Match> m = extract_matches(log_p, paper);
  ASSERT_EQ(m.size(), 30u);
  for (const Match& x : m) {
    EXPECT_EQ(x.a, x.b);
    EXPECT_GE(x.confidence, 0.6f);
  }
  MatchingConfig strict;
  strict.min_confidence = 1.0;
  EXPECT_TRUE(extract_matches(log_p, strict).empty());
}

}  // namespace
}  // namespace sp

// Pose from matches: weighted Kabsch on exact correspondences, the robust step with 50 % outliers, and
// the refusals (too few matches, degenerate geometry).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "matcher/rigid_fit.hpp"

namespace sp {
namespace {

Eigen::Matrix4d known_transform() {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())).matrix();
  T.topRightCorner<3, 1>() << 2.0, -1.5, 0.2;
  return T;
}

Eigen::Matrix3Xd random_points(int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-30, 30);
  Eigen::Matrix3Xd p(3, k);
  for (int i = 0; i < k; ++i) p.col(i) << u(rng), u(rng), u(rng) / 10;
  return p;
}

Eigen::Matrix3Xd apply(const Eigen::Matrix4d& T, const Eigen::Matrix3Xd& b) {
  return (T.topLeftCorner<3, 3>() * b).colwise() + T.topRightCorner<3, 1>();
}

TEST(MatcherPose, KabschRecoversExactTransform) {
  const Eigen::Matrix4d T = known_transform();
  const Eigen::Matrix3Xd b = random_points(50, 1), a = apply(T, b);
  Eigen::Matrix4d est;
  ASSERT_TRUE(weighted_kabsch(a, b, Eigen::VectorXd::Ones(50), est));
  EXPECT_LT((est - T).cwiseAbs().maxCoeff(), 1e-6);
  // Weights: a gross outlier of weight 0 changes nothing.
  Eigen::Matrix3Xd a2 = a;
  a2.col(0) += Eigen::Vector3d(50, 0, 0);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(50);
  w(0) = 0;
  ASSERT_TRUE(weighted_kabsch(a2, b, w, est));
  EXPECT_LT((est - T).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(MatcherPose, RobustStepWithHalfOutliers) {
  const Eigen::Matrix4d T = known_transform();
  const int K = 100;
  const Eigen::Matrix3Xd b = random_points(K, 2);
  Eigen::Matrix3Xd a = apply(T, b);
  const Eigen::Matrix3Xd junk = random_points(K / 2, 3);
  for (int k = 0; k < K / 2; ++k) a.col(2 * k) = junk.col(k);  // every other match wrong
  const RobustPose r = robust_pose(a, b, Eigen::VectorXd::Ones(K), PoseConfig{});
  ASSERT_EQ(r.status, PoseStatus::ok) << to_string(r.status);
  EXPECT_EQ(r.inliers, K / 2);
  EXPECT_LT((r.T_a_b.matrix() - T).cwiseAbs().maxCoeff(), 1e-6);
  for (int k = 0; k < K; ++k) EXPECT_EQ(r.inlier[std::size_t(k)], k % 2 == 1);
}

TEST(MatcherPose, RefusesThinEvidence) {
  const Eigen::Matrix4d T = known_transform();
  PoseConfig cfg;
  // Too few matches.
  const Eigen::Matrix3Xd b5 = random_points(5, 4);
  EXPECT_EQ(robust_pose(apply(T, b5), b5, Eigen::VectorXd::Ones(5), cfg).status, PoseStatus::too_few_matches);
  // Pure noise: no consensus.
  const Eigen::Matrix3Xd bn = random_points(60, 5), an = random_points(60, 6);
  const RobustPose noise = robust_pose(an, bn, Eigen::VectorXd::Ones(60), cfg);
  EXPECT_EQ(noise.status, PoseStatus::too_few_inliers);
  EXPECT_TRUE(noise.T_a_b.matrix().isIdentity());
  // All inliers on one line: rotation about it unobservable.
  Eigen::Matrix3Xd line(3, 20);
  for (int k = 0; k < 20; ++k) line.col(k) << double(k), 0.5 * k, 0.0;
  line.row(1).array() += 0.05 * Eigen::RowVectorXd::LinSpaced(20, 0, 1).array().square();
  EXPECT_EQ(robust_pose(apply(T, line), line, Eigen::VectorXd::Ones(20), cfg).status, PoseStatus::degenerate);
}

}  // namespace
}  // namespace sp

// The compatibility-graph pose (matcher/consensus.hpp): candidates from log P, the pose among 90 % wrong
// candidates (where RANSAC over three-point samples rarely draws a clean one), the refusals, and the
// decoy that motivated the overlap check: a rigid cluster that agrees with "no motion" (walls parallel to
// the drive on kitti_raw 81), with more candidate votes than the truth but little overlap.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "common/error.hpp"
#include "matcher/consensus.hpp"
#include "matcher/stickypillars.hpp"

namespace sp {
namespace {

Eigen::Matrix4d motion() {  // T_a_b: B's points into A's frame; 12 m ahead, turning 8 deg
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(0.14, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())).matrix();
  T.topRightCorner<3, 1>() << 12.0, 0.8, 0.1;
  return T;
}

// Structure-like key-points: spread over 40 m in x-y, 0-3 m in z.
Eigen::Matrix3Xf scene(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> xy(-40, 40), z(-1, 2);
  Eigen::Matrix3Xf p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) << xy(rng), xy(rng), z(rng);
  return p;
}

// B's view of A's key-points (b = T^-1 a) with noise of `sigma` m.
Eigen::Matrix3Xf seen_from_b(const Eigen::Matrix3Xf& a, const Eigen::Matrix4d& T, float sigma, std::mt19937& rng) {
  std::normal_distribution<float> noise(0, sigma);
  const Eigen::Matrix4f inv = T.inverse().cast<float>();
  Eigen::Matrix3Xf b = (inv.topLeftCorner<3, 3>() * a).colwise() + inv.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] += noise(rng);
  return b;
}

// n scene key-points seen from A (a) and, with 3 cm noise, from B after motion() (b).
struct ScenePair {
  Eigen::Matrix3Xf a, b;
};
ScenePair scene_pair(int n, std::mt19937& rng) {
  ScenePair p;
  p.a = scene(n, rng);
  p.b = seen_from_b(p.a, motion(), 0.03f, rng);
  return p;
}

double rotation_error_deg(const Eigen::Matrix4d& est, const Eigen::Matrix4d& truth) {
  const Eigen::AngleAxisd d(Eigen::Matrix3d(est.topLeftCorner<3, 3>().transpose() * truth.topLeftCorner<3, 3>()));
  return d.angle() * 180.0 / M_PI;
}

double translation_error(const Eigen::Matrix4d& est, const Eigen::Matrix4d& truth) {
  return (est.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm();
}

// RANSAC over the mutual matches alone (robust_pose), as ransac_then_consensus starts.
RobustPose robust_pose_of_matches(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, const std::vector<Match>& m,
                                  const PoseConfig& cfg) {
  Eigen::Matrix3Xd pa(3, long(m.size())), pb(3, long(m.size()));
  Eigen::VectorXd w(long(m.size()));
  for (std::size_t k = 0; k < m.size(); ++k)
    pa.col(long(k)) = a.col(m[k].a).cast<double>(), pb.col(long(k)) = b.col(m[k].b).cast<double>(), w(long(k)) = m[k].confidence;
  return robust_pose(pa, pb, w, cfg);
}

TEST(MatcherConsensus, CandidatesAreEachKeypointsBestPartnersFromBothSides) {
  // 3 x 4 inner block; dustbins last.
  Eigen::MatrixXf log_p = Eigen::MatrixXf::Constant(4, 5, -10.f);
  log_p.row(0).head(4) << -0.1f, -2.f, -3.f, -4.f;  // A0: best B0, then B1
  log_p.row(1).head(4) << -5.f, -0.2f, -1.f, -6.f;  // A1: best B1, then B2
  log_p.row(2).head(4) << -7.f, -8.f, -9.f, -0.3f;  // A2: best B3, then B0
  const std::vector<Match> one = candidate_matches(log_p, 1);
  std::set<std::pair<int, int>> got;
  for (const Match& m : one) got.insert({m.a, m.b});
  // Rows give (0,0) (1,1) (2,3); columns add B2's best, A1.
  const std::set<std::pair<int, int>> want{{0, 0}, {1, 1}, {1, 2}, {2, 3}};
  EXPECT_EQ(got, want);
  for (const Match& m : one)
    if (m.a == 0 && m.b == 0) {
      EXPECT_NEAR(m.confidence, std::exp(-0.1f), 1e-6);
    }
  // Two a side: every row's two best and every column's two best, no duplicates.
  const std::vector<Match> two = candidate_matches(log_p, 2);
  std::set<std::pair<int, int>> got2;
  for (const Match& m : two) got2.insert({m.a, m.b});
  EXPECT_EQ(got2.size(), two.size());
  EXPECT_TRUE(got2.count({0, 1}) && got2.count({1, 2}) && got2.count({2, 0}));
  EXPECT_TRUE(candidate_matches(Eigen::MatrixXf::Zero(1, 1), 3).empty());
}

TEST(MatcherConsensus, FindsThePoseAmongNinetyPercentWrongCandidates) {
  std::mt19937 rng(4);
  const Eigen::Matrix4d T = motion();
  const int n = 300;
  const auto [a, b] = scene_pair(n, rng);
  // 60 key-points with their right partner among nine wrong ones; the other 240 with ten wrong ones.
  std::uniform_int_distribution<int> any(0, n - 1);
  std::vector<Match> candidates;
  for (int i = 0; i < n; ++i) {
    if (i % 5 == 0) candidates.push_back({i, i, 0.3f});
    for (int k = 0; k < (i % 5 == 0 ? 9 : 10); ++k) {
      const int j = any(rng);
      if (j != i) candidates.push_back({i, j, 0.3f});
    }
  }
  const RobustPose p = consensus_pose(a, b, candidates, PoseConfig{});
  ASSERT_EQ(p.status, PoseStatus::ok) << to_string(p.status);
  EXPECT_LT(translation_error(p.T_a_b.matrix(), T), 0.05);
  EXPECT_LT(rotation_error_deg(p.T_a_b.matrix(), T), 0.1);
  EXPECT_GE(p.inliers, 60);   // every key-point with its right partner,
  EXPECT_LT(p.inliers, 75);   // and few others by chance
  EXPECT_GT(p.overlap, 0.95);  // B's key-points are all A's
}

TEST(MatcherConsensus, BeyondMaxCandidatesTheMostConfidentAreKept) {
  std::mt19937 rng(7);
  const Eigen::Matrix4d T = motion();
  const int n = 300;
  const auto [a, b] = scene_pair(n, rng);
  std::uniform_int_distribution<int> any(0, n - 1);
  std::vector<Match> candidates;  // 300 x 10 wrong ones at P = 0.1, then 100 right ones at P = 0.9
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 10; ++k) candidates.push_back({i, any(rng), 0.1f});
  for (int i = 0; i < 100; ++i) candidates.push_back({i, i, 0.9f});
  PoseConfig cfg;
  cfg.consensus.max_candidates = 100;
  const RobustPose p = consensus_pose(a, b, candidates, cfg);
  ASSERT_EQ(p.status, PoseStatus::ok) << to_string(p.status);
  EXPECT_EQ(p.inlier.size(), 100u);  // one flag a kept candidate
  EXPECT_EQ(p.inliers, 100);
  EXPECT_LT(translation_error(p.T_a_b.matrix(), T), 0.05);
}

TEST(MatcherConsensus, RefusesWhenNothingAgrees) {
  std::mt19937 rng(5);
  const int n = 300;
  const Eigen::Matrix3Xf a = scene(n, rng), b = scene(n, rng);  // two unrelated scenes
  std::uniform_int_distribution<int> any(0, n - 1);
  std::vector<Match> candidates;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k) candidates.push_back({i, any(rng), 0.3f});
  const RobustPose p = consensus_pose(a, b, candidates, PoseConfig{});
  EXPECT_NE(p.status, PoseStatus::ok);
  EXPECT_TRUE(p.status == PoseStatus::too_few_inliers || p.status == PoseStatus::too_little_overlap)
      << to_string(p.status);
  // Fewer candidates than pose.min_matches: no attempt.
  EXPECT_EQ(consensus_pose(a, b, {{0, 0, 1.f}, {1, 1, 1.f}}, PoseConfig{}).status, PoseStatus::too_few_matches);
}

TEST(MatcherConsensus, ARigidDecoyWithMoreVotesButLittleOverlapLoses) {
  std::mt19937 rng(6);
  const Eigen::Matrix4d T = motion();
  const int n = 300, decoys = 40;
  // A's scene seen from B, plus 40 key-points that move with the sensor (the same coordinates in both
  // scans, as mean-shift modes at the foot of the perpendicular to a wall parallel to the drive).
  Eigen::Matrix3Xf a(3, n + decoys), b(3, n + decoys);
  const Eigen::Matrix3Xf world = scene(n, rng);
  a.leftCols(n) = world;
  b.leftCols(n) = seen_from_b(world, T, 0.03f, rng);
  std::uniform_real_distribution<float> along(-20, 20);
  for (int k = 0; k < decoys; ++k) {
    const Eigen::Vector3f wall(along(rng), k % 2 ? 7.f : -4.f, 0.f);
    a.col(n + k) = wall, b.col(n + k) = wall + Eigen::Vector3f(0.02f, -0.02f, 0.f);
  }
  // The network found the right partner of only 25 scene key-points, but matched every decoy to itself.
  std::uniform_int_distribution<int> any(0, n + decoys - 1);
  std::vector<Match> candidates;
  for (int i = 0; i < n + decoys; ++i) {
    if (i < 25 || i >= n) candidates.push_back({i, i, 0.3f});
    for (int k = 0; k < 5; ++k) candidates.push_back({i, any(rng), 0.1f});
  }
  const RobustPose p = consensus_pose(a, b, candidates, PoseConfig{});
  ASSERT_EQ(p.status, PoseStatus::ok) << to_string(p.status);
  EXPECT_LT(translation_error(p.T_a_b.matrix(), T), 0.05);
  EXPECT_GT(p.overlap, 0.8);

  // Without the scene's right candidates the decoy is all there is: refused for its overlap
  // (40 of 340 of B's key-points), not returned as "no motion".
  std::vector<Match> decoy_only;
  for (const Match& m : candidates)
    if (!(m.a == m.b && m.a < 25)) decoy_only.push_back(m);
  const RobustPose q = consensus_pose(a, b, decoy_only, PoseConfig{});
  EXPECT_EQ(q.status, PoseStatus::too_little_overlap) << to_string(q.status);
  EXPECT_LT(q.overlap, 0.25);
}

// A highway: guard-rail posts every 2 m along both sides of the road. With nothing else the pose is right
// (2.4 m ahead) but a 2 m shift along the road lays as many posts: refused as ambiguous, not returned. With
// 40 trees beside the road the shifted pose lays only the posts, and the pose stands.
TEST(MatcherConsensus, APoseThatAShiftAlongTheRoadLaysAsWellIsAmbiguous) {
  std::mt19937 rng(5);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = 2.4;
  auto run = [&](int trees, const PoseConfig& cfg) {
    std::vector<Eigen::Vector3f> world;
    for (int k = -20; k <= 20; ++k)
      for (float side : {-8.f, 4.f}) world.emplace_back(2.f * float(k), side, 0.5f);
    const Eigen::Matrix3Xf extra = scene(trees, rng);
    for (int i = 0; i < trees; ++i) world.push_back(extra.col(i));
    Eigen::Matrix3Xf a(3, long(world.size()));
    for (std::size_t i = 0; i < world.size(); ++i) a.col(long(i)) = world[i];
    const Eigen::Matrix3Xf b = seen_from_b(a, T, 0.02f, rng);
    std::uniform_int_distribution<int> any(0, int(world.size()) - 1);
    std::vector<Match> candidates;
    for (int i = 0; i < int(world.size()); ++i) {
      candidates.push_back({i, i, 0.5f});
      for (int k = 0; k < 2; ++k) candidates.push_back({i, any(rng), 0.1f});
    }
    return consensus_pose(a, b, candidates, cfg);
  };
  const RobustPose posts = run(0, PoseConfig{});
  EXPECT_EQ(posts.status, PoseStatus::ambiguous) << to_string(posts.status);
  EXPECT_GT(posts.overlap, 0.9);  // the pose itself lays them all
  const RobustPose with_trees = run(40, PoseConfig{});
  ASSERT_EQ(with_trees.status, PoseStatus::ok) << to_string(with_trees.status);
  EXPECT_LT(translation_error(with_trees.T_a_b.matrix(), T), 0.05);
  PoseConfig off;  // without the test the posts alone give a pose
  off.consensus.ambiguity_ratio = 0;
  const RobustPose unchecked = run(0, off);
  ASSERT_EQ(unchecked.status, PoseStatus::ok) << to_string(unchecked.status);
  EXPECT_LT(translation_error(unchecked.T_a_b.matrix(), T), 0.05);
}

// ransac_then_consensus (the default): RANSAC over the network's mutual matches, refitted on the candidates.
// Guard-rail posts every 2 m, every mutual match right, B 2.4 m ahead: the consensus' overlap cannot tell
// the pose from a shift by a post period (ambiguous), while RANSAC's pose, found by the matches, stands.
// With too few inliers for ransac_accept_inliers, or an overlap below consensus.seed_overlap, the consensus
// decides, as with estimator consensus.
TEST(MatcherConsensus, RansacsPoseIsRefittedOnTheCandidatesAndNotTestedForAmbiguity) {
  std::mt19937 rng(7);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = 2.4;
  std::vector<Eigen::Vector3f> world;
  for (int k = -20; k <= 20; ++k)
    for (float side : {-8.f, 4.f}) world.emplace_back(2.f * float(k), side, 0.5f);
  const int n = int(world.size());
  Eigen::Matrix3Xf a(3, n);
  for (int i = 0; i < n; ++i) a.col(i) = world[std::size_t(i)];
  const Eigen::Matrix3Xf b = seen_from_b(a, T, 0.02f, rng);
  Eigen::MatrixXf log_p = Eigen::MatrixXf::Constant(n + 1, n + 1, std::log(1e-4f));
  std::uniform_int_distribution<int> any(0, n - 1);
  std::vector<Match> matches;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) log_p(i, any(rng)) = std::log(0.1f);
    log_p(i, i) = std::log(0.6f);
    matches.push_back({i, i, 0.6f});
  }
  PoseConfig cfg;
  ASSERT_EQ(cfg.estimator, "ransac_then_consensus");
  const RobustPose polished = pose_from_assignment(a, b, log_p, matches, cfg);
  ASSERT_EQ(polished.status, PoseStatus::ok) << to_string(polished.status);
  EXPECT_LT(translation_error(polished.T_a_b.matrix(), T), 0.02);
  EXPECT_GE(polished.inliers, n - 2);
  EXPECT_EQ(std::count(polished.inlier.begin(), polished.inlier.end(), true), n);  // the mutual matches, flagged
  PoseConfig unpolished = cfg;
  unpolished.ransac_polish = false;
  const RobustPose raw = pose_from_assignment(a, b, log_p, matches, unpolished);
  ASSERT_EQ(raw.status, PoseStatus::ok);
  EXPECT_LT(translation_error(raw.T_a_b.matrix(), T), 0.02);
  // A weak pose (an overlap below consensus.seed_overlap) goes to the consensus and its ambiguity test.
  PoseConfig weak = cfg, strong = cfg;
  weak.consensus.seed_overlap = polished.overlap + 0.01;
  strong.consensus.seed_overlap = polished.overlap - 0.01;
  EXPECT_EQ(pose_from_assignment(a, b, log_p, matches, strong).status, PoseStatus::ok);
  PoseConfig few = cfg, consensus = cfg;
  few.ransac_accept_inliers = n + 1;
  consensus.estimator = "consensus";
  for (const PoseConfig& c : {few, consensus, weak}) {
    const RobustPose p = pose_from_assignment(a, b, log_p, matches, c);
    EXPECT_EQ(p.status, PoseStatus::ambiguous) << to_string(p.status);
  }
  // A pose given to refit is refitted (0.2 m and 0.5 deg off -> 2 cm, 0.1 deg) and still checked: one 20 m off
  // overlays nothing and is refused.
  const std::vector<Match> candidates = candidate_matches(log_p, cfg.consensus.candidates);
  Eigen::Matrix4d rough = T;
  rough.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
  rough(0, 3) += 0.2;
  const RobustPose refit = consensus_pose(a, b, candidates, cfg, &rough);
  ASSERT_EQ(refit.status, PoseStatus::ok) << to_string(refit.status);
  EXPECT_LT(translation_error(refit.T_a_b.matrix(), T), 0.02);
  EXPECT_LT(rotation_error_deg(refit.T_a_b.matrix(), T), 0.1);  // 2 cm noise on one plane of posts
  Eigen::Matrix4d far = T;
  far(1, 3) += 20;
  EXPECT_NE(consensus_pose(a, b, candidates, cfg, &far).status, PoseStatus::ok);
}

// RANSAC's pose below consensus.stop_overlap is compared with the consensus': guard-rail posts every 2 m
// and 100 trees, B 2 m ahead (one post period). The network's mutual matches pair every post with the one
// a period ahead (zero motion, as the rails sit still in the sensor frame) and the trees at random, so
// RANSAC finds zero motion, overlaying the posts only; the right partners are every key-point's second
// candidate, and the consensus finds the truth, overlaying all. The truth wins, refitted or not.
TEST(MatcherConsensus, RansacsWeakPoseLosesToAConsensusPoseThatOverlaysMore) {
  std::mt19937 rng(9);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = 2.0;
  std::vector<Eigen::Vector3f> world;
  std::vector<int> ahead;  // the post one period further along x (zero motion's partner), -1 for the first
  for (int k = -20; k <= 20; ++k)
    for (float side : {-8.f, 4.f}) {
      ahead.push_back(k == -20 ? -1 : int(world.size()) - 2);
      world.emplace_back(2.f * float(k), side, 0.5f);
    }
  const int posts = int(world.size());
  const Eigen::Matrix3Xf trees = scene(100, rng);
  for (int i = 0; i < trees.cols(); ++i) world.push_back(trees.col(i));
  const int n = int(world.size());
  Eigen::Matrix3Xf a(3, n);
  for (int i = 0; i < n; ++i) a.col(i) = world[std::size_t(i)];
  const Eigen::Matrix3Xf b = seen_from_b(a, T, 0.02f, rng);
  Eigen::MatrixXf log_p = Eigen::MatrixXf::Constant(n + 1, n + 1, std::log(1e-4f));
  std::uniform_int_distribution<int> any_tree(posts, n - 1);
  std::vector<Match> matches;
  for (int j = 0; j < n; ++j) {
    const int wrong = j < posts ? ahead[std::size_t(j)] : any_tree(rng);
    if (wrong < 0 || wrong == j) continue;
    log_p(wrong, j) = std::log(0.6f);
    log_p(j, j) = std::log(0.3f);  // the right partner, second
    matches.push_back({wrong, j, 0.6f});
  }
  PoseConfig cfg;
  const RobustPose pose = pose_from_assignment(a, b, log_p, matches, cfg);
  ASSERT_EQ(pose.status, PoseStatus::ok) << to_string(pose.status);
  EXPECT_LT(translation_error(pose.T_a_b.matrix(), T), 0.05);
  EXPECT_GT(pose.overlap, 0.9);
  // RANSAC's own pose: zero motion, overlaying the posts (82 of 182 key-points).
  const RobustPose ransac = robust_pose_of_matches(a, b, matches, cfg);
  ASSERT_EQ(ransac.status, PoseStatus::ok);
  EXPECT_GT(translation_error(ransac.T_a_b.matrix(), T), 1.9);
  PoseConfig unrefitted = cfg, confident = cfg;
  unrefitted.ransac_polish = false;
  const RobustPose raw = pose_from_assignment(a, b, log_p, matches, unrefitted);
  ASSERT_EQ(raw.status, PoseStatus::ok);
  EXPECT_LT(translation_error(raw.T_a_b.matrix(), T), 0.05);
  confident.consensus.stop_overlap = 0.3;  // RANSAC's 0.45 then stands alone
  EXPECT_GT(translation_error(pose_from_assignment(a, b, log_p, matches, confident).T_a_b.matrix(), T), 1.9);
}

// The last refits on the candidates within final_inlier_distance: every post of a road has a second candidate
// 0.4 m along the road, ahead on the left and behind on the right (neighbours on one rail, as the network
// finds them), inside the 0.5 m inlier distance. They turn the pose about z; without them the fit is exact.
TEST(MatcherConsensus, TheFinalRefitsLeaveOutTheCandidatesOnANeighbour) {
  std::mt19937 rng(3);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
  T(0, 3) = 6.0;
  const int n = 60;
  Eigen::Matrix3Xf a(3, n), neighbour(3, n);
  for (int i = 0; i < n; ++i) {
    const float side = i % 2 ? 5.f : -5.f;
    a.col(i) = Eigen::Vector3f(2.f * float(i / 2) - 30.f, side, 0.5f);
    neighbour.col(i) = a.col(i) + Eigen::Vector3f(side > 0 ? 0.4f : -0.4f, 0.f, 0.f);
  }
  Eigen::Matrix3Xf b(3, 2 * n);
  b << seen_from_b(a, T, 0.01f, rng), seen_from_b(neighbour, T, 0.01f, rng);
  std::vector<Match> candidates;
  for (int i = 0; i < n; ++i) candidates.push_back({i, i, 0.5f}), candidates.push_back({i, n + i, 0.5f});
  PoseConfig cfg;
  cfg.consensus.ambiguity_ratio = 0;
  ASSERT_EQ(cfg.final_inlier_distance, 0.3);
  PoseConfig without = cfg;
  without.final_inlier_distance = 0;
  const RobustPose tight = consensus_pose(a, b, candidates, cfg), loose = consensus_pose(a, b, candidates, without);
  ASSERT_EQ(tight.status, PoseStatus::ok) << to_string(tight.status);
  ASSERT_EQ(loose.status, PoseStatus::ok) << to_string(loose.status);
  const double e_tight = rotation_error_deg(tight.T_a_b.matrix(), T), e_loose = rotation_error_deg(loose.T_a_b.matrix(), T);
  std::printf("yaw error with the final refits %.3f deg, without %.3f deg\n", e_tight, e_loose);
  EXPECT_GT(e_loose, 0.1);  // 0.18
  EXPECT_LT(e_tight, 0.05);
  EXPECT_LT(translation_error(tight.T_a_b.matrix(), T), 0.02);
  EXPECT_EQ(tight.inliers, loose.inliers);  // the checks see the same support
}

// An unknown estimator, or ground surface of the ground step, is an error naming the key and the value.
TEST(MatcherConsensus, AnUnknownEstimatorOrGroundSurfaceIsNamedInTheError) {
  MatcherConfig estimator, surface;
  estimator.pose.estimator = "lmeds";
  surface.pose.ground.surface = "median";
  for (const auto& [cfg, named] : {std::pair{estimator, "pose.estimator: 'lmeds'"},
                                   std::pair{surface, "pose.ground.surface: 'median'"}}) {
    try {
      StickyPillarsMatcher m(cfg, StickyPillarsNet(random_model(ModelDims{}, 1)));
      ADD_FAILURE() << "no error for " << named;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sp

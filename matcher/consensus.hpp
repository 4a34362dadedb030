#pragma once
// Beyond the paper: the pose from a compatibility graph over each key-point's few best candidates, instead
// of RANSAC over the mutual matches alone.
//
// Why: pairs far apart (10-16 m) keep few mutual matches, and few of those are right, so RANSAC refuses.
// Yet the right partner is often among a key-point's best three in log P. Measured on an unseen simulated
// world at 12-16 m: 2-30 right among the mutual argmax, 14-155 right among the top three.
//
// Rigid motion keeps distances: a_i - a_j and b_i - b_j have the same length for two right
// correspondences. That holds for any pair of right correspondences, whatever their share, so the right
// ones form a dense clique among thousands of candidates; wrong ones agree only by chance. Spatial
// compatibility is the test of TEASER / SC^2-PCR.
//
// Steps:
//   1. Candidates: every key-point's k best partners, from both sides.
//   2. Compatibility: pairwise, as bit rows.
//   3. Greedy cliques grown from the best-connected candidates, each by second-order support.
//   4. One hypothesis a clique, fitted, and verified by the share of all key-points it overlays.
//   5. The best hypothesis is refitted, weighted by the network's confidence, on all its inliers.
#include <Eigen/Core>
#include <vector>

#include "matcher/matcher_config.hpp"
#include "matcher/matches.hpp"
#include "matcher/rigid_fit.hpp"

namespace sp {

// Each key-point's `per_keypoint` best partners in the inner block of log P ((n+1) x (m+1), dustbins
// last), for the rows (A) and the columns (B). Deduplicated and ordered by (a, b); confidence = P.
std::vector<Match> candidate_matches(const Eigen::MatrixXf& log_p, int per_keypoint);

// The share of kp_b's key-points that T_a_b lays within `distance` of one of kp_a's: the consensus'
// verification of a hypothesis (ConsensusConfig::overlap_distance).
double keypoint_overlap(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b, const Eigen::Matrix4d& T_a_b,
                        double distance);

// The pose from candidate correspondences (candidate_matches) between the key-points kp_a, kp_b (3 x n,
// 3 x m). Two candidates that share a key-point are never in one clique. Each clique's hypothesis is kept
// when its candidates give it at least pose.min_inliers votes, and the hypothesis under which most of B's
// key-points land on one of A's (consensus.overlap_distance) wins. RobustPose::inliers counts the
// key-points of A that support the pose (one with several supporting candidates counts once);
// RobustPose::inlier flags the candidates.
// Beyond consensus.max_candidates only the most confident candidates are used.
RobustPose consensus_pose(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                          std::vector<Match> candidates, const PoseConfig& cfg,
                          const Eigen::Matrix4d* polish = nullptr);
// With `polish` (a pose found elsewhere: RANSAC's over the mutual matches) no cliques are grown: that pose
// is refitted on the candidates as the consensus' own winner is, and checked as it is, except for the
// along-road ambiguity (the mutual matches that found it carry the network's evidence along the road).

}  // namespace sp

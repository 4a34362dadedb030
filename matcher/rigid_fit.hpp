#pragma once
// Pose from matched key-points: weighted SVD (Kabsch; the paper's last step), then beyond the paper a
// RANSAC over the matches with weighted refits on the inliers, which reports its inliers and refuses to
// return a pose when the evidence is too thin.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/pose.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

// The rigid T (4x4) minimising sum_k w_k |a_k - (R b_k + t)|^2 (a, b: 3 x K). Needs >= 3 points of
// positive weight; returns false when the points are (nearly) collinear.
bool weighted_kabsch(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                     Eigen::Matrix4d& T_a_b);

// too_little_overlap: the consensus pose lays too few of B's key-points on A's (ConsensusConfig::min_overlap).
// ground_disagrees: the two scans' ground, laid on each other through the pose, needs a correction beyond
// pose.ground's bounds (GroundAlignConfig::refuse_disagreement): the pose is not the scans' motion.
// ambiguous: the consensus pose shifted along A's x (the road) by metres lays almost as many key-points
// (ConsensusConfig::ambiguity_ratio): the scans do not fix the motion along the road.
enum class PoseStatus { ok, too_few_keypoints, too_few_matches, too_few_inliers, degenerate, too_little_overlap,
                        ground_disagrees, ambiguous };
std::string to_string(PoseStatus s);

struct RobustPose {
  PoseStatus status = PoseStatus::too_few_matches;
  Pose T_a_b = Pose::Identity();  // valid only when status == ok
  std::vector<bool> inlier;       // a flag a correspondence
  int inliers = 0;
  double rmse = 0;  // of the inliers after the last refit, m
  double overlap = -1;  // pose.estimator consensus: share of B's key-points within overlap_distance of one
                        // of A's under the pose (matcher/consensus.hpp); -1 when not measured
};

// The columns (and weights) of a, b, w whose flag is set: sa, sb, sw.
void select_flagged(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                    const std::vector<bool>& flags, Eigen::Matrix3Xd& sa, Eigen::Matrix3Xd& sb, Eigen::VectorXd& sw);

// Inliers along a line (a wall edge, one pole row) leave the rotation about it unconstrained: true when
// the points' second singular value of spread (RMS, m) is below min_spread.
bool along_a_line(const Eigen::Matrix3Xd& points, double min_spread);

// The last step of a robust estimator: `out` gets T and status ok, or status degenerate when its inlier
// points lie along a line.
void accept_unless_along_a_line(RobustPose& out, const Eigen::Matrix3Xd& inlier_points, const Eigen::Matrix4d& T,
                                double min_spread);

// a_k <-> b_k with confidences w_k (all 3 x K, K).
RobustPose robust_pose(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                       const PoseConfig& cfg);

}  // namespace sp

#pragma once
// StickyPillars end to end: key-points and pillars of both scans, the network, Sinkhorn, mutual matches,
// and the robust pose T_a_b (maps B's points into A's frame), with per-stage timings.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "matcher/ground.hpp"
#include "matcher/keypoints.hpp"
#include "matcher/matcher_config.hpp"
#include "matcher/matches.hpp"
#include "matcher/model.hpp"
#include "matcher/rigid_fit.hpp"
#include "matcher/sinkhorn.hpp"

namespace sp {

struct ScanFeatures {
  Keypoints keypoints;
  Eigen::MatrixXf pillars;  // D x n (matcher/pillars.hpp)
  // The network's initial node states (StickyPillarsMatcher::encode; D' x n), empty until encoded: a scan
  // encoded once serves as the target of one pair and the source of the next.
  Eigen::MatrixXf encoded;
  GroundHeights ground;  // for the pose's ground step (pose.ground); empty when it is off
  double keypoints_ms = 0, pillars_ms = 0;
};

struct MatchTimings {  // milliseconds; key-points and pillars summed over both scans
  double keypoints = 0, pillars = 0, network = 0, sinkhorn = 0, matching = 0, pose = 0, total = 0;
};

struct MatchResult {
  Keypoints keypoints_a, keypoints_b;
  std::vector<Match> matches;  // mutual, confidence >= matching.min_confidence
  PoseStatus status = PoseStatus::too_few_keypoints;
  Pose T_a_b = Pose::Identity();  // valid only when status == ok
  std::vector<bool> inlier;  // one flag a match: it agrees with the pose (within pose.inlier_distance)
  // Correspondences supporting the pose: RANSAC's inlier matches, or with pose.estimator consensus the
  // key-points of A whose candidates agree with it (so it may exceed matches.size()).
  int inliers = 0;
  double inlier_rmse = 0;
  double overlap = -1;  // RobustPose::overlap
  // The ground step (pose.ground): whether it set the pose's roll, pitch and z, on how many ground cells, and
  // by how much it turned the key-points' pose.
  bool ground_applied = false;
  int ground_cells = 0;
  double ground_correction_deg = 0;
  bool sinkhorn_log_domain = false;
  MatchTimings timings;
  bool ok() const { return status == PoseStatus::ok; }
};

class StickyPillarsMatcher {
 public:
  // Throws sp::Error when the weight file is missing or does not fit (matcher/model.hpp).
  StickyPillarsMatcher(MatcherConfig cfg, const std::string& weights_path);
  StickyPillarsMatcher(MatcherConfig cfg, StickyPillarsNet net);

  const MatcherConfig& config() const { return cfg_; }
  const StickyPillarsNet& network() const { return net_; }

  ScanFeatures describe(const PointCloud& scan) const;
  ScanFeatures describe(const PointCloud& scan, const RingSplit& rings) const;  // the scan's rings split already
  // Not reentrant (buffers are reused): one instance a thread.
  MatchResult match(const PointCloud& scan_a, const PointCloud& scan_b);
  // With both scans encoded (encode()) the network starts from their states; the same result.
  MatchResult match(const ScanFeatures& a, const ScanFeatures& b);
  // Fills f.encoded when empty (a scan with fewer key-points than a match needs is left as it is).
  void encode(ScanFeatures& f) const;
  // The pose near `guess` (T_a_b) from the candidates of the pair matched last (match(a, b) just before,
  // with the same a and b): refitted from the guess as RANSAC's pose is (consensus_pose's polish), checked
  // likewise, then the ground step. Beyond the paper: where the scans fix the motion along the road only up
  // to the guard rails' period (status ambiguous), a motion prior picks the branch and the key-points place
  // it (StickyPillarsFrontEnd). sp::Error when a and b are not the pair matched last.
  MatchResult refine_near(const ScanFeatures& a, const ScanFeatures& b, const Pose& guess) const;

 private:
  // r gets the pose, then its ground step (pose.ground): roll, pitch and z from the scans' ground heights.
  void take_pose(const RobustPose& pose, const ScanFeatures& a, const ScanFeatures& b, MatchResult& r) const;

  MatcherConfig cfg_;
  StickyPillarsNet net_;
  Sinkhorn sinkhorn_;
  Eigen::MatrixXf scores_, log_p_;
  Eigen::Matrix3Xf log_p_a_, log_p_b_;  // the key-points log_p_ is of (refine_near's check)
};

// The pose of a pair from its assignment, by cfg.estimator: RANSAC over `matches` (the mutual ones), the
// consensus over log P's candidates (matcher/consensus.hpp), or RANSAC and the consensus where it refuses.
// With the consensus, RobustPose::inlier flags `matches` by their agreement with the pose.
RobustPose pose_from_assignment(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                                const Eigen::MatrixXf& log_p, const std::vector<Match>& matches,
                                const PoseConfig& cfg);
// sp::Error naming the value when pose.estimator is none of the three.
void validate_pose_config(const PoseConfig& cfg);

// $SP_WEIGHTS when set (returned as is), else the source tree's models/stickypillars.safetensors when it
// exists (the shipped weights), else the installed <prefix>/share/stickypillars/stickypillars.safetensors when
// it exists, else "".
std::string default_weights_path();
// `path` when given, else the shipped weights; sp::Error naming `config_key` (where a user sets a file) when
// neither exists, so that no caller falls back to a random model.
std::string weights_or_default(const std::string& path, const std::string& config_key);

}  // namespace sp

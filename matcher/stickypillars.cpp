#include "matcher/stickypillars.hpp"

#include <cstdlib>
#include <filesystem>
#include <utility>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/timing.hpp"
#include "matcher/consensus.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/pillars.hpp"

namespace sp {

StickyPillarsMatcher::StickyPillarsMatcher(MatcherConfig cfg, const std::string& weights_path)
    : StickyPillarsMatcher(cfg, StickyPillarsNet::from_file(weights_path)) {}

StickyPillarsMatcher::StickyPillarsMatcher(MatcherConfig cfg, StickyPillarsNet net)
    : cfg_(cfg), net_(std::move(net)), sinkhorn_(cfg.sinkhorn) {
  validate_keypoint_config(cfg_.keypoints);  // a misspelt selector fails at start-up, not on the first scan
  validate_pose_config(cfg_.pose);
  std::string& selector = cfg_.keypoints.selector;
  if (selector == "auto") {
    selector = net_.keypoint_selector();
  } else if (selector != net_.keypoint_selector()) {
    // Allowed (the benchmarks compare selectors under one network), but never silent.
    log_warn("keypoints.selector is '" + selector + "', the weights were trained on '" + net_.keypoint_selector() +
             "' key-points");
  }
  net_.set_threads(cfg_.threads);
}

ScanFeatures StickyPillarsMatcher::describe(const PointCloud& scan) const {
  return describe(scan, split_rings_by_azimuth(scan));
}

ScanFeatures StickyPillarsMatcher::describe(const PointCloud& scan, const RingSplit& rings) const {
  ScanFeatures f;
  Stopwatch sw;
  f.keypoints = select_keypoints(scan, rings, cfg_.keypoints);
  f.keypoints_ms = sw.elapsed_ms();
  sw.reset();
  f.pillars = pillar_features(scan, f.keypoints.xyz, net_.dims().points_per_pillar, cfg_.pillars, cfg_.threads);
  f.pillars_ms = sw.elapsed_ms();
  if (cfg_.pose.ground.enabled) {
    sw.reset();
    f.ground = ground_heights(scan, cfg_.pose.ground);
    f.keypoints_ms += sw.elapsed_ms();
  }
  return f;
}

MatchResult StickyPillarsMatcher::match(const PointCloud& scan_a, const PointCloud& scan_b) {
  Stopwatch total;
  const PointCloud* scans[2] = {&scan_a, &scan_b};
  ScanFeatures f[2];
  const int threads = cfg_.threads > 0 ? std::min(cfg_.threads, 2) : 2;
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int s = 0; s < 2; ++s) f[s] = describe(*scans[s]);
  MatchResult r = match(f[0], f[1]);
  r.timings.total = total.elapsed_ms();
  return r;
}

void StickyPillarsMatcher::encode(ScanFeatures& f) const {
  if (f.encoded.size() > 0 || f.keypoints.size() < cfg_.pose.min_matches) return;
  net_.encode_scan(f.keypoints.xyz, f.pillars, f.encoded);
}

MatchResult StickyPillarsMatcher::match(const ScanFeatures& a, const ScanFeatures& b) {
  Stopwatch total;
  MatchResult r;
  r.keypoints_a = a.keypoints;
  r.keypoints_b = b.keypoints;
  r.timings.keypoints = a.keypoints_ms + b.keypoints_ms;
  r.timings.pillars = a.pillars_ms + b.pillars_ms;
  const int min_kp = cfg_.pose.min_matches;
  if (a.keypoints.size() < min_kp || b.keypoints.size() < min_kp) {
    r.status = PoseStatus::too_few_keypoints;
    return r;
  }
  Stopwatch sw;
  const auto encoded = [](const ScanFeatures& f) { return f.encoded.cols() == f.keypoints.xyz.cols() && f.encoded.size() > 0; };
  if (encoded(a) && encoded(b)) net_.scores_from(a.encoded, b.encoded, scores_);
  else net_.scores(a.keypoints.xyz, a.pillars, b.keypoints.xyz, b.pillars, scores_);
  r.timings.network = sw.elapsed_ms();
  sw.reset();
  r.sinkhorn_log_domain = sinkhorn_.solve(scores_, net_.bin_score(), log_p_).log_domain;
  log_p_a_ = a.keypoints.xyz, log_p_b_ = b.keypoints.xyz;
  r.timings.sinkhorn = sw.elapsed_ms();
  sw.reset();
  r.matches = extract_matches(log_p_, cfg_.matching);
  r.timings.matching = sw.elapsed_ms();
  sw.reset();
  take_pose(pose_from_assignment(a.keypoints.xyz, b.keypoints.xyz, log_p_, r.matches, cfg_.pose), a, b, r);
  r.timings.pose = sw.elapsed_ms();
  r.timings.total = total.elapsed_ms() + r.timings.keypoints + r.timings.pillars;
  return r;
}

void StickyPillarsMatcher::take_pose(const RobustPose& pose, const ScanFeatures& a, const ScanFeatures& b,
                                     MatchResult& r) const {
  r.status = pose.status;
  r.T_a_b = pose.T_a_b;
  r.inlier = pose.inlier;
  r.inliers = pose.inliers;
  r.inlier_rmse = pose.rmse;
  r.overlap = pose.overlap;
  if (!r.ok() || !cfg_.pose.ground.enabled) return;
  // The key-points fix x, y and yaw; roll, pitch and z from the ground (matcher/ground.hpp).
  const GroundAlignment g = align_ground(a.ground, b.ground, r.T_a_b, cfg_.pose.ground);
  r.T_a_b = g.T_a_b;
  r.ground_applied = g.applied, r.ground_cells = g.cells, r.ground_correction_deg = g.correction_deg;
  if (g.disagrees && cfg_.pose.ground.refuse_disagreement) r.status = PoseStatus::ground_disagrees;
}

MatchResult StickyPillarsMatcher::refine_near(const ScanFeatures& a, const ScanFeatures& b, const Pose& guess) const {
  const auto same = [](const Eigen::Matrix3Xf& x, const Eigen::Matrix3Xf& y) { return x.cols() == y.cols() && x == y; };
  if (!same(a.keypoints.xyz, log_p_a_) || !same(b.keypoints.xyz, log_p_b_))
    throw Error("refine_near: the scans (" + std::to_string(a.keypoints.size()) + " and " +
                std::to_string(b.keypoints.size()) + " key-points) are not the pair matched last");
  Stopwatch sw;
  MatchResult r;
  r.keypoints_a = a.keypoints;
  r.keypoints_b = b.keypoints;
  const Eigen::Matrix4d T = guess.matrix();
  take_pose(consensus_pose(a.keypoints.xyz, b.keypoints.xyz, candidate_matches(log_p_, cfg_.pose.consensus.candidates),
                           cfg_.pose, &T),
            a, b, r);
  r.inlier.clear();  // it flagged the candidates; the result has no matches
  r.timings.pose = r.timings.total = sw.elapsed_ms();
  return r;
}

RobustPose pose_from_assignment(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                                const Eigen::MatrixXf& log_p, const std::vector<Match>& matches,
                                const PoseConfig& cfg) {
  // The mutual matches' key-points, for RANSAC and for flagging them against a consensus pose.
  const Eigen::Index K = Eigen::Index(matches.size());
  Eigen::Matrix3Xd pa(3, K), pb(3, K);
  Eigen::VectorXd w(K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const Match& m = matches[std::size_t(k)];
    pa.col(k) = kp_a.col(m.a).cast<double>();
    pb.col(k) = kp_b.col(m.b).cast<double>();
    w(k) = m.confidence;
  }
  RobustPose pose, ransac;
  bool have_ransac = false;  // RANSAC's refitted pose, checked, overlaying at least consensus.seed_overlap
  std::vector<Match> candidates;
  if (cfg.estimator != "consensus") {
    pose = robust_pose(pa, pb, w, cfg);
    if (cfg.estimator == "ransac") return pose;
    // ransac_then_consensus: RANSAC's pose when it has enough inliers, refitted on the candidates
    // (ransac_polish). It stands alone when it overlays consensus.stop_overlap (no second look needed, as
    // for the consensus' own seeds); below, the consensus runs too and the pose that overlays more is
    // taken, RANSAC's refitted one only from consensus.seed_overlap (a weaker one must pass the consensus'
    // ambiguity test). The consensus alone where RANSAC refuses, has too few inliers, or its refit fails a
    // check. The highway 24's first pair (1.0 m): RANSAC's pose near zero motion at an overlap of 0.39 (the
    // guard rails sit still in the sensor frame), the consensus' the truth at 0.69.
    if (pose.status == PoseStatus::ok && pose.inliers >= cfg.ransac_accept_inliers) {
      const Eigen::Matrix4d T = pose.T_a_b.matrix();
      if (cfg.ransac_polish) {
        candidates = candidate_matches(log_p, cfg.consensus.candidates);
        ransac = consensus_pose(kp_a, kp_b, candidates, cfg, &T);
        have_ransac = ransac.status == PoseStatus::ok && ransac.overlap >= cfg.consensus.seed_overlap;
      } else {  // as found, checked by RANSAC alone
        ransac = pose;
        ransac.overlap = keypoint_overlap(kp_a, kp_b, T, cfg.consensus.overlap_distance);
        have_ransac = true;
      }
    }
  }
  if (have_ransac && ransac.overlap >= cfg.consensus.stop_overlap) {
    pose = std::move(ransac);
  } else {
    if (candidates.empty()) candidates = candidate_matches(log_p, cfg.consensus.candidates);
    pose = consensus_pose(kp_a, kp_b, std::move(candidates), cfg);
    if (have_ransac && !(pose.status == PoseStatus::ok && pose.overlap > ransac.overlap)) pose = std::move(ransac);
  }
  // The mutual matches stay the reported matches; each is flagged by whether it agrees with the pose.
  const double d2 = cfg.inlier_distance * cfg.inlier_distance;
  pose.inlier.assign(matches.size(), false);
  if (pose.status == PoseStatus::ok)
    for (std::size_t k = 0; k < matches.size(); ++k)
      pose.inlier[k] = (pa.col(long(k)) - pose.T_a_b * Eigen::Vector3d(pb.col(long(k)))).squaredNorm() < d2;
  return pose;
}

void validate_pose_config(const PoseConfig& cfg) {
  const std::string& e = cfg.estimator;
  if (e != "consensus" && e != "ransac" && e != "ransac_then_consensus")
    throw Error("pose.estimator: '" + e + "' is not an estimator (expected consensus, ransac or ransac_then_consensus)");
  const std::string& g = cfg.ground.surface;
  if (g != "plane" && g != "lowest") throw Error("pose.ground.surface: '" + g + "' is not a surface (expected plane or lowest)");
}

std::string default_weights_path() {
  // $SP_WEIGHTS first, as is: a file the user named, so that a missing one fails where it is read, naming
  // it, instead of another file standing in (it also serves an install moved away from its prefix).
  if (const char* env = std::getenv("SP_WEIGHTS"); env != nullptr && *env != '\0') return env;
  // Then the source tree's file, so that the build tree keeps using the weights beside its code; then the
  // copy cmake --install put under the configured prefix (the static library is the same object in both
  // places, so it cannot tell which one it is linked from).
#ifdef SP_DEFAULT_WEIGHTS
  if (std::filesystem::exists(SP_DEFAULT_WEIGHTS)) return SP_DEFAULT_WEIGHTS;
#endif
#ifdef SP_INSTALLED_WEIGHTS
  if (std::filesystem::exists(SP_INSTALLED_WEIGHTS)) return SP_INSTALLED_WEIGHTS;
#endif
  return {};
}

std::string weights_or_default(const std::string& path, const std::string& config_key) {
  if (!path.empty()) return path;
  const std::string shipped = default_weights_path();
  if (shipped.empty())
    throw Error("no StickyPillars weights given (" + config_key +
                ", or $SP_WEIGHTS) and the shipped models/stickypillars.safetensors is missing");
  return shipped;
}

}  // namespace sp

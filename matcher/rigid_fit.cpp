#include "matcher/rigid_fit.hpp"

#include <Eigen/Dense>
#include <random>

namespace sp {

namespace {

constexpr double kCollinearRatio = 1e-9;  // relative second singular value of a numerically rank-1 set

std::vector<bool> inliers_of(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::Matrix4d& T,
                             double max_dist, int& count, double& sq_sum) {
  const Eigen::Matrix3Xd r = a - ((T.topLeftCorner<3, 3>() * b).colwise() + T.topRightCorner<3, 1>());
  const Eigen::VectorXd d2 = r.colwise().squaredNorm().transpose();
  std::vector<bool> in(std::size_t(a.cols()));
  count = 0;
  sq_sum = 0;
  for (Eigen::Index k = 0; k < a.cols(); ++k) {
    in[std::size_t(k)] = d2(k) < max_dist * max_dist;
    if (in[std::size_t(k)]) ++count, sq_sum += d2(k);
  }
  return in;
}

}  // namespace

// Columns (and weights) of the flagged correspondences.
void select_flagged(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w, const std::vector<bool>& f,
            Eigen::Matrix3Xd& sa, Eigen::Matrix3Xd& sb, Eigen::VectorXd& sw) {
  Eigen::Index k = 0;
  for (bool x : f) k += x;
  sa.resize(3, k), sb.resize(3, k), sw.resize(k);
  k = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i]) sa.col(k) = a.col(long(i)), sb.col(k) = b.col(long(i)), sw(k) = w(long(i)), ++k;
}

std::string to_string(PoseStatus s) {
  switch (s) {
    case PoseStatus::ok: return "ok";
    case PoseStatus::too_few_keypoints: return "too_few_keypoints";
    case PoseStatus::too_few_matches: return "too_few_matches";
    case PoseStatus::too_few_inliers: return "too_few_inliers";
    case PoseStatus::degenerate: return "degenerate";
    case PoseStatus::too_little_overlap: return "too_little_overlap";
    case PoseStatus::ground_disagrees: return "ground_disagrees";
    case PoseStatus::ambiguous: return "ambiguous";
  }
  return "unknown";
}

bool weighted_kabsch(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                     Eigen::Matrix4d& T_a_b) {
  const double W = w.sum();
  if (a.cols() < 3 || a.cols() != b.cols() || a.cols() != w.size() || !(W > 0)) return false;
  const Eigen::Vector3d ca = a * w / W, cb = b * w / W;
  const Eigen::Matrix3d H = (b.colwise() - cb) * w.asDiagonal() * (a.colwise() - ca).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()(1) > kCollinearRatio * svd.singularValues()(0))) return false;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;  // no reflections
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  T_a_b.setIdentity();
  T_a_b.topLeftCorner<3, 3>() = R;
  T_a_b.topRightCorner<3, 1>() = ca - R * cb;
  return true;
}

bool along_a_line(const Eigen::Matrix3Xd& points, double min_spread) {
  if (points.cols() < 3) return true;
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Vector3d sv =
      Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues() / std::sqrt(double(points.cols()));
  return sv(1) < min_spread;
}

void accept_unless_along_a_line(RobustPose& out, const Eigen::Matrix3Xd& inlier_points, const Eigen::Matrix4d& T,
                                double min_spread) {
  if (along_a_line(inlier_points, min_spread)) {
    out.status = PoseStatus::degenerate;
    return;
  }
  out.T_a_b.matrix() = T;
  out.status = PoseStatus::ok;
}

RobustPose robust_pose(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const Eigen::VectorXd& w,
                       const PoseConfig& cfg) {
  RobustPose out;
  const int K = int(a.cols());
  out.inlier.assign(std::size_t(K), false);
  if (K < cfg.min_matches || K < 3) {
    out.status = PoseStatus::too_few_matches;
    return out;
  }
  // RANSAC: minimal samples of 3 matches, unweighted fits, the largest consensus wins.
  std::mt19937 rng(unsigned(cfg.seed));
  std::uniform_int_distribution<int> pick(0, K - 1);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(3);
  int best = -1;
  double best_sq = 0;
  Eigen::Matrix4d best_T = Eigen::Matrix4d::Identity();
  Eigen::Matrix3Xd sa(3, 3), sb(3, 3);
  for (int it = 0; it < cfg.ransac_iterations; ++it) {
    int idx[3] = {pick(rng), pick(rng), pick(rng)};
    if (idx[0] == idx[1] || idx[0] == idx[2] || idx[1] == idx[2]) continue;
    for (int c = 0; c < 3; ++c) sa.col(c) = a.col(idx[c]), sb.col(c) = b.col(idx[c]);
    Eigen::Matrix4d T;
    if (!weighted_kabsch(sa, sb, ones, T)) continue;
    int count;
    double sq;
    inliers_of(a, b, T, cfg.inlier_distance, count, sq);
    if (count > best || (count == best && sq < best_sq)) best = count, best_sq = sq, best_T = T;
  }
  if (best < 3) {
    out.status = PoseStatus::too_few_inliers;
    return out;
  }
  // Weighted refits (confidences as weights) on the consensus set.
  int count;
  double sq;
  std::vector<bool> in = inliers_of(a, b, best_T, cfg.inlier_distance, count, sq);
  Eigen::Matrix4d T = best_T;
  Eigen::VectorXd sw;
  for (int step = 0; step < cfg.refinement_steps; ++step) {
    select_flagged(a, b, w, in, sa, sb, sw);
    Eigen::Matrix4d refit;
    if (!weighted_kabsch(sa, sb, sw, refit)) break;
    int c2;
    double s2;
    std::vector<bool> in2 = inliers_of(a, b, refit, cfg.inlier_distance, c2, s2);
    if (c2 < count) break;  // a refit that loses support is not taken
    T = refit, in = std::move(in2), count = c2, sq = s2;
  }
  out.inlier = in;
  out.inliers = count;
  out.rmse = count > 0 ? std::sqrt(sq / count) : 0.0;
  if (count < cfg.min_inliers || double(count) < cfg.min_inlier_ratio * K) {
    out.status = PoseStatus::too_few_inliers;
    return out;
  }
  select_flagged(a, b, w, in, sa, sb, sw);
  accept_unless_along_a_line(out, sa, T, cfg.min_spread);
  return out;
}

}  // namespace sp

#include "mapping/laser_mapping.hpp"

#include <Eigen/Dense>
#include <vector>

#include "odometry/voxel_filter.hpp"

namespace sp {
namespace {

PointCloud transformed(const PointCloud& cloud, const Pose& T) {
  PointCloud out(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d x = T * cloud[i].xyzd();
    out[i] = {float(x.x()), float(x.y()), float(x.z()), cloud[i].intensity};
  }
  return out;
}

Pose pose_from(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// The k nearest map points of x, when the farthest of them is within the limit.
bool close_neighbours(const KdTree& tree, const PointCloud& map, const Eigen::Vector3d& x, int k,
                      double max_dist_sq, Eigen::MatrixXd& points) {
  std::size_t idx[MappingConfig::kMaxNeighbours];
  float d2[MappingConfig::kMaxNeighbours];
  const std::size_t want = std::size_t(std::min(k, MappingConfig::kMaxNeighbours));
  if (tree.knn(x.cast<float>(), want, idx, d2) != want || d2[want - 1] >= max_dist_sq) return false;
  points.resize(Eigen::Index(want), 3);
  for (std::size_t i = 0; i < want; ++i) points.row(Eigen::Index(i)) = map[idx[i]].xyzd().transpose();
  return true;
}

}  // namespace

LaserMapping::LaserMapping(const MappingConfig& cfg) : cfg_(cfg), map_(cfg.grid) {}

// Edges (section 3): a line when the neighbours' covariance has one dominant eigenvalue; the residual
// uses two points on the line around the centroid.
int LaserMapping::add_edges(const PointCloud& corners, const Pose& T_w_curr, PoseProblem& problem) const {
  int added = 0;
  Eigen::MatrixXd nb;
  for (const PointXYZI& point : corners) {
    const Eigen::Vector3d p = point.xyzd();
    if (!close_neighbours(edge_tree_, map_edges_, T_w_curr * p, cfg_.neighbours, cfg_.max_neighbour_dist_sq, nb))
      continue;
    const Eigen::Vector3d centre = nb.colwise().mean().transpose();
    const Eigen::MatrixXd centred = nb.rowwise() - centre.transpose();
    const Eigen::Matrix3d covariance = centred.transpose() * centred / double(nb.rows());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);  // eigenvalues ascending
    if (eig.eigenvalues()[2] <= cfg_.edge_eigen_ratio * eig.eigenvalues()[1]) continue;
    const Eigen::Vector3d direction = eig.eigenvectors().col(2);
    problem.add_point_to_line(p, centre + cfg_.edge_half_length * direction, centre - cfg_.edge_half_length * direction);
    ++added;
  }
  return added;
}

// Planes (section 3): least squares n' x = -1 over the neighbours (QR), d = 1/|n'|, n = n'/|n'|;
// rejected when a neighbour lies farther than plane_max_deviation from it.
int LaserMapping::add_planes(const PointCloud& surfs, const Pose& T_w_curr, PoseProblem& problem) const {
  int added = 0;
  Eigen::MatrixXd nb;
  for (const PointXYZI& point : surfs) {
    const Eigen::Vector3d p = point.xyzd();
    if (!close_neighbours(plane_tree_, map_planes_, T_w_curr * p, cfg_.neighbours, cfg_.max_neighbour_dist_sq, nb))
      continue;
    const Eigen::VectorXd minus_ones = -Eigen::VectorXd::Ones(nb.rows());
    Eigen::Vector3d n = nb.colPivHouseholderQr().solve(minus_ones);
    const double norm = n.norm();
    if (!(norm > 0.0)) continue;
    const double d = 1.0 / norm;
    n /= norm;
    if (((nb * n).array() + d).abs().maxCoeff() > cfg_.plane_max_deviation) continue;
    problem.add_point_to_plane(p, n, d);
    ++added;
  }
  return added;
}

MappingResult LaserMapping::process(const Features& features, const Pose& T_wodom_curr) {
  MappingResult r;
  // Initial guess: the odometry pose corrected by the latest map-vs-odometry offset.
  r.T_w_curr = T_wmap_wodom_ * T_wodom_curr;
  map_.recentre(r.T_w_curr.translation());
  map_.gather(r.T_w_curr.translation(), map_edges_, map_planes_);
  r.map_edges = map_edges_.size();
  r.map_planes = map_planes_.size();

  const PointCloud corners = voxel_downsample(features.less_sharp, cfg_.line_leaf);
  const PointCloud surfs = voxel_downsample(features.less_flat, cfg_.plane_leaf);

  if (r.map_edges > std::size_t(cfg_.min_map_edges) && r.map_planes > std::size_t(cfg_.min_map_planes)) {
    edge_tree_.build(map_edges_);
    plane_tree_.build(map_planes_);
    Eigen::Quaterniond q_w_curr(r.T_w_curr.rotation());
    Eigen::Vector3d t_w_curr = r.T_w_curr.translation();
    for (int round = 0; round < cfg_.rounds; ++round) {
      const Pose T_w_curr = pose_from(q_w_curr, t_w_curr);
      PoseProblem problem(q_w_curr, t_w_curr, cfg_.solver);
      r.edge_matches = add_edges(corners, T_w_curr, problem);
      r.plane_matches = add_planes(surfs, T_w_curr, problem);
      problem.solve();
    }
    r.T_w_curr = pose_from(q_w_curr, t_w_curr);
    r.matched = true;
  }
  T_wmap_wodom_ = r.T_w_curr * T_wodom_curr.inverse();
  map_.insert(transformed(corners, r.T_w_curr), transformed(surfs, r.T_w_curr), cfg_.line_leaf, cfg_.plane_leaf);
  return r;
}

}  // namespace sp

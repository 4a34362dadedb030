#include "odometry/laser_odometry.hpp"

#include <string>

#include "common/log.hpp"

namespace sp {
namespace {

int ring_of(const PointXYZI& p) { return int(p.intensity); }  // features carry the ring as intensity

double squared_distance(const PointXYZI& a, const Eigen::Vector3d& b) { return (a.xyzd() - b).squaredNorm(); }

struct Nearest {
  std::size_t index = 0;
  bool found = false;
};

Nearest nearest_within(const KdTree& tree, const Eigen::Vector3d& x, double max_dist_sq) {
  std::size_t index = 0;
  float d2 = 0;
  Nearest n;
  if (tree.knn(x.cast<float>(), 1, &index, &d2) == 1 && d2 < max_dist_sq) n = {index, true};
  return n;
}

}  // namespace

// Edge correspondences (section 2): the nearest last less-sharp point a, then the nearest point b on
// another ring within +-nearby_rings, searched outwards from a in the ring-ordered cloud.
int LaserOdometry::add_edges(const PointCloud& sharp, PoseProblem& problem) const {
  int added = 0;
  const long n = long(corner_last_.size());
  for (const PointXYZI& point : sharp) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q_last_curr_ * p + t_last_curr_;
    const Nearest a = nearest_within(corner_tree_, x, cfg_.max_neighbour_dist_sq);
    if (!a.found) continue;
    const int ring_a = ring_of(corner_last_[a.index]);
    long best = -1;
    double best_d2 = cfg_.max_neighbour_dist_sq;
    for (long j = long(a.index) + 1; j < n; ++j) {  // rings above a's
      const int r = ring_of(corner_last_[std::size_t(j)]);
      if (r <= ring_a) continue;
      if (r > ring_a + cfg_.nearby_rings) break;
      const double d2 = squared_distance(corner_last_[std::size_t(j)], x);
      if (d2 < best_d2) best_d2 = d2, best = j;
    }
    for (long j = long(a.index) - 1; j >= 0; --j) {  // rings below a's
      const int r = ring_of(corner_last_[std::size_t(j)]);
      if (r >= ring_a) continue;
      if (r < ring_a - cfg_.nearby_rings) break;
      const double d2 = squared_distance(corner_last_[std::size_t(j)], x);
      if (d2 < best_d2) best_d2 = d2, best = j;
    }
    if (best < 0) continue;
    problem.add_point_to_line(p, corner_last_[a.index].xyzd(), corner_last_[std::size_t(best)].xyzd());
    ++added;
  }
  return added;
}

// Plane correspondences (section 2): the nearest last less-flat point j, then l, the nearest on j's ring
// or a lower-index one, and m, the nearest on an adjacent ring, both within +-nearby_rings.
int LaserOdometry::add_planes(const PointCloud& flat, PoseProblem& problem) const {
  int added = 0;
  const long n = long(surf_last_.size());
  for (const PointXYZI& point : flat) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q_last_curr_ * p + t_last_curr_;
    const Nearest jn = nearest_within(surf_tree_, x, cfg_.max_neighbour_dist_sq);
    if (!jn.found) continue;
    const int ring_j = ring_of(surf_last_[jn.index]);
    long l = -1, m = -1;
    double l_d2 = cfg_.max_neighbour_dist_sq, m_d2 = cfg_.max_neighbour_dist_sq;
    for (long k = long(jn.index) + 1; k < n; ++k) {
      const int r = ring_of(surf_last_[std::size_t(k)]);
      if (r > ring_j + cfg_.nearby_rings) break;
      const double d2 = squared_distance(surf_last_[std::size_t(k)], x);
      if (r <= ring_j && d2 < l_d2) l_d2 = d2, l = k;
      else if (r > ring_j && d2 < m_d2) m_d2 = d2, m = k;
    }
    for (long k = long(jn.index) - 1; k >= 0; --k) {
      const int r = ring_of(surf_last_[std::size_t(k)]);
      if (r < ring_j - cfg_.nearby_rings) break;
      const double d2 = squared_distance(surf_last_[std::size_t(k)], x);
      if (r >= ring_j && d2 < l_d2) l_d2 = d2, l = k;
      else if (r < ring_j && d2 < m_d2) m_d2 = d2, m = k;
    }
    if (l < 0 || m < 0) continue;
    problem.add_point_to_plane(p, surf_last_[jn.index].xyzd(), surf_last_[std::size_t(l)].xyzd(),
                               surf_last_[std::size_t(m)].xyzd());
    ++added;
  }
  return added;
}

void LaserOdometry::set_last(const Features& curr) {
  corner_last_ = curr.less_sharp;
  surf_last_ = curr.less_flat;
  corner_tree_.build(corner_last_);
  surf_tree_.build(surf_last_);
  has_last_ = true;
}

FrontEndResult LaserOdometry::estimate(const Features& curr) {
  FrontEndResult r;
  if (has_last_) {
    r.status = FrontEndStatus::tracked;
    for (int round = 0; round < cfg_.association_rounds; ++round) {
      PoseProblem problem(q_last_curr_, t_last_curr_, cfg_.solver);
      r.edge_correspondences = add_edges(curr.sharp, problem);
      r.plane_correspondences = add_planes(curr.flat, problem);
      if (r.edge_correspondences + r.plane_correspondences < cfg_.min_correspondences)
        r.status = FrontEndStatus::few_correspondences;
      problem.solve();
    }
    if (r.status == FrontEndStatus::few_correspondences)
      log_warn("laser odometry: only " + std::to_string(r.edge_correspondences + r.plane_correspondences) +
               " correspondences");
  } else {
    r.status = FrontEndStatus::initialising;
  }
  r.q_last_curr = q_last_curr_;
  r.t_last_curr = t_last_curr_;
  set_last(curr);
  return r;
}

}  // namespace sp

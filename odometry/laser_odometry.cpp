#include "odometry/laser_odometry.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "common/log.hpp"

namespace sp {
namespace {

int ring_of(const PointXYZI& p) { return int(p.intensity); }  // features carry the ring as intensity

struct Nearest {
  std::size_t index = 0;
  bool found = false;
};

Nearest nearest_within(const KdTree& tree, const Eigen::Vector3f& x, double max_dist_sq) {
  std::size_t index = 0;
  float d2 = 0;
  Nearest n;
  if (tree.knn_within(x, 1, max_dist_sq, &index, &d2) == 1) n = {index, true};
  return n;
}

// The nearest point closer than max_dist_sq on the rings ring +- 1 .. span (not on `ring` itself).
RingIndex::Hit nearest_on_other_rings(const RingIndex& rings, int ring, int span, const Eigen::Vector3d& x,
                                      double max_dist_sq) {
  RingIndex::Hit best;
  best.squared_distance = max_dist_sq;
  for (int r = ring - span; r <= ring + span; ++r) {
    if (r == ring) continue;
    const RingIndex::Hit h = rings.nearest(r, x, best.squared_distance, rings.size());
    if (h.found) best = h;
  }
  return best;
}

}  // namespace

// Edge correspondences (section 2): the nearest last less-sharp point a, then the nearest point b on
// another ring within +-nearby_rings.
int LaserOdometry::add_edges(const PointCloud& sharp, PoseProblem& problem) const {
  int added = 0;
  const int span = int(std::floor(cfg_.nearby_rings));
  for (const PointXYZI& point : sharp) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q_last_curr_ * p + t_last_curr_;
    const Nearest a = nearest_within(corner_tree_, x.cast<float>(), cfg_.max_neighbour_dist_sq);
    if (!a.found) continue;
    const RingIndex::Hit b =
        nearest_on_other_rings(corner_rings_, ring_of(corner_last_[a.index]), span, x, cfg_.max_neighbour_dist_sq);
    if (!b.found) continue;
    problem.add_point_to_line(p, corner_last_[a.index].xyzd(), corner_last_[b.index].xyzd());
    ++added;
  }
  return added;
}

// Plane correspondences (section 2): the nearest last less-flat point j, then l, the nearest other point
// on j's ring, and m, the nearest on another ring within +-nearby_rings.
int LaserOdometry::add_planes(const PointCloud& flat, PoseProblem& problem) const {
  int added = 0;
  const int span = int(std::floor(cfg_.nearby_rings));
  for (const PointXYZI& point : flat) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q_last_curr_ * p + t_last_curr_;
    const Nearest j = nearest_within(surf_tree_, x.cast<float>(), cfg_.max_neighbour_dist_sq);
    if (!j.found) continue;
    const int ring_j = ring_of(surf_last_[j.index]);
    const RingIndex::Hit l = surf_rings_.nearest(ring_j, x, cfg_.max_neighbour_dist_sq, j.index);
    if (!l.found) continue;
    const RingIndex::Hit m = nearest_on_other_rings(surf_rings_, ring_j, span, x, cfg_.max_neighbour_dist_sq);
    if (!m.found) continue;
    problem.add_point_to_plane(p, surf_last_[j.index].xyzd(), surf_last_[l.index].xyzd(), surf_last_[m.index].xyzd());
    ++added;
  }
  return added;
}

void LaserOdometry::set_last(const Features& curr) {
  corner_last_ = curr.less_sharp;
  surf_last_ = curr.less_flat;
  corner_tree_.build(corner_last_);
  surf_tree_.build(surf_last_);
  corner_rings_.build(corner_last_);
  surf_rings_.build(surf_last_);
  has_last_ = true;
}

void LaserOdometry::match(const Scan& scan) {
  matched_ = estimate(scan.features);
  has_matched_ = true;
}

FrontEndResult LaserOdometry::estimate(const Scan& scan, const MotionPrior& /*prior*/) {
  if (!has_matched_) match(scan);
  has_matched_ = false;
  return std::move(matched_);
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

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
int LaserOdometry::add_edges(const Reference& ref, const PointCloud& sharp, const Eigen::Quaterniond& q,
                             const Eigen::Vector3d& t, PoseProblem& problem) const {
  int added = 0;
  const int span = int(std::floor(cfg_.nearby_rings));
  for (const PointXYZI& point : sharp) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q * p + t;
    const Nearest a = nearest_within(ref.corner_tree, x.cast<float>(), cfg_.max_neighbour_dist_sq);
    if (!a.found) continue;
    const RingIndex::Hit b =
        nearest_on_other_rings(ref.corner_rings, ring_of(ref.corners[a.index]), span, x, cfg_.max_neighbour_dist_sq);
    if (!b.found) continue;
    problem.add_point_to_line(p, ref.corners[a.index].xyzd(), ref.corners[b.index].xyzd());
    ++added;
  }
  return added;
}

// Plane correspondences (section 2): the nearest last less-flat point j, then l, the nearest other point
// on j's ring, and m, the nearest on another ring within +-nearby_rings.
int LaserOdometry::add_planes(const Reference& ref, const PointCloud& flat, const Eigen::Quaterniond& q,
                              const Eigen::Vector3d& t, PoseProblem& problem) const {
  int added = 0;
  const int span = int(std::floor(cfg_.nearby_rings));
  for (const PointXYZI& point : flat) {
    const Eigen::Vector3d p = point.xyzd();
    const Eigen::Vector3d x = q * p + t;
    const Nearest j = nearest_within(ref.surf_tree, x.cast<float>(), cfg_.max_neighbour_dist_sq);
    if (!j.found) continue;
    const int ring_j = ring_of(ref.surfs[j.index]);
    const RingIndex::Hit l = ref.surf_rings.nearest(ring_j, x, cfg_.max_neighbour_dist_sq, j.index);
    if (!l.found) continue;
    const RingIndex::Hit m = nearest_on_other_rings(ref.surf_rings, ring_j, span, x, cfg_.max_neighbour_dist_sq);
    if (!m.found) continue;
    problem.add_point_to_plane(p, ref.surfs[j.index].xyzd(), ref.surfs[l.index].xyzd(), ref.surfs[m.index].xyzd());
    ++added;
  }
  return added;
}

void LaserOdometry::Reference::build(const Features& f) {
  corners = f.less_sharp;
  surfs = f.less_flat;
  corner_tree.build(corners);
  surf_tree.build(surfs);
  corner_rings.build(corners);
  surf_rings.build(surfs);
}

FrontEndResult LaserOdometry::solve(const Reference& ref, const PointCloud& sharp, const PointCloud& flat,
                                    Eigen::Quaterniond& q, Eigen::Vector3d& t) const {
  FrontEndResult r;
  r.status = FrontEndStatus::tracked;
  for (int round = 0; round < cfg_.association_rounds; ++round) {
    PoseProblem problem(q, t, cfg_.solver);
    r.edge_correspondences = add_edges(ref, sharp, q, t, problem);
    r.plane_correspondences = add_planes(ref, flat, q, t, problem);
    if (r.edge_correspondences + r.plane_correspondences < cfg_.min_correspondences)
      r.status = FrontEndStatus::few_correspondences;
    problem.solve();
  }
  if (r.status == FrontEndStatus::few_correspondences)
    log_warn("laser odometry: only " + std::to_string(r.edge_correspondences + r.plane_correspondences) +
             " correspondences");
  r.q_last_curr = q;
  r.t_last_curr = t;
  return r;
}

void LaserOdometry::reset() {
  has_last_ = has_pair_ = has_matched_ = false;
  q_last_curr_ = Eigen::Quaterniond::Identity();
  t_last_curr_ = Eigen::Vector3d::Zero();
}

void LaserOdometry::match(const Scan& scan) {
  matched_ = estimate(scan.features);
  has_matched_ = true;
}

FrontEndResult LaserOdometry::estimate(const Scan& scan) {
  if (!has_matched_) match(scan);
  has_matched_ = false;
  return std::move(matched_);
}

FrontEndResult LaserOdometry::estimate(const Features& curr) {
  FrontEndResult r = FrontEndResult::from_motion(Pose::Identity());  // initialising
  has_pair_ = has_last_;
  if (has_last_) r = solve(last_, curr.sharp, curr.flat, q_last_curr_, t_last_curr_);
  else r.q_last_curr = q_last_curr_, r.t_last_curr = t_last_curr_;
  std::swap(before_last_, last_);
  last_.build(curr);
  sharp_ = curr.sharp;
  flat_ = curr.flat;
  has_last_ = true;
  return r;
}

FrontEndResult LaserOdometry::refit_near(const Pose& T_last_curr) {
  if (!has_pair_) return FrontEnd::refit_near(T_last_curr);
  Eigen::Quaterniond q(T_last_curr.rotation());
  Eigen::Vector3d t = T_last_curr.translation();
  FrontEndResult r = solve(before_last_, sharp_, flat_, q, t);
  q_last_curr_ = q.normalized(), t_last_curr_ = t;  // the next step starts from the latest answer
  return r;
}

}  // namespace sp

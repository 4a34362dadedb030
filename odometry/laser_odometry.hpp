#pragma once
// A-LOAM frame-to-frame odometry (laserOdometry, ../shared/reference/aloam.md section 2): the current
// sharp / flat points against the last scan's less-sharp / less-flat clouds, point-to-line and
// point-to-plane residuals, 2 association rounds x Ceres, starting from the previous relative motion.
#include "odometry/front_end.hpp"
#include "common/kdtree.hpp"
#include "odometry/pose_problem.hpp"
#include "odometry/ring_index.hpp"

namespace sp {

struct LaserOdometryConfig {
  int association_rounds = 2;           // data association redone before each Ceres solve
  double max_neighbour_dist_sq = 25.0;  // m^2; nearest-neighbour limit of every correspondence
  double nearby_rings = 2.5;            // second / third points come from rings within +-2.5
  int min_correspondences = 10;         // fewer: a warning, the solve still runs
  SolverConfig solver;

  template <class V>
  void visit(V& v) {
    v("association_rounds", association_rounds, {1, 100});
    v("max_neighbour_dist_sq", max_neighbour_dist_sq, {0, 1e6});
    v("nearby_rings", nearby_rings, {0, 100});
    v("min_correspondences", min_correspondences, {0, 1000000});
    v.section("solver", solver);
  }
};

class LaserOdometry : public FrontEnd {
 public:
  explicit LaserOdometry(const LaserOdometryConfig& cfg) : cfg_(cfg) {}
  std::string name() const override { return "loam"; }
  // A-LOAM starts from its own previous frame-to-frame estimate, not from the refined motion: the prior is
  // not used.
  FrontEndResult estimate(const Scan& scan, const MotionPrior& prior) override;
  void match(const Scan& scan) override;  // the whole step (it needs no prior)
  // The same on the features alone (the registration benchmark, the StickyPillars fallback).
  FrontEndResult estimate(const Features& curr);
  void reset() override { has_last_ = has_matched_ = false; }

 private:
  int add_edges(const PointCloud& sharp, PoseProblem& problem) const;
  int add_planes(const PointCloud& flat, PoseProblem& problem) const;
  void set_last(const Features& curr);

  LaserOdometryConfig cfg_;
  bool has_last_ = false;
  PointCloud corner_last_, surf_last_;  // the last scan's less-sharp and less-flat clouds
  KdTree corner_tree_, surf_tree_;     // the first correspondence point
  RingIndex corner_rings_, surf_rings_;  // the second and third, ring by ring
  // The estimate, kept between frames: each frame starts from the previous relative motion.
  Eigen::Quaterniond q_last_curr_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_last_curr_ = Eigen::Vector3d::Zero();
  FrontEndResult matched_;     // match()'s result, taken by the next estimate()
  bool has_matched_ = false;
};

}  // namespace sp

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
  // A-LOAM starts from its own previous frame-to-frame estimate, not from the refined motion.
  FrontEndResult estimate(const Scan& scan) override;
  void match(const Scan& scan) override;  // the whole step
  // The same on the features alone (the registration benchmark, the StickyPillars fallback).
  FrontEndResult estimate(const Features& curr);
  // The last pair's step again, from T_last_curr (the gate's prediction) instead of the previous estimate;
  // the next step starts from its result. Refused when there was no pair.
  FrontEndResult refit_near(const Pose& T_last_curr) override;
  // Drops the reference scan and the estimate the next step would start from (the identity, as a fresh start).
  void reset() override;

 private:
  // A scan as the next one's reference: its less-sharp and less-flat clouds, their trees for the first
  // correspondence point and their rings for the second and third.
  struct Reference {
    PointCloud corners, surfs;
    KdTree corner_tree, surf_tree;
    RingIndex corner_rings, surf_rings;
    void build(const Features& f);
  };
  // The association rounds of the current sharp / flat points against `ref` from (q, t), solved in place.
  FrontEndResult solve(const Reference& ref, const PointCloud& sharp, const PointCloud& flat,
                       Eigen::Quaterniond& q, Eigen::Vector3d& t) const;
  int add_edges(const Reference& ref, const PointCloud& sharp, const Eigen::Quaterniond& q, const Eigen::Vector3d& t,
                PoseProblem& problem) const;
  int add_planes(const Reference& ref, const PointCloud& flat, const Eigen::Quaterniond& q, const Eigen::Vector3d& t,
                 PoseProblem& problem) const;

  LaserOdometryConfig cfg_;
  bool has_last_ = false, has_pair_ = false;
  Reference last_, before_last_;  // the last scan, and the one before it (the last pair's reference, for refits)
  PointCloud sharp_, flat_;        // the last scan's sharp and flat points (the last pair's, for refits)
  // The estimate, kept between frames: each frame starts from the previous relative motion.
  Eigen::Quaterniond q_last_curr_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_last_curr_ = Eigen::Vector3d::Zero();
  FrontEndResult matched_;     // match()'s result, taken by the next estimate()
  bool has_matched_ = false;
};

}  // namespace sp

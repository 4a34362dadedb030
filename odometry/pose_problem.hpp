#pragma once
// One least-squares pose solve of A-LOAM (sections 2 and 3): the residuals of loam_factors.hpp with their
// closed-form Jacobians on a unit quaternion (EigenQuaternionManifold, Ceres >= 2.1) and a translation, Huber
// loss, DENSE_NORMAL_CHOLESKY, a few iterations. Ceres stays inside pose_problem.cpp.
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>

#include "common/config.hpp"

namespace sp {

struct SolverConfig {
  int max_iterations = 4;    // A-LOAM: 4 Ceres iterations an association round
  double huber_delta = 0.1;  // Huber loss scale on every residual

  template <class V>
  void visit(V& v) {
    v("max_iterations", max_iterations, {1, 1000});
    v("huber_delta", huber_delta, {1e-6, 100});
  }
};

struct SolveReport {
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  bool usable = false;  // Ceres produced a solution (not a failure)
};

// The part of the motion a solve may change: the rotation about the world-frame axes in `rotation`'s
// columns and the translation along `translation`'s (orthonormal, 1 to 3 columns each). The split of
// LeGO-LOAM's two-step optimisation (Shan & Englot 2018): tilt() is the rotation about the sensor's two
// horizontal axes and the height, level() the rotation about its up axis and the horizontal position, for
// the sensor's axes at rotation R (its columns). A rotation about the up axis leaves the tilt as it is.
struct MotionSubspace {
  Eigen::Matrix<double, 3, Eigen::Dynamic> rotation, translation;
  static MotionSubspace tilt(const Eigen::Matrix3d& R);
  static MotionSubspace level(const Eigen::Matrix3d& R);
};

class PoseProblem {
 public:
  // Optimises q and t in place on solve(); they must outlive the problem. q is normalised on entry.
  // `subspace` (optional): only that part of the motion changes.
  PoseProblem(Eigen::Quaterniond& q, Eigen::Vector3d& t, const SolverConfig& cfg,
              const MotionSubspace* subspace = nullptr);
  ~PoseProblem();
  PoseProblem(const PoseProblem&) = delete;
  PoseProblem& operator=(const PoseProblem&) = delete;

  void add_point_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  void add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& j, const Eigen::Vector3d& l,
                          const Eigen::Vector3d& m);
  void add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double d);
  std::size_t residual_blocks() const { return blocks_; }

  // Runs Ceres; with no residual it leaves the pose unchanged.
  SolveReport solve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::size_t blocks_ = 0;
};

}  // namespace sp

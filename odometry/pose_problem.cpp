#include "odometry/pose_problem.hpp"

#include <ceres/ceres.h>

#include "odometry/loam_factors.hpp"

namespace sp {

struct PoseProblem::Impl {
  Impl(Eigen::Quaterniond& q_, Eigen::Vector3d& t_, const SolverConfig& cfg_) : q(q_), t(t_), cfg(cfg_) {
    q.normalize();
    // The problem owns the loss (shared by every block, deleted once) and the manifold.
    loss = new ceres::HuberLoss(cfg.huber_delta);
    problem.AddParameterBlock(q.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(t.data(), 3);
  }

  template <class Factor, int kResiduals>
  void add(Factor* factor) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Factor, kResiduals, 4, 3>(factor), loss,
                             q.coeffs().data(), t.data());
  }

  Eigen::Quaterniond& q;
  Eigen::Vector3d& t;
  SolverConfig cfg;
  ceres::Problem problem;
  ceres::LossFunction* loss = nullptr;
};

PoseProblem::PoseProblem(Eigen::Quaterniond& q, Eigen::Vector3d& t, const SolverConfig& cfg)
    : impl_(std::make_unique<Impl>(q, t, cfg)) {}

PoseProblem::~PoseProblem() {
  // A loss never handed to a residual block is not owned by the problem.
  if (blocks_ == 0) delete impl_->loss;
}

void PoseProblem::add_point_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  impl_->add<PointToLineFactor, 3>(new PointToLineFactor{p, a, b});
  ++blocks_;
}

void PoseProblem::add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& j, const Eigen::Vector3d& l,
                                     const Eigen::Vector3d& m) {
  impl_->add<PointToPlaneFactor, 1>(new PointToPlaneFactor(p, j, l, m));
  ++blocks_;
}

void PoseProblem::add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double d) {
  impl_->add<PointToPlaneNormalFactor, 1>(new PointToPlaneNormalFactor{p, n, d});
  ++blocks_;
}

SolveReport PoseProblem::solve() {
  SolveReport report;
  if (blocks_ == 0) return report;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = impl_->cfg.max_iterations;
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &impl_->problem, &summary);
  report.iterations = int(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.usable = summary.IsSolutionUsable();
  return report;
}

}  // namespace sp

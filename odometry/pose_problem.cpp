#include "odometry/pose_problem.hpp"

#include <ceres/ceres.h>
#include <deque>

#include "odometry/loam_factors.hpp"

namespace sp {
namespace {

// A factor of loam_factors.hpp with its closed-form Jacobians: the residual's gradient in the mapped point
// times the mapped point's Jacobian in (q, t). The derivatives of ceres::AutoDiffCostFunction on the same
// functor (tests/test_loam_factors.cpp) without its dual numbers, as F-LOAM's analytic Jacobians: the
// autodiff evaluation was a tenth of a frame.
template <class Factor, int kResiduals>
class AnalyticCost final : public ceres::SizedCostFunction<kResiduals, 4, 3> {
 public:
  explicit AnalyticCost(const Factor& factor) : factor_(factor) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double *q = parameters[0], *t = parameters[1];
    factor_(q, t, residuals);
    if (jacobians == nullptr) return true;
    const Eigen::Matrix<double, kResiduals, 3> g = factor_.gradient_at(transform_point(q, t, factor_.p));
    if (jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, kResiduals, 4, Eigen::RowMajor>> J_q(jacobians[0]);
      J_q = g * point_jacobian_in_q(q, factor_.p);
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, kResiduals, 3, Eigen::RowMajor>> J_t(jacobians[1]);
      J_t = g;
    }
    return true;
  }

 private:
  Factor factor_;
};

// A Jacobian as Ceres lays it out (row-major), of a manifold's tangent size.
using JacobianMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// A unit quaternion moved only by rotations about the world-frame axes in B's columns: Ceres' quaternion
// manifold (a world-frame increment, q <- exp(delta) q) on the increments B delta.
class QuaternionSubspace final : public ceres::Manifold {
 public:
  explicit QuaternionSubspace(const Eigen::Matrix<double, 3, Eigen::Dynamic>& B) : B_(B) {}
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return int(B_.cols()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const Eigen::Vector3d d = B_ * Eigen::Map<const Eigen::VectorXd>(delta, B_.cols());
    return full_.Plus(x, d.data(), x_plus_delta);
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> J;
    if (!full_.PlusJacobian(x, J.data())) return false;
    JacobianMap(jacobian, 4, B_.cols()) = J * B_;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Vector3d d;
    if (!full_.Minus(y, x, d.data())) return false;
    Eigen::Map<Eigen::VectorXd>(y_minus_x, B_.cols()) = B_.transpose() * d;
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Matrix<double, 3, 4, Eigen::RowMajor> J;
    if (!full_.MinusJacobian(x, J.data())) return false;
    JacobianMap(jacobian, B_.cols(), 4) = B_.transpose() * J;
    return true;
  }

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic> B_;
  ceres::EigenQuaternionManifold full_;
};

// A translation moved only along B's columns: t <- t + B delta.
class TranslationSubspace final : public ceres::Manifold {
 public:
  explicit TranslationSubspace(const Eigen::Matrix<double, 3, Eigen::Dynamic>& B) : B_(B) {}
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return int(B_.cols()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Eigen::Map<Eigen::Vector3d> out(x_plus_delta);
    out = Eigen::Map<const Eigen::Vector3d>(x) + B_ * Eigen::Map<const Eigen::VectorXd>(delta, B_.cols());
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    JacobianMap(jacobian, 3, B_.cols()) = B_;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Eigen::VectorXd>(y_minus_x, B_.cols()) =
        B_.transpose() * (Eigen::Map<const Eigen::Vector3d>(y) - Eigen::Map<const Eigen::Vector3d>(x));
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    JacobianMap(jacobian, B_.cols(), 3) = B_.transpose();
    return true;
  }

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic> B_;
};

}  // namespace

MotionSubspace MotionSubspace::tilt(const Eigen::Matrix3d& R) {
  MotionSubspace m;
  m.rotation = R.leftCols<2>();
  m.translation = R.col(2);
  return m;
}

MotionSubspace MotionSubspace::level(const Eigen::Matrix3d& R) {
  MotionSubspace m;
  m.rotation = R.col(2);
  m.translation = R.leftCols<2>();
  return m;
}

struct PoseProblem::Impl {
  Impl(Eigen::Quaterniond& q_, Eigen::Vector3d& t_, const SolverConfig& cfg_, const MotionSubspace* subspace)
      : q(q_), t(t_), cfg(cfg_), problem(problem_options()) {
    q.normalize();
    // The problem owns the loss (shared by every block, deleted once) and the manifolds.
    loss = new ceres::HuberLoss(cfg.huber_delta);
    if (subspace == nullptr) {
      problem.AddParameterBlock(q.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
      problem.AddParameterBlock(t.data(), 3);
    } else {
      problem.AddParameterBlock(q.coeffs().data(), 4, new QuaternionSubspace(subspace->rotation));
      problem.AddParameterBlock(t.data(), 3, new TranslationSubspace(subspace->translation));
    }
  }

  template <class Factor, int kResiduals>
  void add(std::deque<AnalyticCost<Factor, kResiduals>>& store, const Factor& factor) {
    store.emplace_back(factor);
    problem.AddResidualBlock(&store.back(), loss, q.coeffs().data(), t.data());
  }

  // The residual blocks are built here from finite inputs, one per point, thousands a round: Ceres'
  // per-block checks (each block's parameter pointers looked up and compared) cost more than the blocks,
  // and so did a heap allocation a cost function (they live in the deques below, a few to an allocation).
  static ceres::Problem::Options problem_options() {
    ceres::Problem::Options o;
    o.disable_all_safety_checks = true;
    o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    return o;
  }

  Eigen::Quaterniond& q;
  Eigen::Vector3d& t;
  SolverConfig cfg;
  // Declared before the problem, so that they outlive its residual blocks.
  std::deque<AnalyticCost<PointToLineFactor, 3>> lines;
  std::deque<AnalyticCost<PointToPlaneFactor, 1>> planes;
  std::deque<AnalyticCost<PointToPlaneNormalFactor, 1>> normal_planes;
  ceres::Problem problem;
  ceres::LossFunction* loss = nullptr;
};

PoseProblem::PoseProblem(Eigen::Quaterniond& q, Eigen::Vector3d& t, const SolverConfig& cfg,
                         const MotionSubspace* subspace)
    : impl_(std::make_unique<Impl>(q, t, cfg, subspace)) {}

PoseProblem::~PoseProblem() {
  // A loss never handed to a residual block is not owned by the problem.
  if (blocks_ == 0) delete impl_->loss;
}

void PoseProblem::add_point_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  impl_->add(impl_->lines, PointToLineFactor{p, a, b});
  ++blocks_;
}

void PoseProblem::add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& j, const Eigen::Vector3d& l,
                                     const Eigen::Vector3d& m) {
  impl_->add(impl_->planes, PointToPlaneFactor(p, j, l, m));
  ++blocks_;
}

void PoseProblem::add_point_to_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double d) {
  impl_->add(impl_->normal_planes, PointToPlaneNormalFactor{p, n, d});
  ++blocks_;
}

SolveReport PoseProblem::solve() {
  SolveReport report;
  if (blocks_ == 0) return report;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 7 parameters under thousands of rows: J'J is 7 x 7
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

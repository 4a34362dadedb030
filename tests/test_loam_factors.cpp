// The A-LOAM residuals (odometry/loam_factors.hpp): values on hand-made cases, autodiff Jacobians against
// central differences, the closed-form Jacobians against autodiff, and one PoseProblem solve on the quaternion manifold.
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

#include "odometry/loam_factors.hpp"
#include "odometry/pose_problem.hpp"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

struct Pose7 {
  double q[4] = {0, 0, 0, 1};  // x y z w
  double t[3] = {0, 0, 0};
  Pose7() = default;
  Pose7(const Quaterniond& rq, const Vector3d& rt) {
    q[0] = rq.x(), q[1] = rq.y(), q[2] = rq.z(), q[3] = rq.w();
    t[0] = rt.x(), t[1] = rt.y(), t[2] = rt.z();
  }
};

const Quaterniond kYaw90(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()));

template <int N, class F>
Eigen::Matrix<double, N, 1> residual(const F& f, const Pose7& x) {
  Eigen::Matrix<double, N, 1> r;
  f(x.q, x.t, r.data());
  return r;
}

// Ceres' autodiff Jacobians of the functor at x (ambient: 4 for q, 3 for t), row-major.
template <int N, class F>
bool autodiff_jacobians(const F& f, const Pose7& x, double* jq, double* jt) {
  ceres::AutoDiffCostFunction<F, N, 4, 3> cost(new F(f));
  double r[N];
  const double* params[2] = {x.q, x.t};
  double* jac[2] = {jq, jt};
  return cost.Evaluate(params, r, jac);
}

// Autodiff Jacobians against central differences of the functor itself.
template <int N, class F>
void expect_jacobians_match(const F& f, const Pose7& x) {
  double jq[N * 4], jt[N * 3];
  ASSERT_TRUE(autodiff_jacobians<N>(f, x, jq, jt));
  constexpr double h = 1e-6;
  for (int block = 0; block < 2; ++block) {
    const int size = block == 0 ? 4 : 3;
    for (int k = 0; k < size; ++k) {
      Pose7 plus = x, minus = x;
      (block == 0 ? plus.q : plus.t)[k] += h;
      (block == 0 ? minus.q : minus.t)[k] -= h;
      const Eigen::Matrix<double, N, 1> numeric = (residual<N>(f, plus) - residual<N>(f, minus)) / (2 * h);
      for (int i = 0; i < N; ++i)
        EXPECT_NEAR((block == 0 ? jq : jt)[i * size + k], numeric[i], 1e-6) << "block " << block << " k " << k;
    }
  }
}

}  // namespace

TEST(LoamFactors, PointToLineValue) {
  const sp::PointToLineFactor f{{0.5, 2, 0}, {0, 0, 0}, {1, 0, 0}};  // the x axis
  EXPECT_NEAR(residual<3>(f, Pose7()).norm(), 2.0, 1e-12);
  // Yaw 90 deg then +1 in x: (0.5, 2, 0) -> (-1, 0.5, 0), 0.5 from the x axis.
  EXPECT_NEAR(residual<3>(f, Pose7(kYaw90, {1, 0, 0})).norm(), 0.5, 1e-12);
  // The scale of a and b does not matter, only the line.
  const sp::PointToLineFactor g{{0.5, 2, 0}, {-3, 0, 0}, {7, 0, 0}};
  EXPECT_NEAR(residual<3>(g, Pose7()).norm(), 2.0, 1e-12);
}

TEST(LoamFactors, PointToPlaneValue) {
  const sp::PointToPlaneFactor f({0.3, 0.2, 3}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});  // the plane z = 0
  EXPECT_NEAR(f.n.z(), 1.0, 1e-12);
  EXPECT_NEAR(residual<1>(f, Pose7())[0], 3.0, 1e-12);
  EXPECT_NEAR(residual<1>(f, Pose7(Quaterniond::Identity(), {5, -2, -1}))[0], 2.0, 1e-12);
  const Quaterniond roll180(Eigen::AngleAxisd(M_PI, Vector3d::UnitX()));
  EXPECT_NEAR(residual<1>(f, Pose7(roll180, {0, 0, 0}))[0], -3.0, 1e-12);
}

TEST(LoamFactors, PointToPlaneNormalValue) {
  const sp::PointToPlaneNormalFactor f{{5, 5, 3}, {0, 0, 1}, -1.0};  // the plane z = 1
  EXPECT_NEAR(residual<1>(f, Pose7())[0], 2.0, 1e-12);
  const sp::PointToPlaneNormalFactor g{{2, 0, 0}, {0, 1, 0}, -1.0};  // y = 1; yaw 90 sends p to (0, 2, 0)
  EXPECT_NEAR(residual<1>(g, Pose7(kYaw90, {0, 0, 0}))[0], 1.0, 1e-12);
}

TEST(LoamFactors, JacobiansMatchCentralDifferences) {
  const Pose7 x(Quaterniond(Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized())), {0.4, -0.2, 0.1});
  expect_jacobians_match<3>(sp::PointToLineFactor{{3, 1, -1}, {2, 0, 0}, {2.5, 1, 0.2}}, x);
  expect_jacobians_match<1>(sp::PointToPlaneFactor({4, -1, 0.5}, {1, 1, 0}, {2, 1, 0.1}, {1, 2, -0.1}), x);
  expect_jacobians_match<1>(sp::PointToPlaneNormalFactor{{4, -1, 0.5}, Vector3d(1, 1, 1).normalized(), 0.7}, x);
}

// The closed-form Jacobians that PoseProblem hands Ceres (gradient_at x point_jacobian_in_q, and gradient_at
// in t) against automatic differentiation of the same functor, at poses and points away from the identity.
template <int N, class F>
void expect_closed_form_equals_autodiff(const F& f, const Pose7& x) {
  double jq[N * 4], jt[N * 3];
  ASSERT_TRUE(autodiff_jacobians<N>(f, x, jq, jt));
  const Eigen::Matrix<double, N, 3> g = f.gradient_at(sp::transform_point(x.q, x.t, f.p));
  const Eigen::Matrix<double, N, 4> closed_q = g * sp::point_jacobian_in_q(x.q, f.p);
  for (int i = 0; i < N; ++i) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(closed_q(i, k), jq[i * 4 + k], 1e-12) << "q " << i << " " << k;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g(i, k), jt[i * 3 + k], 1e-12) << "t " << i << " " << k;
  }
}

TEST(LoamFactors, ClosedFormJacobiansEqualAutodiff) {
  for (const double angle : {0.0, 0.3, 2.5}) {
    const Pose7 x(Quaterniond(Eigen::AngleAxisd(angle, Vector3d(1, 2, 3).normalized())), {0.4, -0.2, 0.1});
    expect_closed_form_equals_autodiff<3>(sp::PointToLineFactor{{3, 1, -1}, {2, 0, 0}, {2.5, 1, 0.2}}, x);
    expect_closed_form_equals_autodiff<1>(sp::PointToPlaneFactor({4, -1, 0.5}, {1, 1, 0}, {2, 1, 0.1}, {1, 2, -0.1}), x);
    expect_closed_form_equals_autodiff<1>(
        sp::PointToPlaneNormalFactor{{-7, 12, 0.5}, Vector3d(1, 1, 1).normalized(), 0.7}, x);
  }
  // A quaternion off the unit sphere (between the manifold's steps the coefficients are what Ceres holds).
  Pose7 y(Quaterniond(Eigen::AngleAxisd(0.7, Vector3d::UnitZ())), {1, 2, 3});
  for (double& c : y.q) c *= 1.01;
  expect_closed_form_equals_autodiff<3>(sp::PointToLineFactor{{3, 1, -1}, {2, 0, 0}, {2.5, 1, 0.2}}, y);
}

TEST(LoamFactors, PlaneJacobianInTranslationIsTheNormal) {
  const Vector3d n = Vector3d(0.2, -0.5, 1).normalized();
  ceres::AutoDiffCostFunction<sp::PointToPlaneNormalFactor, 1, 4, 3> cost(
      new sp::PointToPlaneNormalFactor{{1, 2, 3}, n, 0.3});
  const Pose7 x;
  double r, jq[4], jt[3];
  const double* params[2] = {x.q, x.t};
  double* jac[2] = {jq, jt};
  ASSERT_TRUE(cost.Evaluate(params, &r, jac));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(jt[i], n[i], 1e-12);
}

TEST(LoamPoseProblem, RecoversAPoseFromThreePlanesAndALine) {
  // Points on the planes x = 0, y = 0, z = 0 of the reference frame, seen from a displaced frame.
  const Quaterniond q_true(Eigen::AngleAxisd(0.05, Vector3d(0.3, -0.2, 1).normalized()));
  const Vector3d t_true(0.3, -0.2, 0.1);
  Quaterniond q = Quaterniond::Identity();
  Vector3d t = Vector3d::Zero();
  sp::SolverConfig cfg;
  cfg.max_iterations = 20;
  sp::PoseProblem problem(q, t, cfg);
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 12; ++k) {
      Vector3d ref(1.0 + (k % 4), 2.0 - (k / 4), 0.5 * k);  // spread on the plane
      ref[a] = 0;
      const Vector3d curr = q_true.inverse() * (ref - t_true);
      problem.add_point_to_plane(curr, Vector3d::Unit(a), 0.0);
    }
  }
  EXPECT_EQ(problem.residual_blocks(), 36u);
  const sp::SolveReport report = problem.solve();
  EXPECT_TRUE(report.usable);
  EXPECT_LT(report.final_cost, report.initial_cost);
  EXPECT_NEAR(q.norm(), 1.0, 1e-9);  // stays on the manifold
  EXPECT_LT((t - t_true).norm(), 1e-4);
  EXPECT_LT(q.angularDistance(q_true), 1e-4);
}

// LeGO-LOAM's two steps (sp::MotionSubspace): the tilt step moves only the rotation about the sensor's
// horizontal axes and the height, the level step only the heading and the horizontal position; taken in
// turns on the planes of the test above they reach the pose that one 6-DoF solve reaches.
TEST(LoamPoseProblem, TheTiltAndLevelStepsMoveOnlyTheirPartOfThePose) {
  const Quaterniond q_true(Eigen::AngleAxisd(0.05, Vector3d(0.3, -0.2, 1).normalized()));
  const Vector3d t_true(0.3, -0.2, 0.1);
  sp::SolverConfig cfg;
  cfg.max_iterations = 20;
  const auto add_planes = [&](sp::PoseProblem& problem) {
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 12; ++k) {
        Vector3d ref(1.0 + (k % 4), 2.0 - (k / 4), 0.5 * k);
        ref[a] = 0;
        problem.add_point_to_plane(q_true.inverse() * (ref - t_true), Vector3d::Unit(a), 0.0);
      }
  };
  const auto solve_in = [&](Quaterniond& q, Vector3d& t, const sp::MotionSubspace& part) {
    sp::PoseProblem problem(q, t, cfg, &part);
    add_planes(problem);
    EXPECT_TRUE(problem.solve().usable);
  };
  // A start tilted and turned: R's columns are the sensor's axes in the world.
  Quaterniond q(Eigen::AngleAxisd(0.03, Vector3d(1, 0.5, 0).normalized()) * Eigen::AngleAxisd(-0.1, Vector3d::UnitZ()));
  Vector3d t(0.1, 0.1, -0.1);
  for (int turn = 0; turn < 60; ++turn) {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Vector3d t_before = t;
    solve_in(q, t, sp::MotionSubspace::tilt(R));
    // The tilt step: the rotation moved about R's horizontal axes (its iterations compose such rotations,
    // whose product turns about the up axis only to second order), the translation along R's up axis only.
    const Eigen::AngleAxisd moved_tilt(q * Quaterniond(R).inverse());
    if (moved_tilt.angle() > 1e-12) {
      EXPECT_LT(std::abs(moved_tilt.axis().dot(R.col(2))), 0.01);
    }
    EXPECT_NEAR((t - t_before).dot(R.col(0)), 0.0, 1e-12);
    EXPECT_NEAR((t - t_before).dot(R.col(1)), 0.0, 1e-12);
    const Eigen::Matrix3d R_tilted = q.toRotationMatrix();
    const Vector3d t_tilted = t;
    solve_in(q, t, sp::MotionSubspace::level(R_tilted));
    // The level step: the up axis and the height along it as the tilt step left them.
    EXPECT_LT((q.toRotationMatrix().col(2) - R_tilted.col(2)).norm(), 1e-9);
    EXPECT_NEAR((t - t_tilted).dot(R_tilted.col(2)), 0.0, 1e-12);
    EXPECT_NEAR(q.norm(), 1.0, 1e-9);
  }
  EXPECT_LT((t - t_true).norm(), 1e-4);
  EXPECT_LT(q.angularDistance(q_true), 1e-4);
}

TEST(LoamPoseProblem, NoResidualLeavesThePose) {
  Quaterniond q(Eigen::AngleAxisd(0.2, Vector3d::UnitZ()));
  Vector3d t(1, 2, 3);
  sp::PoseProblem problem(q, t, sp::SolverConfig{});
  EXPECT_FALSE(problem.solve().usable);
  EXPECT_NEAR(t.x(), 1.0, 0);
}

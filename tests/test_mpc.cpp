// MPC on groups (control/mpc.hpp): on a linear system it is the finite-horizon LQR computed here
// by the Riccati recursion; its constraints hold; the SQP ends at a local optimum of the
// nonlinear cost; on the unicycle it tracks a figure-eight with bounded speed and turn rate better
// than the geometric tracker; the quadrotor goes to hover; bad problems get a clear status and a
// finite input; after the first solve, solves do not allocate.
#include <gtest/gtest.h>

#include <cmath>
#include <liekit/control/models.hpp>
#include <liekit/control/mpc.hpp>
#include <liekit/control/pd.hpp>
#include <numbers>
#include <random>
#include <vector>

#include "allocation_count.hpp"
#include "control_scenarios.hpp"

namespace test_mpc {

using namespace liekit;
using namespace liekit::control;
constexpr double kPi = std::numbers::pi;

// x = (position, velocity), u = acceleration.  RK4 is exact on it (the motion under a held input
// is quadratic in t), so the MPC's prediction is the exact zero-order-hold discretization.
struct DoubleIntegrator {
  using Group = Rnd<2>;
  static constexpr int NU = 1;
  using Input = Eigen::Matrix<double, 1, 1>;
  template <class X, class U>
  typename X::Tangent operator()(double, const X& x, const U& u) const {
    return typename X::Tangent(x.coeffs()(1), u(0));
  }
};

template <class Model>
MpcSettings<Model> tight(MpcSettings<Model> s) {
  s.qp.eps_abs = s.qp.eps_rel = 1e-9;
  s.qp.max_iter = 20000;
  return s;
}

// The finite-horizon LQR by the backward Riccati recursion on the exact discretization
// A = [1 h; 0 1], B = [h^2/2; h]: u_k = -K_k x_k, with the cost of mpc.hpp (states 1..N).
TEST(Mpc, LinearSystemEqualsFiniteHorizonLqr) {
  using Model = DoubleIntegrator;
  MpcSettings<Model> s;
  s.horizon = 25;
  s.dt = 0.1;
  s.Q = Eigen::Vector2d(2.0, 0.5).asDiagonal();
  s.Qf = 10 * s.Q;
  s.R(0, 0) = 0.3;
  Mpc<Model> mpc(Model{}, tight(s));
  const double h = s.dt;
  Eigen::Matrix2d A;
  A << 1, h, 0, 1;
  const Eigen::Vector2d B(h * h / 2, h);
  std::vector<Eigen::RowVector2d> K(s.horizon);
  Eigen::Matrix2d P = s.Qf;
  for (int k = s.horizon - 1; k >= 0; --k) {
    const double denom = s.R(0, 0) + B.dot(P * B);
    K[k] = (B.transpose() * P * A) / denom;
    P = (k > 0 ? s.Q : Eigen::Matrix2d::Zero()) + A.transpose() * P * (A - B * K[k]);
  }
  const std::vector<Rnd<2>> x_ref(s.horizon + 1, Rnd<2>::Identity());
  const std::vector<Model::Input> u_ref(s.horizon, Model::Input::Zero());
  const Rnd<2> x0 = Rnd<2>::from_vector(Eigen::Vector2d(1.5, -0.7));
  mpc.solve(0.0, x0, x_ref, u_ref);
  EXPECT_EQ(mpc.info().status, MpcStatus::Solved) << to_string(mpc.info().status);
  Eigen::Vector2d x = x0.coeffs();
  for (int k = 0; k < s.horizon; ++k) {
    const double u = -K[k] * x;
    // QP tolerance 1e-9 on residuals of inputs of size ~1: 1e-6 on the inputs.
    EXPECT_NEAR(mpc.plan()[k](0), u, 1e-6) << k;
    x = A * x + B * u;
    EXPECT_LT((mpc.predicted()[k + 1].coeffs() - x).norm(), 1e-6) << k;
  }
}

// Input box |u| <= 1 and the state row |v| <= 0.8 (X (-) X_d = X for the zero reference) hold at
// the solution, and both are active, so the check is not vacuous.  1e-6: the QP tolerance.
TEST(Mpc, ConstraintsHoldAtTheSolution) {
  using Model = DoubleIntegrator;
  MpcSettings<Model> s;
  s.horizon = 40;
  s.dt = 0.1;
  s.Q = Eigen::Vector2d(1.0, 0.1).asDiagonal();
  s.Qf = s.Q;
  s.R(0, 0) = 0.01;
  s.u_min(0) = -1;
  s.u_max(0) = 1;
  s.state_rows.resize(1, 2);
  s.state_rows << 0, 1;
  s.state_lo.setConstant(1, -0.8);
  s.state_hi.setConstant(1, 0.8);
  Mpc<Model> mpc(Model{}, tight(s));
  const std::vector<Rnd<2>> x_ref(s.horizon + 1, Rnd<2>::Identity());
  const std::vector<Model::Input> u_ref(s.horizon, Model::Input::Zero());
  mpc.solve(0.0, Rnd<2>::from_vector(Eigen::Vector2d(4, 0)), x_ref, u_ref);
  ASSERT_EQ(mpc.info().status, MpcStatus::Solved) << to_string(mpc.info().status);
  double u_peak = 0, v_peak = 0;
  for (int k = 0; k < s.horizon; ++k) {
    u_peak = std::max(u_peak, std::abs(mpc.plan()[k](0)));
    v_peak = std::max(v_peak, std::abs(mpc.predicted()[k + 1].coeffs()(1)));
  }
  EXPECT_LE(u_peak, 1 + 1e-6);
  EXPECT_LE(v_peak, 0.8 + 1e-6);
  EXPECT_GT(u_peak, 1 - 1e-6);
  EXPECT_GT(v_peak, 0.8 - 1e-6);
}

using scenarios::FigureEight;
using scenarios::vehicle_settings;

// One lap from 0.5 m and 30 degrees off the path, control at 10 Hz, the plant by RK4 at 100 Hz;
// position errors after the first 5 s.  The reference's peak speed a w sqrt(2) ~ 0.89 and turn rate
// stay inside the bounds.
TEST(Mpc, UnicycleFigureEightBeatsTheGeometricTracker) {
  const FigureEight path;
  const auto s = vehicle_settings();
  Mpc<Unicycle> mpc(Unicycle{}, s);
  const SE2d start = path.pose(0) * SE2d::exp(Eigen::Vector3d(-0.3, 0.4, kPi / 6));
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> u_ref;
  auto lap = [&](auto&& controller) {
    SE2d x = start;
    double sum = 0;
    int n = 0, solved = 0;
    for (int k = 0; k < 200; ++k) {
      const double t = k * s.dt;
      const Eigen::Vector2d u = controller(t, x, solved);
      EXPECT_TRUE(u.allFinite());
      EXPECT_TRUE((u.array() <= s.u_max.array() + 1e-9).all() &&
                  (u.array() >= s.u_min.array() - 1e-9).all());
      x = ode::integrate<ode::RKMK4>([&](double tt, const auto& y) { return Unicycle{}(tt, y, u); },
                                     t, x, t + s.dt, 10);
      if (t >= 5) {  // after the transient of the initial offset
        sum += (x.translation() - path.p(t + s.dt)).squaredNorm();
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  const double rms_mpc = lap([&](double t, const SE2d& x, int& solved) {
    path.references(t, s.horizon, s.dt, x_ref, u_ref);
    const Eigen::Vector2d u = mpc.solve(t, x, x_ref, u_ref);
    EXPECT_NE(mpc.info().status, MpcStatus::Infeasible);
    solved += mpc.info().status == MpcStatus::Solved;
    return u;
  });
  const double rms_geo = lap([&](double t, const SE2d& x, int&) {
    return scenarios::unicycle_tracker(x, path.pose(t), path.input(t), s);
  });
  // measured: 3e-4 m against 6e-3 m
  EXPECT_LT(rms_mpc, 0.2 * rms_geo);
  EXPECT_LT(rms_mpc, 2e-3);
  RecordProperty("rms_mpc", std::to_string(rms_mpc));
  RecordProperty("rms_geometric", std::to_string(rms_geo));
}

// The car-like vehicle (kinematic bicycle, wheelbase 0.3 m, steering within 0.7 rad) follows the
// same figure-eight: its reference steering is atan(L kappa), kappa = turn rate / speed (up to
// 0.6 rad here).  After the first 5 s the position error stays below 5 mm (measured 5e-4) and
// every input within its bounds.
TEST(Mpc, CarFollowsTheFigureEight) {
  const FigureEight path;
  const Car car{0.3};
  auto s = vehicle_settings<Car>();
  s.u_min(1) = -0.7;  // the steering angle
  s.u_max(1) = 0.7;
  Mpc<Car> mpc(car, s);
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> turn_ref, u_ref(s.horizon);
  SE2d x = path.pose(0) * SE2d::exp(Eigen::Vector3d(-0.2, 0.2, 0.3));
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = k * s.dt;
    path.references(t, s.horizon, s.dt, x_ref, turn_ref);
    for (int i = 0; i < s.horizon; ++i)
      u_ref[i] = {turn_ref[i](0), std::atan(car.wheelbase * turn_ref[i](1) / turn_ref[i](0))};
    const Eigen::Vector2d u = mpc.solve(t, x, x_ref, u_ref);
    ASSERT_TRUE(u.allFinite());
    EXPECT_TRUE((u.array() <= s.u_max.array() + 1e-9).all() &&
                (u.array() >= s.u_min.array() - 1e-9).all());
    x = mpc.step(t, x, u);
    if (t >= 5) worst = std::max(worst, (x.translation() - path.p(t + s.dt)).norm());
  }
  EXPECT_LT(worst, 5e-3);
  RecordProperty("car_worst_error", std::to_string(worst));
}

// At a solved plan the nonlinear cost (rollouts, not the QP's model) does not fall along random
// input perturbations of size 1e-2 either way: a local minimum (the SQP's last step, 1e-8, is far
// below what the eps^2 |H| ~ 1e-5 curvature gain needs).  The SQP is Gauss-Newton: it converges
// linearly, fast for small residuals as here (~1e-3 a step), slowly for large ones
// (docs/control.md).
TEST(Mpc, SqpEndsAtALocalOptimum) {
  const FigureEight path;
  auto s = tight(vehicle_settings());
  s.u_min = Eigen::Vector2d::Constant(-10);
  s.u_max = Eigen::Vector2d::Constant(10);
  s.max_sqp_iterations = 30;
  s.sqp_tolerance = 1e-8;
  Mpc<Unicycle> mpc(Unicycle{}, s);
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> u_ref;
  path.references(1.0, s.horizon, s.dt, x_ref, u_ref);
  const SE2d x0 = path.pose(1.0) * SE2d::exp(Eigen::Vector3d(0.1, -0.1, 0.2));
  mpc.solve(1.0, x0, x_ref, u_ref);
  ASSERT_EQ(mpc.info().status, MpcStatus::Solved)
      << to_string(mpc.info().status) << " step " << mpc.info().step_norm << " it "
      << mpc.info().sqp_iterations << " qp " << to_string(mpc.info().qp_status);
  const std::vector<Eigen::Vector2d> plan = mpc.plan();
  const double c0 = mpc.cost(1.0, x0, x_ref, u_ref, plan);
  std::mt19937 rng(2);
  std::normal_distribution<double> n;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> dir(plan.size());
    double norm = 0;
    for (auto& d : dir) {
      d = Eigen::Vector2d(n(rng), n(rng));
      norm += d.squaredNorm();
    }
    for (const double sign : {1e-2, -1e-2}) {
      std::vector<Eigen::Vector2d> u = plan;
      for (std::size_t k = 0; k < u.size(); ++k) u[k] += sign / std::sqrt(norm) * dir[k];
      EXPECT_GE(mpc.cost(1.0, x0, x_ref, u_ref, u), c0) << trial;
    }
  }
}

// A time budget already spent after the first SQP iteration: that iteration runs (its QP stopped by
// the time limit), no second one does, and the input is finite.  Asserts statuses and counts, not
// durations.
TEST(Mpc, TimeBudgetStopsTheSqp) {
  const FigureEight path;
  auto s = vehicle_settings();
  s.max_sqp_iterations = 50;
  s.sqp_tolerance = 0;
  s.time_budget = 1e-9;
  Mpc<Unicycle> mpc(Unicycle{}, s);
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> u_ref;
  path.references(0.0, s.horizon, s.dt, x_ref, u_ref);
  const Eigen::Vector2d u =
      mpc.solve(0.0, path.pose(0) * SE2d::exp(Eigen::Vector3d(0.3, 0.3, 0.3)), x_ref, u_ref);
  EXPECT_TRUE(u.allFinite());
  EXPECT_EQ(mpc.info().sqp_iterations, 1);
  EXPECT_EQ(mpc.info().status, MpcStatus::NotConverged) << to_string(mpc.info().status);
  EXPECT_EQ(mpc.info().qp_status, optim::QpStatus::TimeLimit) << to_string(mpc.info().qp_status);
}

// Warm starts: along a closed loop each solve, started from the shifted previous plan and duals,
// takes fewer QP iterations in total than a cold solver at the same states (a count, not a time).
TEST(Mpc, WarmStartTakesFewerQpIterations) {
  const FigureEight path;
  const auto s = vehicle_settings();
  Mpc<Unicycle> warm(Unicycle{}, s);
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> u_ref;
  SE2d x = path.pose(0) * SE2d::exp(Eigen::Vector3d(0.1, 0.2, 0.2));
  int iters_warm = 0, iters_cold = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = k * s.dt;
    path.references(t, s.horizon, s.dt, x_ref, u_ref);
    Mpc<Unicycle> cold(Unicycle{}, s);
    cold.solve(t, x, x_ref, u_ref);
    const Eigen::Vector2d u = warm.solve(t, x, x_ref, u_ref);
    if (k > 0) {
      iters_warm += warm.info().qp_iterations;
      iters_cold += cold.info().qp_iterations;
    }
    x = warm.step(t, x, u);
  }
  EXPECT_LT(iters_warm, iters_cold);
  RecordProperty("qp_iterations_warm", iters_warm);
  RecordProperty("qp_iterations_cold", iters_cold);
}

// After the first (cold) solve, warm-started solves along a closed loop do not touch the heap,
// with every part of the QP in use: input rows (v + w <= 2) and state rows (heading error within
// 0.5 rad), polishing and adaptive rho (both refactor), several SQP iterations a solve.  The
// counter is first shown to see an allocation.
TEST(Mpc, WarmSolvesDoNotAllocate) {
  const FigureEight path;
  auto s = vehicle_settings();
  s.qp.polish = true;
  s.input_rows.resize(1, 2);
  s.input_rows << 1, 1;
  s.input_lo.setConstant(1, -2.0);
  s.input_hi.setConstant(1, 2.0);
  s.state_rows.resize(1, 3);
  s.state_rows << 0, 0, 1;
  s.state_lo.setConstant(1, -0.5);
  s.state_hi.setConstant(1, 0.5);
  Mpc<Unicycle> mpc(Unicycle{}, s);
  {
    static void* volatile sink;
    const liekit_test::CountAllocations counter;
    std::vector<double> v(static_cast<std::size_t>(s.horizon));
    sink = v.data();
    const long seen = counter.count();
    EXPECT_GE(seen, 1) << "the counter does not see allocations";
    EXPECT_TRUE(sink != nullptr);
  }
  std::vector<SE2d> x_ref;
  std::vector<Eigen::Vector2d> u_ref;
  SE2d x = path.pose(0) * SE2d::exp(Eigen::Vector3d(-0.2, 0.3, 0.3));
  int sqp_iterations = 0;
  for (int k = 0; k < 12; ++k) {
    const double t = k * s.dt;
    path.references(t, s.horizon, s.dt, x_ref, u_ref);
    Eigen::Vector2d u;
    if (k == 0) {
      u = mpc.solve(t, x, x_ref, u_ref);  // cold: sizes everything
    } else {
      long allocations = 0;
      {
        const liekit_test::CountAllocations counter;
        u = mpc.solve(t, x, x_ref, u_ref);
        allocations = counter.count();
      }
      EXPECT_EQ(allocations, 0) << "solve " << k;
    }
    const MpcStatus status = mpc.info().status;
    EXPECT_TRUE(status == MpcStatus::Solved || status == MpcStatus::NotConverged)
        << k << ": " << to_string(status);
    sqp_iterations += mpc.info().sqp_iterations;
    x = mpc.step(t, x, u);
  }
  EXPECT_GT(sqp_iterations, 12);  // some solves take more than one SQP iteration
}

// The quadrotor (12 states, 4 inputs) from 1 m off and tilted by 0.3 rad goes to hover within
// bounds 0 <= f <= 2 m g, |M| <= 0.5 N m; 4 s of closed loop at 20 Hz.
TEST(Mpc, QuadrotorGoesToHover) {
  const Quadrotor quad;
  const auto s = scenarios::quadrotor_settings(quad);
  Mpc<Quadrotor> mpc(quad, s);
  const std::vector<Quadrotor::Group> x_ref(s.horizon + 1, Quadrotor::Group::Identity());
  const std::vector<Eigen::Vector4d> u_ref(s.horizon, quad.hover());
  auto x = scenarios::quadrotor_start();
  for (int k = 0; k < 80; ++k) {
    const Eigen::Vector4d u = mpc.solve(k * s.dt, x, x_ref, u_ref);
    ASSERT_TRUE(u.allFinite());
    EXPECT_NE(mpc.info().status, MpcStatus::Infeasible);
    EXPECT_TRUE((u.array() <= s.u_max.array() + 1e-9).all() &&
                (u.array() >= s.u_min.array() - 1e-9).all());
    x = mpc.step(k * s.dt, x, u);
  }
  EXPECT_LT(x.get<0>().translation().norm(), 0.05);
  EXPECT_LT(x.get<0>().so3().log().norm(), 0.05);
}

// A state row that no input can meet (|x| <= 0.1 at every stage from x = 4 with |u| <= 1):
// Infeasible and a finite input; NaN in x0, a short reference or an indefinite weight:
// InvalidInput and a finite input.
TEST(Mpc, BadProblemsGetAClearStatus) {
  using Model = DoubleIntegrator;
  MpcSettings<Model> s;
  s.horizon = 10;
  s.dt = 0.1;
  s.u_min(0) = -1;
  s.u_max(0) = 1;
  s.state_rows.resize(1, 2);
  s.state_rows << 1, 0;
  s.state_lo.setConstant(1, -0.1);
  s.state_hi.setConstant(1, 0.1);
  const std::vector<Rnd<2>> x_ref(s.horizon + 1, Rnd<2>::Identity());
  const std::vector<Model::Input> u_ref(s.horizon, Model::Input::Zero());
  Mpc<Model> mpc(Model{}, s);
  const auto u = mpc.solve(0.0, Rnd<2>::from_vector(Eigen::Vector2d(4, 0)), x_ref, u_ref);
  EXPECT_EQ(mpc.info().status, MpcStatus::Infeasible) << to_string(mpc.info().status);
  EXPECT_TRUE(u.allFinite());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto v = mpc.solve(0.1, Rnd<2>::from_vector(Eigen::Vector2d(nan, 0)), x_ref, u_ref);
  EXPECT_EQ(mpc.info().status, MpcStatus::InvalidInput);
  EXPECT_TRUE(v.allFinite());
  // a reference of the wrong length
  const std::vector<Rnd<2>> short_ref(3, Rnd<2>::Identity());
  EXPECT_TRUE(mpc.solve(0.2, Rnd<2>::Identity(), short_ref, u_ref).allFinite());
  EXPECT_EQ(mpc.info().status, MpcStatus::InvalidInput);
  // a state weight that is not positive semidefinite
  MpcSettings<Model> indefinite = s;
  indefinite.Q(1, 1) = -0.5;
  Mpc<Model> bad(Model{}, indefinite);
  EXPECT_TRUE(bad.solve(0.0, Rnd<2>::Identity(), x_ref, u_ref).allFinite());
  EXPECT_EQ(bad.info().status, MpcStatus::InvalidInput);
}

}  // namespace test_mpc

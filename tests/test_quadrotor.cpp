// control/quadrotor.hpp: Lee's geometric controller on the Quadrotor model.  The commanded
// attitude's rate and acceleration against central differences along the closed loop; hover
// from a tilted, offset start; a helix and a figure-eight with analytic derivatives; a cubic
// B-spline reference; a constant disturbance force; the degenerate and NaN cases.
#include <gtest/gtest.h>

#include <cmath>
#include <liekit/control/quadrotor.hpp>
#include <liekit/ode.hpp>
#include <liekit/spline/bspline.hpp>
#include <limits>
#include <vector>

namespace test_quadrotor {

using namespace liekit;
using namespace liekit::control;
using Vec3 = Eigen::Vector3d;
using State = Quadrotor::Group;

State make_state(const Vec3& p, const SO3d& R, const Vec3& v, const Vec3& w) {
  return State::from_parts(SE3d::from_parts(R, p), R3d::from_vector(v), R3d::from_vector(w));
}
Vec3 position(const State& x) {
  return x.get<0>().translation();
}

// The model with an extra constant world-frame force d on the body.
struct DisturbedQuadrotor {
  Quadrotor quad;
  Vec3 force = Vec3::Zero();
  State::Tangent operator()(double t, const State& x, const Quadrotor::Input& u) const {
    State::Tangent d = quad(t, x, u);
    d.segment<3>(6) += force / quad.mass;
    return d;
  }
};

// Zero-order hold at h: (f, M) computed at t_k and applied over [t_k, t_k + h].  observer(t, x,
// u, errors) sees every sample.
template <class Ref, class Obs>
State simulate(const DisturbedQuadrotor& plant, const LeeQuadrotor& ctrl, const Ref& ref, State x,
               double T, double h, Obs&& observer) {
  const int n = static_cast<int>(std::lround(T / h));
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    QuadrotorErrors e;
    const Quadrotor::Input u = ctrl.input(x, ref(t), &e);
    observer(t, x, u, e);
    x = ode::step<ode::RKMK4>([&](double s, const State& y) { return plant(s, y, u); }, t, x, h);
  }
  return x;
}

// A helix of radius r and angular rate om climbing at c, yaw following the angle.
struct Helix {
  double r = 2.0, om = 1.0, c = 0.5;
  QuadrotorReference operator()(double t) const {
    const double s = std::sin(om * t), co = std::cos(om * t), w2 = om * om;
    QuadrotorReference q;
    q.x = Vec3(r * co, r * s, 1 + c * t);
    q.v = Vec3(-r * om * s, r * om * co, c);
    q.a = Vec3(-r * w2 * co, -r * w2 * s, 0);
    q.jerk = Vec3(r * w2 * om * s, -r * w2 * om * co, 0);
    q.snap = Vec3(r * w2 * w2 * co, r * w2 * w2 * s, 0);
    q.with_yaw(om * t, om, 0);
    return q;
  }
};

// A figure-eight x = (A sin(om t), B sin(2 om t), 1 + C sin(om t)), fixed yaw.
struct FigureEight {
  double A = 2.0, B = 1.0, C = 0.3, om = 1.2;
  QuadrotorReference operator()(double t) const {
    QuadrotorReference q;
    const double s1 = std::sin(om * t), c1 = std::cos(om * t);
    const double s2 = std::sin(2 * om * t), c2 = std::cos(2 * om * t);
    const double w = om, w2 = 2 * om;
    q.x = Vec3(A * s1, B * s2, 1 + C * s1);
    q.v = Vec3(A * w * c1, B * w2 * c2, C * w * c1);
    q.a = -Vec3(A * w * w * s1, B * w2 * w2 * s2, C * w * w * s1);
    q.jerk = -Vec3(A * w * w * w * c1, B * w2 * w2 * w2 * c2, C * w * w * w * c1);
    q.snap = Vec3(A * std::pow(w, 4) * s1, B * std::pow(w2, 4) * s2, C * std::pow(w, 4) * s1);
    q.with_yaw(0.4);
    return q;
  }
};

// The analytic reference derivatives above against central differences (h = 1e-4: truncation
// h^2 |x^(5)| / 6 ~ 1e-8 for these amplitudes and rates; 1e-6 relative leaves margin).
template <class Ref>
void check_reference_derivatives(const Ref& ref) {
  const double h = 1e-4, tol = 1e-6;
  for (double t = 0.1; t < 6; t += 0.7) {
    const QuadrotorReference m = ref(t - h), p = ref(t + h), q = ref(t);
    EXPECT_LT(((p.x - m.x) / (2 * h) - q.v).norm(), tol * (1 + q.v.norm()));
    EXPECT_LT(((p.v - m.v) / (2 * h) - q.a).norm(), tol * (1 + q.a.norm()));
    EXPECT_LT(((p.a - m.a) / (2 * h) - q.jerk).norm(), tol * (1 + q.jerk.norm()));
    EXPECT_LT(((p.jerk - m.jerk) / (2 * h) - q.snap).norm(), tol * (1 + q.snap.norm()));
    EXPECT_LT(((p.b1 - m.b1) / (2 * h) - q.db1).norm(), tol);
    EXPECT_LT(((p.db1 - m.db1) / (2 * h) - q.ddb1).norm(), tol);
  }
}

TEST(LeeQuadrotor, TestReferencesHaveConsistentDerivatives) {
  check_reference_derivatives(Helix{});
  check_reference_derivatives(FigureEight{});
}

// W_d and dW_d are exact derivatives of the commanded attitude R_d(x(t), ref(t)) along the
// continuous closed loop (the controller inside the right-hand side): against central
// differences of R_d and W_d from one RKMK4 step back and forth.  h = 3e-5: truncation
// h^2 |d^3 W_d| / 6 with |dW_d| up to 30 rad/s^2 in the first, violent second (measured worst
// 4e-7 relative), rounding ~1e-15 |W_d| / h ~ 1e-10; bound 1e-5 relative to 1 + |value|.  This
// checks the derivatives of F, of the normalizations and of the heading, and that the "current
// acceleration" is the model's.
TEST(LeeQuadrotor, CommandedRateAndAccelerationAreExactDerivatives) {
  const Quadrotor quad;
  const LeeQuadrotor ctrl = LeeQuadrotor::for_model(quad);
  const Helix ref;
  auto f = [&](double t, const State& x) { return quad(t, x, ctrl.input(x, ref(t))); };
  auto commanded = [&](double t, const State& x) {
    QuadrotorErrors e;
    ctrl.input(x, ref(t), &e);
    return e;
  };
  State x = make_state(Vec3(2.5, -0.5, 0.5), SO3d::exp(Vec3(0.3, -0.2, 0.4)), Vec3(0.5, 1, 0),
                       Vec3(0.5, -0.5, 1.0));
  const double h = 3e-5, tol = 1e-5;
  double largest_dw = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.1 * k;
    const State xm = ode::step<ode::RKMK4>(f, t, x, -h), xp = ode::step<ode::RKMK4>(f, t, x, h);
    const QuadrotorErrors em = commanded(t - h, xm), ep = commanded(t + h, xp), e = commanded(t, x);
    const Vec3 w_num = (em.R_d.inverse() * ep.R_d).log() / (2 * h);
    const Vec3 dw_num = (ep.w_d - em.w_d) / (2 * h);
    EXPECT_LT((w_num - e.w_d).norm(), tol * (1 + e.w_d.norm())) << "t = " << t;
    EXPECT_LT((dw_num - e.dw_d).norm(), tol * (1 + e.dw_d.norm())) << "t = " << t;
    largest_dw = std::max(largest_dw, e.dw_d.norm());
    x = ode::integrate<ode::RKMK4>(f, t, x, t + 0.1, 100);
  }
  EXPECT_GT(largest_dw, 1.0);  // the check saw a real angular acceleration
}

// Hover at (0, 0, 1) with yaw 0.3 from 1.9 m away, tilted 34 degrees, moving and spinning.
// The position loop's slowest rate is k_v / 2m = 2.8/s, so after 10 s the errors are ~e^-20
// of the initial ones; 1e-5 m, 1e-5 rad.  The thrust stays positive throughout.
TEST(LeeQuadrotor, HoversFromATiltedOffsetStart) {
  DisturbedQuadrotor plant;
  const LeeQuadrotor ctrl = LeeQuadrotor::for_model(plant.quad);
  QuadrotorReference target;
  target.x = Vec3(0, 0, 1);
  target.with_yaw(0.3);
  auto ref = [&](double) { return target; };
  const State x0 = make_state(Vec3(1.5, -1.0, 0.0), SO3d::exp(Vec3(0.5, 0.3, 0.0)),
                              Vec3(0.5, 0.0, 0.5), Vec3(1.0, -1.0, 0.5));
  double min_thrust = 1e9;
  const State x =
      simulate(plant, ctrl, ref, x0, 10.0, 1e-3,
               [&](double, const State&, const Quadrotor::Input& u, const QuadrotorErrors&) {
                 min_thrust = std::min(min_thrust, u(0));
               });
  EXPECT_GT(min_thrust, 0.0);
  EXPECT_LT((position(x) - target.x).norm(), 1e-5);
  EXPECT_LT(x.get<1>().coeffs().norm(), 1e-5);
  const SO3d level = SO3d::exp(Vec3(0, 0, 0.3));
  EXPECT_LT((level.inverse() * x.get<0>().so3()).log().norm(), 1e-5);
}

// A reference with analytic derivatives up to snap, from an offset start at rest; returns the
// largest position error after the transient (t > 6 s) and checks the thrust stays positive.
// The loop itself converges exponentially (~e^-17 of the initial 1.5 m by 6 s); what remains
// is the zero-order hold at h, an O(h) error.
template <class Ref>
double tracking_error(const Ref& ref, const State& x0, double h) {
  DisturbedQuadrotor plant;
  const LeeQuadrotor ctrl = LeeQuadrotor::for_model(plant.quad);
  double worst = 0, min_thrust = 1e9;
  simulate(plant, ctrl, ref, x0, 12.0, h,
           [&](double t, const State& x, const Quadrotor::Input& u, const QuadrotorErrors&) {
             min_thrust = std::min(min_thrust, u(0));
             if (t > 6.0) worst = std::max(worst, (position(x) - ref(t).x).norm());
           });
  EXPECT_GT(min_thrust, 0.0);
  return worst;
}

// The helix turns at a constant rate, so the hold's lag is nearly constant and the loop absorbs
// it: measured 1e-7 m at h = 1 ms; bound 1e-5.
TEST(LeeQuadrotor, TracksAHelix) {
  EXPECT_LT(
      tracking_error(Helix{},
                     make_state(Vec3(1.0, 0.5, 0.0), SO3d::Identity(), Vec3::Zero(), Vec3::Zero()),
                     1e-3),
      1e-5);
}

// The figure-eight's attitude rate varies (|W_d| up to 1.5 rad/s): measured 9e-5 m at
// h = 1 ms, bound 3e-4; halving h halves it (ratio 2 within 15%), so it is the hold and not a
// bias of the controller.
TEST(LeeQuadrotor, TracksAFigureEight) {
  const State x0 =
      make_state(Vec3(0.5, -0.5, 0.5), SO3d::exp(Vec3(0, 0, 2.0)), Vec3::Zero(), Vec3::Zero());
  const double e1 = tracking_error(FigureEight{}, x0, 1e-3);
  const double e2 = tracking_error(FigureEight{}, x0, 5e-4);
  EXPECT_LT(e1, 3e-4);
  EXPECT_NEAR(e1 / e2, 2.0, 0.3);
}

// A cubic B-spline on R3 through a handful of waypoints (each end tripled so the reference
// starts and ends at rest), with the spline's velocity, acceleration and jerk as feedforward;
// a cubic has no snap inside a segment, but its jerk jumps at the knots, which the feedforward
// cannot follow: each jump of j is a step in the force error.  From an exact start the error
// stays below 2 mm (measured 0.64 mm at a top speed of 1.5 m/s); the thrust stays positive.
TEST(LeeQuadrotor, TracksABSplineReference) {
  const std::vector<R3d> ctrl_pts = [] {
    std::vector<Vec3> w = {{0, 0, 1},    {0, 0, 1},  {0, 0, 1}, {2, 1, 1.5}, {3, -1, 2},
                           {1, -2, 1.5}, {-1, 0, 1}, {0, 0, 1}, {0, 0, 1},   {0, 0, 1}};
    std::vector<R3d> r;
    for (const Vec3& p : w) r.push_back(R3d::from_vector(p));
    return r;
  }();
  const spline::BSpline<3, R3d> spline(0.0, 1.5, ctrl_pts);
  auto ref = [&](double t) {
    R3d::Tangent vel, acc, jerk;
    QuadrotorReference q;
    q.x = spline.eval(t, &vel, &acc, &jerk).coeffs();
    q.v = vel;
    q.a = acc;
    q.jerk = jerk;
    return q;
  };
  DisturbedQuadrotor plant;
  const LeeQuadrotor ctrl = LeeQuadrotor::for_model(plant.quad);
  const double t0 = spline.t_min(), t1 = spline.t_max();
  const State x0 = make_state(ref(t0).x, SO3d::Identity(), Vec3::Zero(), Vec3::Zero());
  double worst = 0, min_thrust = 1e9, max_speed = 0;
  simulate(
      plant, ctrl, [&](double t) { return ref(t0 + t); }, x0, t1 - t0, 1e-3,
      [&](double t, const State& x, const Quadrotor::Input& u, const QuadrotorErrors&) {
        min_thrust = std::min(min_thrust, u(0));
        worst = std::max(worst, (position(x) - ref(t0 + t).x).norm());
        max_speed = std::max(max_speed, ref(t0 + t).v.norm());
      });
  EXPECT_GT(max_speed, 1.0);  // the reference really moves
  EXPECT_LT(worst, 2e-3);
  EXPECT_GT(min_thrust, 0.0);
}

// A constant force d (0.7 N, 7% of the weight) the controller does not know.  With the exact
// derivatives the model's acceleration is off by d/m, which commands a fictitious rate and a
// steady tilt: the error settles near |d| (1 + k_v k_W / k_R) / k_x (quadrotor.hpp; 1.49 |d| /
// k_x for the default gains, measured 1.49) and stays below it plus 10% margin.  With the
// reference-only derivatives the error settles where the PD position loop balances d, e_x -> d /
// k_x (no integral action), to 1e-3 relative by 15 s.
TEST(LeeQuadrotor, ConstantDisturbanceGivesBoundedError) {
  DisturbedQuadrotor plant;
  plant.force = Vec3(0.5, -0.3, 0.4);
  QuadrotorReference target;
  target.x = Vec3(0, 0, 1);
  auto ref = [&](double) { return target; };
  const State x0 = make_state(target.x, SO3d::Identity(), Vec3::Zero(), Vec3::Zero());
  for (const bool exact : {true, false}) {
    LeeQuadrotor ctrl = LeeQuadrotor::for_model(plant.quad);
    ctrl.exact_derivatives = exact;
    double worst = 0;
    const State x =
        simulate(plant, ctrl, ref, x0, 15.0, 1e-3,
                 [&](double, const State& y, const Quadrotor::Input&, const QuadrotorErrors&) {
                   worst = std::max(worst, (position(y) - target.x).norm());
                 });
    const Vec3 steady = plant.force / ctrl.k_x;
    if (exact) {
      EXPECT_LT(worst, 1.1 * steady.norm() * (1 + ctrl.k_v * ctrl.k_w / ctrl.k_r));
      EXPECT_GT(worst, 1.3 * steady.norm());  // the bias the header describes is real
    } else {
      EXPECT_LT(worst, 1.1 * steady.norm());
      EXPECT_LT((position(x) - target.x - steady).norm(), 1e-3 * steady.norm());
    }
  }
}

// The reference-only derivatives still track the helix once converged (the derivative terms
// of the errors vanish with the errors): measured 5e-9 m after 6 s, bound 1e-5.
TEST(LeeQuadrotor, ReferenceOnlyDerivativesTrackAHelix) {
  LeeQuadrotor ctrl;
  ctrl.exact_derivatives = false;
  DisturbedQuadrotor plant;
  const Helix ref;
  double worst = 0;
  simulate(plant, ctrl, ref,
           make_state(Vec3(1.0, 0.5, 0.0), SO3d::Identity(), Vec3::Zero(), Vec3::Zero()), 12.0,
           1e-3, [&](double t, const State& x, const Quadrotor::Input&, const QuadrotorErrors&) {
             if (t > 6.0) worst = std::max(worst, (position(x) - ref(t).x).norm());
           });
  EXPECT_LT(worst, 1e-5);
}

// Free fall commanded (F = 0) and a heading along the thrust: finite output, flagged; a NaN
// state gives NaN output.
TEST(LeeQuadrotor, DegenerateAndNanInputs) {
  const LeeQuadrotor ctrl;
  const State x =
      make_state(Vec3(0, 0, 1), SO3d::exp(Vec3(0.1, 0.2, 0.3)), Vec3::Zero(), Vec3(0.1, 0, 0));
  QuadrotorReference fall;
  fall.x = Vec3(0, 0, 1);
  fall.a = Vec3(0, 0, -ctrl.gravity);
  QuadrotorErrors e;
  const Quadrotor::Input u = ctrl.input(x, fall, &e);
  EXPECT_TRUE(e.degenerate_force);
  EXPECT_TRUE(u.allFinite());
  EXPECT_NEAR(u(0), 0.0, 1e-12);
  // b3d stays the current thrust axis: no tilt is commanded.
  EXPECT_LT((e.R_d.rotation_matrix().col(2) - x.get<0>().rotation_matrix().col(2)).norm(), 1e-12);

  QuadrotorReference up;
  up.x = Vec3(0, 0, 1);
  up.b1 = Vec3::UnitZ();
  const State level = make_state(Vec3(0, 0, 1), SO3d::Identity(), Vec3::Zero(), Vec3::Zero());
  const Quadrotor::Input v = ctrl.input(level, up, &e);
  EXPECT_TRUE(e.degenerate_heading);
  EXPECT_TRUE(v.allFinite());
  EXPECT_NEAR(v(0), ctrl.mass * ctrl.gravity, 1e-12);
  EXPECT_LT(v.tail<3>().norm(), 1e-12);  // keeps the current heading

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const State bad = make_state(Vec3(nan, 0, 1), SO3d::Identity(), Vec3::Zero(), Vec3::Zero());
  const Quadrotor::Input w = ctrl.input(bad, up, &e);
  EXPECT_TRUE(w.array().isNaN().any());
  QuadrotorReference nan_ref;
  nan_ref.jerk(1) = nan;
  EXPECT_TRUE(ctrl.input(level, nan_ref).array().isNaN().any());
}

}  // namespace test_quadrotor

// control/attitude.hpp: the error functions and their derivatives against central differences
// along simulated trajectories, the closed-loop error dynamics (15.20)/(15.35), convergence
// (almost global for Lee, random starts for both), the Lyapunov functions under the gain
// conditions, and tracking of a rotating reference with a time-varying axis, where a controller
// that takes the reference's body rate for a world rate fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <liekit/control/attitude.hpp>
#include <liekit/ode.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <type_traits>
#include <utility>

namespace test_attitude_control {

using namespace liekit;
using namespace liekit::control;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using State = RigidBody::Group;

constexpr double kPi = std::numbers::pi;

State make_state(const SO3d& R, const Vec3& w) {
  return State::from_parts(R, R3d::from_vector(w));
}

// A symmetric, non-diagonal inertia (as in test_control_models), so that the (2 J - tr J I)
// term of (15.20) and the products of inertia are exercised.
Mat3 test_inertia() {
  Mat3 J;
  J << 0.5, 0.02, -0.01, 0.02, 0.8, 0.03, -0.01, 0.03, 1.1;
  return J;
}

// The direction-driven controller with b1 = e1, b2 = e2 and the given gains.
DirectionAttitude direction(double k1, double k2, double k_w, const Eigen::Matrix3d& inertia) {
  DirectionAttitude c;
  c.k1 = k1;
  c.k2 = k2;
  c.k_w = k_w;
  c.inertia = inertia;
  return c;
}

// R_d(t) = R0 exp(amp sin(t) u) exp(t w0): a rotating reference whose rotation axis moves.
// Body rate w = amp cos(t) B^T u + w0 with B = exp(t w0) (B^T dB/dt = w0^), and
// dw/dt = -amp sin(t) B^T u - amp cos(t) w0 x B^T u  (d(B^T)/dt = -w0^ B^T).
struct WobblingReference {
  SO3d R0 = SO3d::exp(Vec3(1.9, -1.2, 0.7));  // 2.4 rad from the identity
  Vec3 u = Vec3(0.3, 0.9, -0.3).normalized();
  double amp = 0.8;
  Vec3 w0 = Vec3(0.4, -0.3, 0.9);

  AttitudeReference operator()(double t) const {
    const SO3d B = SO3d::exp(t * w0);
    const Vec3 bu = B.rotation_matrix().transpose() * u;
    AttitudeReference r;
    r.R = R0 * SO3d::exp(amp * std::sin(t) * u) * B;
    r.w = amp * std::cos(t) * bu + w0;
    r.dw = -amp * std::sin(t) * bu - amp * std::cos(t) * w0.cross(bu);
    return r;
  }
  // |omega_d| = |w| <= amp + |w0|.
  double max_rate() const { return amp + w0.norm(); }
};

// The same reference as the buggy controllers read it: the body rate passed where the world
// rate belongs (omega_d := w_d).  The controllers compute R^T omega_d as R^T R_d ref.w, so
// handing them R_d^T w_d (and R_d^T dw_d) makes them use R^T w_d (and R^T dw_d).
struct BodyRateAsWorldRate {
  WobblingReference ref;
  AttitudeReference operator()(double t) const {
    AttitudeReference r = ref(t);
    const Mat3 RdT = r.R.rotation_matrix().transpose();
    r.w = RdT * r.w;
    r.dw = RdT * r.dw;
    return r;
  }
};

double angle(const SO3d& a, const SO3d& b) {
  return (a.inverse() * b).log().norm();
}

// The closed loop with the torque evaluated inside the right-hand side (continuous feedback):
// what the theory describes, integrated to RKMK4 accuracy.
template <class Ctrl, class Ref>
auto closed_loop(const RigidBody& body, const Ctrl& ctrl, const Ref& ref) {
  return
      [&body, &ctrl, &ref](double t, const State& x) { return body(t, x, ctrl.torque(x, ref(t))); };
}

// Simulation with a zero-order hold: the torque computed at t_k is applied over [t_k, t_k + h].
// observer(t, x, u) sees every sample.  Returns x(T).
template <class Ctrl, class Ref, class Obs>
State simulate_zoh(const RigidBody& body, const Ctrl& ctrl, const Ref& ref, State x, double T,
                   double h, Obs&& observer) {
  const int n = static_cast<int>(std::lround(T / h));
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const Vec3 u = ctrl.torque(x, ref(t));
    observer(t, x, u);
    x = ode::step<ode::RKMK4>([&](double s, const State& y) { return body(s, y, u); }, t, x, h);
  }
  return x;
}
template <class Ctrl, class Ref>
State simulate_zoh(const RigidBody& body, const Ctrl& ctrl, const Ref& ref, State x, double T,
                   double h) {
  return simulate_zoh(body, ctrl, ref, x, T, h, [](double, const State&, const Vec3&) {});
}

// x(t - h), x(t + h) from x(t) by one RKMK4 step back and forth along the closed loop f.
template <class F>
std::pair<State, State> neighbours(F& f, double t, const State& x, double h) {
  return {ode::step<ode::RKMK4>(f, t, x, -h), ode::step<ode::RKMK4>(f, t, x, h)};
}

// Central differences with h = 1e-4 on functions of unit scale: h^2 |f'''| / 6 ~ 1e-9 of
// truncation, 1e-16 / h ~ 1e-12 of rounding, and the RKMK4 step error h^5 / h ~ 1e-16; 1e-7
// relative to (1 + |value|) is tight enough to catch any wrong sign or factor.
constexpr double kDiffH = 1e-4, kDiffTol = 1e-7;

TEST(AttitudeReference, WobblingReferenceRatesMatchCentralDifferences) {
  const WobblingReference ref;
  for (double t = 0.0; t < 6.0; t += 0.37) {
    const AttitudeReference m = ref(t - kDiffH), p = ref(t + kDiffH), r = ref(t);
    const Vec3 w_num = (m.R.inverse() * p.R).log() / (2 * kDiffH);
    const Vec3 dw_num = (p.w - m.w) / (2 * kDiffH);
    EXPECT_LT((w_num - r.w).norm(), kDiffTol * (1 + r.w.norm())) << "t = " << t;
    EXPECT_LT((dw_num - r.dw).norm(), kDiffTol * (1 + r.dw.norm())) << "t = " << t;
    // The body and world rates differ by far more than any tolerance: the test of the
    // frame of omega_d below is meaningful.
    EXPECT_GT((r.R.rotation_matrix() * r.w - r.w).norm(), 0.3) << "t = " << t;
  }
}

// Psi = 1 - cos(theta) and |e_r| = sin(theta) for theta the angle of R_d^T R, e_r along its
// axis; the printed (15.16a), (1 - tr(R R_d^T)) / 2, is off by exactly 1.
TEST(LeeAttitude, ErrorsAreTheAngleFunctions) {
  std::mt19937 rng(3);
  const LeeAttitude ctrl;
  for (int i = 0; i < 100; ++i) {
    AttitudeReference ref;
    ref.R = SO3d::Random(rng);
    const SO3d R = SO3d::Random(rng);
    const LeeAttitudeErrors e = ctrl.errors(R, Vec3::Zero(), ref);
    const Vec3 log = (ref.R.inverse() * R).log();
    const double th = log.norm();
    EXPECT_NEAR(e.psi, 1 - std::cos(th), 1e-12);
    EXPECT_NEAR(e.e_r.norm(), std::sin(th), 1e-12);
    if (th > 1e-3 && th < kPi - 1e-3) {
      EXPECT_NEAR(e.e_r.dot(log / th), std::sin(th), 1e-12);
    }
    // Psi >= |e_r|^2 / 2, the step of the Lyapunov lower bound.
    EXPECT_LE(e.e_r.squaredNorm() / 2, e.psi + 1e-15);
    const double printed =
        (1 - (R.rotation_matrix() * ref.R.rotation_matrix().transpose()).trace()) / 2;
    EXPECT_NEAR(e.psi - printed, 1.0, 1e-12);
  }
}

// dPsi/dt = e_r . e_w (15.17) against a central difference of Psi along a closed-loop trajectory
// tracking the wobbling reference.
TEST(LeeAttitude, PsiDerivativeIsErDotEw) {
  RigidBody body;
  body.inertia = test_inertia();
  const LeeAttitude ctrl{2.0, 1.5, body.inertia};
  const WobblingReference ref;
  auto f = closed_loop(body, ctrl, ref);
  State x = make_state(SO3d::exp(Vec3(2.0, 0.5, -1.0)), Vec3(0.5, -1.0, 0.3));
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    const auto [xm, xp] = neighbours(f, t, x, kDiffH);
    const double dpsi = (ctrl.errors(xp.get<0>(), xp.get<1>().coeffs(), ref(t + kDiffH)).psi -
                         ctrl.errors(xm.get<0>(), xm.get<1>().coeffs(), ref(t - kDiffH)).psi) /
                        (2 * kDiffH);
    const LeeAttitudeErrors e = ctrl.errors(x.get<0>(), x.get<1>().coeffs(), ref(t));
    EXPECT_NEAR(dpsi, e.e_r.dot(e.e_w), kDiffTol * (1 + std::abs(dpsi))) << "t = " << t;
    checked += std::abs(dpsi) > 1e-3;
    x = ode::integrate<ode::RKMK4>(f, t, x, t + 0.1, 20);
  }
  EXPECT_GT(checked, 10);  // the derivative was not trivially zero
}

// dPsi_i/dt = e_w . e_ri (15.27), the sign of e_ri = (R^T R_d b_i) x b_i included.
TEST(DirectionAttitude, PsiDerivativesAreEwDotEri) {
  RigidBody body;
  body.inertia = test_inertia();
  DirectionAttitude ctrl;
  ctrl.b1 = Vec3(1, 1, 0).normalized();
  ctrl.b2 = Vec3(-1, 1, 1).normalized();
  ctrl.b2 -= ctrl.b2.dot(ctrl.b1) * ctrl.b1;
  ctrl.b2.normalize();
  ctrl.k1 = 2.0;
  ctrl.k2 = 1.0;
  ctrl.k_w = 1.5;
  ctrl.inertia = body.inertia;
  const WobblingReference ref;
  auto f = closed_loop(body, ctrl, ref);
  State x = make_state(SO3d::exp(Vec3(-1.0, 2.0, 0.5)), Vec3(-0.3, 0.8, 1.0));
  auto errors_at = [&](double t, const State& y) {
    return ctrl.errors(y.get<0>(), y.get<1>().coeffs(), ref(t));
  };
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    const auto [xm, xp] = neighbours(f, t, x, kDiffH);
    const DirectionAttitudeErrors em = errors_at(t - kDiffH, xm), ep = errors_at(t + kDiffH, xp);
    const DirectionAttitudeErrors e = errors_at(t, x);
    const double d1 = (ep.psi1 - em.psi1) / (2 * kDiffH), d2 = (ep.psi2 - em.psi2) / (2 * kDiffH);
    EXPECT_NEAR(d1, e.e_w.dot(e.e_r1), kDiffTol * (1 + std::abs(d1))) << "t = " << t;
    EXPECT_NEAR(d2, e.e_w.dot(e.e_r2), kDiffTol * (1 + std::abs(d2))) << "t = " << t;
    // Psi_i = 1 - cos(theta_i), |e_ri| = sin(theta_i) (15.32), (15.33).
    EXPECT_NEAR(e.e_r1.squaredNorm(), e.psi1 * (2 - e.psi1), 1e-12);
    EXPECT_NEAR(e.e_r2.squaredNorm(), e.psi2 * (2 - e.psi2), 1e-12);
    x = ode::integrate<ode::RKMK4>(f, t, x, t + 0.1, 20);
  }
}

// J de_w/dt along the closed loop against (15.20) resp. (15.35), with the term read as
// (2 J - tr(J) I) R^T omega_d.
template <class Ctrl, class ErrorsOf, class Feedback>
void check_error_dynamics(const RigidBody& body, const Ctrl& ctrl, ErrorsOf errors_of,
                          Feedback feedback) {
  const WobblingReference ref;
  auto f = closed_loop(body, ctrl, ref);
  const Mat3& J = body.inertia;
  State x = make_state(SO3d::exp(Vec3(0.4, -2.2, 1.0)), Vec3(1.0, 0.5, -0.7));
  double largest_cross = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    const auto [xm, xp] = neighbours(f, t, x, kDiffH);
    const Vec3 Jde_w =
        J * (errors_of(t + kDiffH, xp).e_w - errors_of(t - kDiffH, xm).e_w) / (2 * kDiffH);
    const auto e = errors_of(t, x);
    const AttitudeReference r = ref(t);
    const Vec3 a = x.get<0>().rotation_matrix().transpose() * r.R.rotation_matrix() * r.w;
    const Vec3 cross = (J * e.e_w + (2 * J - J.trace() * Mat3::Identity()) * a).cross(e.e_w);
    const Vec3 formula = feedback(e) - ctrl.k_w * e.e_w + cross;
    EXPECT_LT((Jde_w - formula).norm(), kDiffTol * (1 + Jde_w.norm())) << "t = " << t;
    largest_cross = std::max(largest_cross, cross.norm());
    x = ode::integrate<ode::RKMK4>(f, t, x, t + 0.1, 20);
  }
  EXPECT_GT(largest_cross, 0.1);  // the cross term matters: a wrong form of it would show
}

TEST(LeeAttitude, ClosedLoopErrorDynamicsMatchProposition15_1) {
  RigidBody body;
  body.inertia = test_inertia();
  const LeeAttitude ctrl{2.0, 1.5, body.inertia};
  check_error_dynamics(
      body, ctrl,
      [&](double t, const State& y) {
        return ctrl.errors(y.get<0>(), y.get<1>().coeffs(), WobblingReference{}(t));
      },
      [&](const LeeAttitudeErrors& e) { return Vec3(-ctrl.k_r * e.e_r); });
}

TEST(DirectionAttitude, ClosedLoopErrorDynamicsMatchProposition15_2) {
  RigidBody body;
  body.inertia = test_inertia();
  const DirectionAttitude ctrl = direction(2.0, 1.2, 1.5, body.inertia);
  check_error_dynamics(
      body, ctrl,
      [&](double t, const State& y) {
        return ctrl.errors(y.get<0>(), y.get<1>().coeffs(), WobblingReference{}(t));
      },
      [&](const DirectionAttitudeErrors& e) { return Vec3(-e.e_r); });
}

// From 179 degrees (1 degree from the unstable half-turn equilibria) at rest, against a fixed
// reference.  Near the half turn the error grows like exp(lambda t), lambda ~ 1/s for these
// gains, from sin(1 deg) ~ 0.017: about 4 s to escape, then the slow closed-loop pole (~ -1/s
// at theta = 0) brings theta below 1e-4 rad well within 25 s (ZOH at h = 5 ms; the fixed
// reference has no rate, so the hold adds no steady error).
TEST(LeeAttitude, ConvergesFrom179Degrees) {
  RigidBody body;
  body.inertia = test_inertia();
  const LeeAttitude ctrl{4.0, 3.0, body.inertia};
  AttitudeReference target;
  target.R = SO3d::exp(Vec3(0.3, -0.2, 0.5));
  auto ref = [&](double) { return target; };
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(Vec3(1, -2, 3).normalized())}) {
    const State x0 = make_state(target.R * SO3d::exp(179.0 * kPi / 180 * axis), Vec3::Zero());
    double early_max = 0;
    const State x =
        simulate_zoh(body, ctrl, ref, x0, 25.0, 0.005, [&](double t, const State& y, const Vec3&) {
          if (t > 2.0) return;
          early_max = std::max(early_max, angle(y.get<0>(), target.R));
        });
    EXPECT_GT(early_max, 170.0 * kPi / 180);  // it really started near the half turn
    EXPECT_LT(angle(x.get<0>(), target.R), 1e-4);
    EXPECT_LT(x.get<1>().coeffs().norm(), 1e-4);
  }
}

// 50 seeded random attitudes and rates against the wobbling reference, with the torque inside
// the right-hand side (RKMK4, h = 10 ms, 20x below the fastest closed-loop time constant
// J / k_w ~ 0.2 s): after T (20 s Lee, 30 s direction-driven) the attitude error is below
// 1e-5 rad and the rate error below 1e-5 rad/s (exponential convergence; measured worst 5e-8
// rad for Lee, 1e-6 for direction-driven, whose slowest start passes near an undesired
// equilibrium).  The zero-order hold is exercised by the other closed-loop tests.
template <class Ctrl>
void check_random_starts(const RigidBody& body, const Ctrl& ctrl, double T, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  const WobblingReference ref;
  auto f = closed_loop(body, ctrl, ref);
#ifndef LIEKIT_TEST_LITE
  const int trials = 50;
#else
  const int trials = 10;  // the sanitizer build: the same code path, fewer starts
#endif
  for (int trial = 0; trial < trials; ++trial) {
    const State x0 = make_state(SO3d::Random(rng), Vec3(rate(rng), rate(rng), rate(rng)));
    const State x = ode::integrate<ode::RKMK4>(f, 0.0, x0, T, static_cast<int>(T / 0.01));
    const AttitudeReference r = ref(T);
    EXPECT_LT(angle(x.get<0>(), r.R), 1e-5) << "trial " << trial;
    EXPECT_LT((x.get<1>().coeffs() -
               x.get<0>().rotation_matrix().transpose() * r.R.rotation_matrix() * r.w)
                  .norm(),
              1e-5)
        << "trial " << trial;
  }
}

TEST(LeeAttitude, ConvergesFromRandomStarts) {
  RigidBody body;
  body.inertia = test_inertia();
  check_random_starts(body, LeeAttitude{4.0, 3.0, body.inertia}, 20.0, 11);
}

TEST(DirectionAttitude, ConvergesFromRandomStarts) {
  RigidBody body;
  body.inertia = test_inertia();
  const DirectionAttitude ctrl = direction(3.0, 2.0, 3.0, body.inertia);
  check_random_starts(body, ctrl, 30.0, 12);
}

// V of (15.19) / (15.31) along the continuous closed loop (RKMK4, h = 2.5 ms) under gains and c
// that the library certifies, over 10 s, from 10 seeded starts each.  V is nonincreasing up to
// the integration error (RKMK4 local error ~ h^5 |V^(5)| ~ 1e-13 per step; allowed 1e-12 (1 +
// V0); measured: every step decreases V), stays above the quadratic lower bound, and ends below
// 5% of V(0) (measured: < 1e-8 for Lee, < 4e-4 for direction-driven).  Starts with Psi < 1.9
// (Lee) resp. random (direction-driven).
template <class Ctrl, class ErrorsOf, class LowerBound>
void check_lyapunov(const RigidBody& body, const Ctrl& ctrl, ErrorsOf errors_of, double c,
                    LowerBound lower_bound, unsigned seed) {
  const WobblingReference ref;
  auto f = closed_loop(body, ctrl, ref);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rate(-1.5, 1.5);
  const double h = 2.5e-3;
  int trials = 0;
  while (trials < 10) {
    State x = make_state(SO3d::Random(rng), Vec3(rate(rng), rate(rng), rate(rng)));
    auto e = errors_of(0.0, x);
    if constexpr (std::is_same_v<decltype(e), LeeAttitudeErrors>) {
      if (e.psi > 1.9) continue;
    }
    ++trials;
    const double V0 = ctrl.lyapunov(e, c);
    double V = V0;
    for (int k = 0; k < 4000; ++k) {
      x = ode::step<ode::RKMK4>(f, k * h, x, h);
      e = errors_of((k + 1) * h, x);
      const double Vn = ctrl.lyapunov(e, c);
      ASSERT_LE(Vn, V + 1e-12 * (1 + V0)) << "trial " << trials << ", t = " << (k + 1) * h;
      ASSERT_GE(Vn, lower_bound(e) - 1e-12);
      V = Vn;
    }
    EXPECT_LT(V, 0.05 * V0) << "trial " << trials;  // and it did decrease
  }
}

TEST(LeeAttitude, LyapunovDecreasesUnderTheGainCondition) {
  RigidBody body;
  body.inertia = test_inertia();
  const LeeAttitude ctrl{4.0, 3.0, body.inertia};
  const WobblingReference ref;
  const double B = rate_bound(body.inertia, ref.max_rate());
  const double c0 = 0.9 * std::min(ctrl.lyapunov_gains(1.0, B).c_max_decrease,
                                   ctrl.lyapunov_gains(1.0, B).c_max_lower);
  const LyapunovGains g = ctrl.lyapunov_gains(c0, B);
  ASSERT_TRUE(g.ok()) << g.c_max_decrease << " " << g.c_max_lower;
  EXPECT_FALSE(ctrl.lyapunov_gains(1.1 * g.c_max_decrease, B).decrease);
  EXPECT_FALSE(ctrl.lyapunov_gains(-c0, B).decrease);
  const Vec3 l = Eigen::SelfAdjointEigenSolver<Mat3>(body.inertia).eigenvalues();
  check_lyapunov(
      body, ctrl,
      [&](double t, const State& y) {
        return ctrl.errors(y.get<0>(), y.get<1>().coeffs(), ref(t));
      },
      c0,
      [&](const LeeAttitudeErrors& e) {  // z^T [k_r, -c l_M; ., l_m] z / 2
        const double r = e.e_r.norm(), w = e.e_w.norm();
        return 0.5 * (ctrl.k_r * r * r - 2 * c0 * l(2) * r * w + l(0) * w * w);
      },
      21);
}

TEST(DirectionAttitude, LyapunovDecreasesUnderTheGainCondition) {
  RigidBody body;
  body.inertia = test_inertia();
  const DirectionAttitude ctrl = direction(3.0, 2.0, 3.0, body.inertia);
  const WobblingReference ref;
  const double B = rate_bound(body.inertia, ref.max_rate());
  const LyapunovGains g1 = ctrl.lyapunov_gains(1.0, B);
  const double c0 = 0.9 * std::min(g1.c_max_decrease, g1.c_max_lower);
  ASSERT_TRUE(ctrl.lyapunov_gains(c0, B).ok());
  const Vec3 l = Eigen::SelfAdjointEigenSolver<Mat3>(body.inertia).eigenvalues();
  const double kmax = std::max(ctrl.k1, ctrl.k2);
  check_lyapunov(
      body, ctrl,
      [&](double t, const State& y) {
        return ctrl.errors(y.get<0>(), y.get<1>().coeffs(), ref(t));
      },
      c0,
      [&](const DirectionAttitudeErrors& e) {  // z^T [1 / (2 k_max), -c l_M; ., l_m] z / 2
        const double r = e.e_r.norm(), w = e.e_w.norm();
        return 0.5 * (r * r / (2 * kmax) - 2 * c0 * l(2) * r * w + l(0) * w * w);
      },
      22);
}

// The step of (15.34): |e_r|^2 <= 4 max(k1, k2) (k1 Psi_1 + k2 Psi_2) over random attitudes
// and gains; the printed min(k1, k2) fails at k1 = 1, k2 = 100 and a turn about b_1.
TEST(DirectionAttitude, LowerBoundUsesTheLargerGain) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> gain(0.1, 50.0);
  DirectionAttitude ctrl;
  for (int i = 0; i < 200; ++i) {
    ctrl.k1 = gain(rng);
    ctrl.k2 = gain(rng);
    AttitudeReference ref;
    ref.R = SO3d::Random(rng);
    const DirectionAttitudeErrors e = ctrl.errors(SO3d::Random(rng), Vec3::Zero(), ref);
    const double weighted = ctrl.k1 * e.psi1 + ctrl.k2 * e.psi2;
    EXPECT_LE(e.e_r.squaredNorm(), 4 * std::max(ctrl.k1, ctrl.k2) * weighted * (1 + 1e-12));
  }
  ctrl.k1 = 1.0;
  ctrl.k2 = 100.0;
  const DirectionAttitudeErrors e =
      ctrl.errors(SO3d::exp(0.5 * ctrl.b1), Vec3::Zero(), AttitudeReference{});
  EXPECT_NEAR(e.psi1, 0.0, 1e-15);
  const double weighted = ctrl.k1 * e.psi1 + ctrl.k2 * e.psi2;
  EXPECT_GT(e.e_r.squaredNorm(), 4 * std::min(ctrl.k1, ctrl.k2) * weighted);  // the misprint
  EXPECT_LE(e.e_r.squaredNorm(), 4 * std::max(ctrl.k1, ctrl.k2) * weighted);
}

// rate_bound against the norm it bounds, over random attitudes and reference rates.
TEST(LeeAttitude, RateBoundBoundsTheCrossTerm) {
  std::mt19937 rng(8);
  const Mat3 J = test_inertia();
  const double max_rate = 2.0, B = rate_bound(J, max_rate);
  double largest = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 wd = max_rate * Vec3::Random().normalized();
    const Vec3 a = SO3d::Random(rng).rotation_matrix().transpose() * wd;
    const double n = ((2 * J - J.trace() * Mat3::Identity()) * a).norm();
    EXPECT_LE(n, B * (1 + 1e-12));
    largest = std::max(largest, n);
  }
  EXPECT_GT(largest, 0.95 * B);  // and it is not loose
}

// Tracking the wobbling reference (R_d w_d != w_d) after transients (t in [15, 20] s):
//  - continuous feedback: the error decays exponentially from ~0.6 rad (measured at 15 s: 3e-8
//    rad for Lee, 6e-6 for the slower direction-driven law); below 1e-4 rad;
//  - ZOH at h = 2 ms: the held torque lags by h/2, a torque error ~ h/2 |du/dt| ~ 1e-3 N m that
//    the feedback balances with e_r ~ 1e-3 / k_r; below 1e-3 rad;
//  - the same gains fed the body rate as a world rate keep an error above 0.05 rad: the
//    feedforward and e_w are wrong by |R_d w_d - w_d| ~ 1 rad/s, which the feedback can only
//    balance with e_r ~ (k_w / k_r) |R_d w_d - w_d|.
template <class Ctrl>
void check_tracking(const RigidBody& body, const Ctrl& ctrl) {
  const WobblingReference ref;
  const BodyRateAsWorldRate wrong;
  const State x0 = make_state(ref(0).R * SO3d::exp(Vec3(0.5, -0.3, 0.2)), Vec3::Zero());
  const double T = 20.0, settled = 15.0, h = 0.002;
  double worst_zoh = 0, worst_continuous = 0, best_wrong = 1e9;
  simulate_zoh(body, ctrl, ref, x0, T, h, [&](double t, const State& y, const Vec3&) {
    if (t >= settled) worst_zoh = std::max(worst_zoh, angle(y.get<0>(), ref(t).R));
  });
  auto f = closed_loop(body, ctrl, ref);
  ode::integrate<ode::RKMK4>(f, 0.0, x0, T, static_cast<int>(T / h), [&](double t, const State& y) {
    if (t >= settled) worst_continuous = std::max(worst_continuous, angle(y.get<0>(), ref(t).R));
  });
  simulate_zoh(body, ctrl, wrong, x0, T, h, [&](double t, const State& y, const Vec3&) {
    if (t >= settled) best_wrong = std::min(best_wrong, angle(y.get<0>(), ref(t).R));
  });
  EXPECT_LT(worst_continuous, 1e-4);
  EXPECT_LT(worst_zoh, 1e-3);
  EXPECT_GT(best_wrong, 0.05);
}

TEST(LeeAttitude, TracksARotatingReferenceAndTheWrongFrameDoesNot) {
  RigidBody body;
  body.inertia = test_inertia();
  check_tracking(body, LeeAttitude{4.0, 3.0, body.inertia});
}

TEST(DirectionAttitude, TracksARotatingReferenceAndTheWrongFrameDoesNot) {
  RigidBody body;
  body.inertia = test_inertia();
  const DirectionAttitude ctrl = direction(3.0, 2.0, 3.0, body.inertia);
  check_tracking(body, ctrl);
}

// NaN in the state or the reference gives NaN torques, not a plausible number.
TEST(AttitudeControl, NanPropagates) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const LeeAttitude lee;
  const DirectionAttitude dir;
  AttitudeReference ref;
  EXPECT_TRUE(lee.torque(SO3d::Identity(), Vec3(nan, 0, 0), ref).array().isNaN().any());
  EXPECT_TRUE(dir.torque(SO3d::Identity(), Vec3(nan, 0, 0), ref).array().isNaN().any());
  ref.dw(2) = nan;
  EXPECT_TRUE(lee.torque(SO3d::Identity(), Vec3::Zero(), ref).array().isNaN().any());
  EXPECT_TRUE(dir.torque(SO3d::Identity(), Vec3::Zero(), ref).array().isNaN().any());
}

}  // namespace test_attitude_control

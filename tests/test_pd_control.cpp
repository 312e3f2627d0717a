// The geometric PD tracker of control/pd.hpp (reference notes 15.1): its error dynamics against
// central differences along trajectories, convergence from large errors on SO3, SE2, SE3 and a
// Bundle, the Lyapunov function (15.7) under the corrected gain condition (15.10) on SO3, SE2 and
// SE3, and tracking of a spline under a bounded disturbance.
#include <gtest/gtest.h>

#include <cmath>
#include <liekit/control/models.hpp>
#include <liekit/control/pd.hpp>
#include <liekit/ode.hpp>
#include <liekit/spline.hpp>
#include <numbers>
#include <random>
#include <type_traits>
#include <vector>

namespace test_pd_control {

using namespace liekit;
using namespace liekit::control;
constexpr double kPi = std::numbers::pi;

// The angular part of a tangent (the rotation of SO3, the last 3 of SE3, ...), its norm.
template <class G>
double angle_of(const typename G::Tangent& e) {
  constexpr TangentBlock r = G::Kernel::rotation;
  if constexpr (r.size == 0) {
    return 0.0;
  } else {
    return e.template segment<r.size>(r.offset).norm();
  }
}

// A smooth motion X(t) = X0 exp(phi(t) xi): body velocity phi' xi, acceleration phi'' xi.
template <class G>
struct Motion {
  G x0;
  typename G::Tangent xi;
  double w = 0.7;  // phi(t) = t + 0.3 sin(w t)
  PdReference<G> operator()(double t) const {
    const double phi = t + 0.3 * std::sin(w * t), dphi = 1 + 0.3 * w * std::cos(w * t),
                 ddphi = -0.3 * w * w * std::sin(w * t);
    return {x0 * G::exp(phi * xi), dphi * xi, ddphi * xi};
  }
};

// A tangent whose angular part has the given norm, random direction, other parts of size ~1.
template <class G>
typename G::Tangent tangent_with_angle(std::mt19937& rng, double angle) {
  std::normal_distribution<double> n;
  typename G::Tangent e;
  for (int i = 0; i < G::Dof; ++i) e(i) = n(rng);
  constexpr TangentBlock r = G::Kernel::rotation;
  if constexpr (r.size > 0) {
    auto w = e.template segment<r.size>(r.offset);
    w *= angle / w.norm();
  }
  return e;
}

// The closed loop (15.1) + PD as one ODE on Bundle<G, R^Dof>: the input is evaluated inside the
// right-hand side, so the integrator follows the continuous closed loop.
template <class G, class Ref, class Disturbance>
auto closed_loop(const GeometricPd<G>& pd, const Ref& ref, const Disturbance& dist) {
  using State = typename SecondOrder<G>::Group;
  return [pd, ref, dist](double t, const State& s) {
    const G x(s.template get<0>());
    const typename G::Tangent v = s.template get<1>().coeffs();
    typename State::Tangent d;
    d << v, pd(x, v, ref(t)) + dist(t);
    return d;
  };
}

// No disturbance, as one type: the closed loops of the tests below then share their
// instantiations of the loop and of the integrator.
template <class G>
struct NoDisturbance {
  typename G::Tangent operator()(double) const { return G::Tangent::Zero(); }
};

template <class G>
auto state_of(const G& x, const typename G::Tangent& v) {
  return SecondOrder<G>::Group::from_parts(x, Rn<double, G::Dof>::from_vector(v));
}

template <class G>
class PdTracking : public ::testing::Test {};
using Groups = ::testing::Types<SO3d, SE2d, SE3d, Bundle<SO3d, R3d>>;
TYPED_TEST_SUITE(PdTracking, Groups);

// The error system (15.4)-(15.6) against central differences of e_X(t), e_v(t) along the closed
// loop: de_X/dt = dl_expinv(e_X) e_v, de_v/dt = -dl_expinv(e_X)^T K_p e_X - K_d e_v (the throttle
// is inactive: errors below pi/2).  Differences of step 1e-5 on errors of unit size: ~1e-9; 1e-7.
TYPED_TEST(PdTracking, ErrorDynamicsMatchTheNotes) {
  using G = TypeParam;
  using T = typename G::Tangent;
  std::mt19937 rng(3);
  typename G::Jacobian kp = G::Jacobian::Identity() * 3, kd = G::Jacobian::Identity() * 2;
  kp(0, 0) = 5;  // a matrix gain: the transpose must sit outside K_p
  kd(G::Dof - 1, 0) = 0.4;
  const GeometricPd<G> pd(kp, kd);
  const Motion<G> ref{G::Random(rng), T::Random()};
  const auto f = closed_loop(pd, ref, NoDisturbance<G>{});
  auto s = state_of<G>(ref(0).x * G::exp(tangent_with_angle<G>(rng, 1.0) * 0.8), T::Random());
  const double h = 1e-5;
  for (int k = 0; k < 5; ++k) {
    s = ode::integrate<ode::RKMK4>(f, 0.2 * k, s, 0.2 * (k + 1), 40);
    const double t = 0.2 * (k + 1);
    auto err = [&](double dt) {
      const auto sd = ode::integrate<ode::RKMK4>(f, t, s, t + dt, 4);
      return GeometricPd<G>::errors(G(sd.template get<0>()), sd.template get<1>().coeffs(),
                                    ref(t + dt));
    };
    const auto e0 = err(0), ep = err(h), em = err(-h);
    ASSERT_LT(angle_of<G>(e0.e_x), kPi / 2);
    const T de_x = (ep.e_x - em.e_x) / (2 * h), de_v = (ep.e_v - em.e_v) / (2 * h);
    const T want_x = G::dl_expinv(e0.e_x) * e0.e_v;
    const T want_v = -G::dl_expinv(e0.e_x).transpose() * (kp * e0.e_x) - kd * e0.e_v;
    EXPECT_LT((de_x - want_x).norm(), 1e-7 * (1 + want_x.norm())) << k;
    EXPECT_LT((de_v - want_v).norm(), 1e-7 * (1 + want_v.norm())) << k;
  }
}

// From initial attitude errors of 90 to 170 degrees the loop converges onto a moving reference.
// k_p = k_d^2 / 4 = 4: near zero a critically damped double root at -2, so 12 s bring an error of
// order 1 below 1e-8 (e^-24 t^2 ~ 6e-9); asserted below 1e-6 in e_X and e_v.
TYPED_TEST(PdTracking, ConvergesFromLargeErrors) {
  using G = TypeParam;
  using T = typename G::Tangent;
  std::mt19937 rng(11);
  const GeometricPd<G> pd(4.0, 4.0);
  std::uniform_real_distribution<double> angle(kPi / 2, 170 * kPi / 180);
  for (int trial = 0; trial < 8; ++trial) {
    const Motion<G> ref{G::Random(rng), 0.5 * T::Random()};
    const G x0 = ref(0).x * G::exp(tangent_with_angle<G>(rng, angle(rng)));
    const auto f = closed_loop(pd, ref, NoDisturbance<G>{});
    const auto s = ode::integrate<ode::RKMK4>(f, 0.0, state_of<G>(x0, T::Random()), 12.0, 2400);
    const auto e =
        GeometricPd<G>::errors(G(s.template get<0>()), s.template get<1>().coeffs(), ref(12.0));
    EXPECT_LT(e.e_x.norm(), 1e-6) << trial;
    EXPECT_LT(e.e_v.norm(), 1e-6) << trial;
  }
}

// The throttle at pi/2 limits the P term: from 170 degrees at rest on SO3 (where
// dl_expinv(e)^T e = e) |u| = k_p pi/2 instead of k_p 170 pi/180; both loops converge.  (The
// throttled one is not faster on SO3: along e the P term is not attenuated near pi, only across
// it; docs/control.md.)  1e-12: a few roundings of quantities of size ~10.
TEST(PdThrottle, LimitsTheProportionalTerm) {
  using G = SO3d;
  const PdReference<G> ref{G::Identity(), G::Tangent::Zero(), G::Tangent::Zero()};
  const G x0 = G::exp(G::Tangent(0.3, -0.2, 0.9).normalized() * (170 * kPi / 180));
  GeometricPd<G> free(4.0, 4.0);
  free.max_angle(std::numeric_limits<double>::infinity());
  EXPECT_NEAR(GeometricPd<G>(4.0, 4.0)(x0, G::Tangent::Zero(), ref).norm(), 4 * kPi / 2, 1e-12);
  EXPECT_NEAR(free(x0, G::Tangent::Zero(), ref).norm(), 4 * 170 * kPi / 180, 1e-12);
}

// The corrected condition (15.10) of pd.hpp against the notes' own, and V of (15.7) along the
// closed loop on SO3, where eps = 0 (dl_expinv(e)^T e = e).
TEST(PdLyapunov, CorrectedGainCondition) {
  EXPECT_TRUE(pd_gains_stable(4, 4, 1));
  EXPECT_FALSE(pd_gains_stable(4, 4, 2.5));  // k_p - c^2 < 0: V is not positive definite
  // Accepted by the notes' (15.10) (trace >= 0, c k_p - c^2 k_d^2 / 4 >= 0), not by the
  // determinant: k_d - c = 0.01.
  const double kp = 4, kd = 1, c = 0.99;
  EXPECT_GE(c * kp + kd - c, 0);
  EXPECT_GE(c * kp - c * c * kd * kd / 4, 0);
  EXPECT_FALSE(pd_gains_stable(kp, kd, c));
  // ... and rightly so: near e = 0 with e_v = alpha e, dV/dt = -|e|^2 ((k_d - c) alpha^2
  // + c k_d alpha + c k_p), positive at alpha = -c k_d / (2 (k_d - c)).  Measured along the
  // closed loop by a central difference of V.
  using G = SO3d;
  const GeometricPd<G> pd(kp, kd);
  const Motion<G> ref{G::Identity(), G::Tangent::Zero()};
  const auto f = closed_loop(pd, ref, NoDisturbance<G>{});
  const G::Tangent e(1e-3, -2e-3, 0.5e-3);
  const double alpha = -c * kd / (2 * (kd - c));
  // e_X = log(X^-1) = -log X and e_v = -v for the identity reference
  const auto s = state_of<G>(G::exp(-e), -alpha * e);
  auto V = [&](double dt) {
    const auto sd = ode::integrate<ode::RKMK4>(f, 0.0, s, dt, 4);
    const auto err = GeometricPd<G>::errors(G(sd.get<0>()), sd.get<1>().coeffs(), ref(dt));
    return pd_lyapunov(err.e_x, err.e_v, kp, c);
  };
  EXPECT_GT((V(1e-6) - V(-1e-6)) / 2e-6, 0);
}

// Whether s I - S is positive definite (S symmetric), i.e. every eigenvalue of S is below s: all
// pivots of its Cholesky factorization positive.  Written out, as Eigen::LLT of the 3 x 3 and
// 6 x 6 Jacobians costs this file 5 s of compile time.
template <class M>
bool eigenvalues_below(const M& S, double s) {
  M A = s * M::Identity() - S;
  for (int j = 0; j < A.rows(); ++j) {
    for (int k = 0; k < j; ++k) A(j, j) -= A(j, k) * A(j, k);
    if (!(A(j, j) > 0)) return false;
    A(j, j) = std::sqrt(A(j, j));
    for (int i = j + 1; i < A.rows(); ++i) {
      for (int k = 0; k < j; ++k) A(i, j) -= A(i, k) * A(j, k);
      A(i, j) /= A(j, j);
    }
  }
  return true;
}

// Where the corrected condition holds, V decreases along every sampled trajectory started inside
// the throttle (|e_X| < pi/2, and it stays inside), on SO3, SE2 and SE3.  (15.9) bounds the
// cross term c <e_v, dl_expinv(e_X) e_v> by c |e_v|^2: right on SO3, where dl_expinv(e) is normal
// with its symmetric part <= I; on SE2 and SE3 it is not normal, and the symmetric part exceeds
// I by some mu (growing with the translation error), which takes c mu off the k_d - c corner of
// M.  With k_d - c (1 + mu) there M stays positive semidefinite up to mu_max = 2 for these gains:
// the test checks at every step that the symmetric part stays below (1 + mu_max) I, and that it
// does exceed I somewhere on SE2 and SE3 (never on SO3), so that the decrease asserted is one the
// corrected (15.9) predicts.  Integration error of RK4 at h = 1e-3 is ~1e-13 per step in V;
// allowed increase 1e-10.  (1e-9 above I: the symmetric part has the eigenvalue 1 exactly, along
// e_X, and rounding must not count as an excess.)
template <class G>
class PdLyapunovDecrease : public ::testing::Test {};
using LyapunovGroups = ::testing::Types<SO3d, SE2d, SE3d>;
TYPED_TEST_SUITE(PdLyapunovDecrease, LyapunovGroups);

TYPED_TEST(PdLyapunovDecrease, WhereTheConditionHolds) {
  using G = TypeParam;
  using T = typename G::Tangent;
  const double kp = 4, kd = 4, c = 1;
  ASSERT_TRUE(pd_gains_stable(kp, kd, c));
  // M with k_d - c (1 + mu) in its corner is positive semidefinite iff (k_d - c (1 + mu)) c k_p
  // >= (c k_d / 2)^2.
  const double mu_max = (kd - c * kd * kd / (4 * kp)) / c - 1;
  ASSERT_NEAR(mu_max, 2.0, 1e-15);
  const GeometricPd<G> pd(kp, kd);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0.1, 1.5);
  bool exceeds_identity = false;
  // The sanitizer build (LIEKIT_TEST_LITE) samples 4 trajectories on SE2 and SE3, all 10 on SO3.
#ifdef LIEKIT_TEST_LITE
  const int trials = std::is_same_v<G, SO3d> ? 10 : 4;
#else
  const int trials = 10;
#endif
  for (int trial = 0; trial < trials; ++trial) {
    const Motion<G> ref{G::Random(rng), T::Random()};
    const auto f = closed_loop(pd, ref, NoDisturbance<G>{});
    auto s = state_of<G>(ref(0).x * G::exp(tangent_with_angle<G>(rng, angle(rng))), T::Random());
    auto err = GeometricPd<G>::errors(G(s.template get<0>()), s.template get<1>().coeffs(), ref(0));
    double V = pd_lyapunov(err.e_x, err.e_v, kp, c);
    const double V0 = V;
    for (int k = 0; k < 3000; ++k) {
      s = ode::step<ode::RKMK4>(f, 1e-3 * k, s, 1e-3);
      err = GeometricPd<G>::errors(G(s.template get<0>()), s.template get<1>().coeffs(),
                                   ref(1e-3 * (k + 1)));
      const double V1 = pd_lyapunov(err.e_x, err.e_v, kp, c);
      ASSERT_LE(V1, V + 1e-10) << "trial " << trial << " step " << k;
      ASSERT_LT(angle_of<G>(err.e_x), kPi / 2) << "trial " << trial << " step " << k;
      V = V1;
      const typename G::Jacobian J = G::dl_expinv(err.e_x);
      const typename G::Jacobian sym = 0.5 * (J + J.transpose());
      ASSERT_TRUE(eigenvalues_below(sym, 1 + mu_max)) << "trial " << trial << " step " << k;
      exceeds_identity = exceeds_identity || !eigenvalues_below(sym, 1 + 1e-9);
    }
    EXPECT_LT(V, 0.05 * V0);
  }
  constexpr bool on_so3 = std::is_same_v<G, SO3d>;
  EXPECT_EQ(exceeds_identity, !on_so3);
}

// An SE3 cubic B-spline reference under a disturbance |d| <= delta added to u.  With
// k_d^2 >= 2 k_p the linear error system e'' + k_d e' + k_p e = d has gain |H(iw)| <= 1 / k_p at
// every frequency, so after the transient |e_X| stays below about delta / k_p; asserted below
// 1.5 delta / k_p to leave room for the nonlinear terms.  Without the disturbance the same loop
// tracks to 1e-5, so the bound measures the disturbance, not a tracking defect.
TEST(PdTracking, SplineUnderBoundedDisturbance) {
  using G = SE3d;
  using T = G::Tangent;
  std::mt19937 rng(17);
  std::vector<G> ctrl{G::Identity()};
  for (int i = 1; i < 14; ++i) ctrl.push_back(ctrl.back() * G::exp(0.4 * T::Random()));
  const spline::BSpline<3, G> spline(0.0, 1.0, ctrl);
  const auto ref = [&](double t) {
    PdReference<G> r;
    r.x = spline.eval(t, &r.v, &r.a);
    return r;
  };
  const double kp = 9, kd = 6, delta = 0.2;
  const GeometricPd<G> pd(kp, kd);
  for (const double size : {0.0, delta}) {
    const auto dist = [size](double t) {
      T d;
      for (int i = 0; i < 6; ++i) d(i) = std::sin((1.3 + 0.7 * i) * t + i);
      return T(size * d / std::sqrt(6.0));  // |d| <= size
    };
    const auto f = closed_loop(pd, ref, dist);
    const G x0 = ref(0).x * G::exp(tangent_with_angle<G>(rng, 1.0));
    auto s = state_of<G>(x0, T::Zero());
    s = ode::integrate<ode::RKMK4>(f, 0.0, s, 6.0, 6000);  // transient: e^-3t (1 + 3t) ~ 3e-7
    double worst = 0;
    for (int k = 0; k < 400; ++k) {
      const double t = 6.0 + 0.01 * k;
      s = ode::integrate<ode::RKMK4>(f, t, s, t + 0.01, 10);
      worst = std::max(worst, spline.eval(t + 0.01).rminus(G(s.get<0>())).norm());
    }
    if (size > 0) {
      EXPECT_LT(worst, 1.5 * delta / kp);
      EXPECT_GT(worst, 0.05 * delta / kp);  // the disturbance does show
    } else {
      EXPECT_LT(worst, 1e-5);
    }
  }
}

}  // namespace test_pd_control

// Integrators on Lie groups (liekit/ode.hpp), checked against exact solutions, never against
// the code itself:
//  (a) constant body velocity a:      x(t) = x0 exp(t a);
//  (b) a(t) = Ad_{exp(t b)} c:        x(t) = x0 exp(t (b + c)) exp(-t b)
//      (x' = x0 exp(t(b+c)) (b+c)^ exp(-tb) - x0 exp(t(b+c)) b^ exp(-tb) = x exp(tb) c^ exp(-tb)
//       = x (Ad_{exp(tb)} c)^);
//  (c) the free rigid body on Bundle<SO3, R3>, with its two invariants and a fine RKMK4
//      reference;
// and the sensitivity against central differences of the integrated flow and against
// example 6.1 of the notes, S(t) = Ad_{exp(-t a)}.
//
// Orders are least-squares slopes of log(error) against log(h) over five step sizes halving
// from one to the next; each must be within 0.2 of the method's order.  The step ranges are
// chosen so that the largest step is in the asymptotic range and the smallest error stays
// three or more decades above rounding (1e-13).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/ode.hpp"
#include "test_kit.hpp"

namespace test_ode {

using liekit_test::ThrowsNaming;

using namespace liekit;
using liekit_test::GroupNear;
using liekit_test::MatrixNear;

using RigidBody = Bundle<SO3d, R3d>;  // (R, omega)

// f(method) for every fixed-step method of a state-dependent right-hand side.
template <class F>
void for_each_method(F&& f) {
  f(ode::Euler{});
  f(ode::Heun{});
  f(ode::RKMK2{});
  f(ode::CG3{});
  f(ode::RKMK4{});
  f(ode::CF4{});
}

// The least-squares slope of log(err) against log(h).
double fitted_order(const std::vector<double>& h, const std::vector<double>& err) {
  double mh = 0, me = 0;
  for (std::size_t i = 0; i < h.size(); ++i) mh += std::log(h[i]), me += std::log(err[i]);
  mh /= static_cast<double>(h.size());
  me /= static_cast<double>(h.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    sxy += (std::log(h[i]) - mh) * (std::log(err[i]) - me);
    sxx += (std::log(h[i]) - mh) * (std::log(h[i]) - mh);
  }
  return sxy / sxx;
}

// The measured order of integrate(n) -> error over n = n0, 2 n0, ..., 16 n0 on [0, T].
template <class Error>
double measured_order(double T, int n0, Error error) {
  std::vector<double> h, err;
  for (int n = n0; n <= 16 * n0; n *= 2) {
    h.push_back(T / n);
    err.push_back(error(n));
  }
  return fitted_order(h, err);
}

// ---- problem (b), and (a) as its special case b = 0 ------------------------------------
template <class G>
struct TimeVarying {
  using Tangent = typename G::Tangent;
  G x0;
  Tangent b, c;

  explicit TimeVarying(std::uint64_t salt, double size = 0.8) {
    auto urbg = liekit_test::make_rng(salt);
    x0 = G::Random(urbg);
    b = liekit_test::tangent_with_angle<G>(urbg, size, size);
    // different angles: on SE2 equal rotation rates of b and c make Heun and CF4 exact
    c = liekit_test::tangent_with_angle<G>(urbg, 0.6 * size, size);
  }
  // a(t) = Ad_{exp(t b)} c, generic in the scalar
  auto velocity() const {
    return [b = b, c = c](const auto& t) {
      using S = std::remove_cvref_t<decltype(t)>;
      using GS = Rebind<G, S>;
      return (GS::exp(t * b.template cast<S>()).Ad() * c.template cast<S>()).eval();
    };
  }
  auto rhs() const {
    return [a = velocity()](const auto& t, const auto&) { return a(t); };
  }
  G exact(double t) const { return x0 * G::exp(t * (b + c)) * G::exp(-t * b); }
};

// A state-dependent right-hand side for any group: a pull of strength k towards the identity on
// top of (b).  Smooth while the state stays inside the injectivity radius of log (|log x| < 2
// here).  With k = 0 and b = 0 it is the constant c, exactly (0 * log x = 0).
template <class G>
auto pulled(const TimeVarying<G>& p, double k) {
  return [a = p.velocity(), k](const double& t, const G& x) ->
         typename G::Tangent { return a(t) - k * x.log(); };
}

// ---- problem (c): the free rigid body ----------------------------------------------------
const Eigen::Vector3d kInertia(1.0, 2.0, 3.0);  // principal moments J

// (R, w)' = (w, J^-1 ((J w) x w)): body rates drive R; Euler's equations drive w.
auto rigid_body() {
  return [](const double&, const RigidBody& x) {
    const Eigen::Vector3d w = x.get<1>().vector();
    Eigen::Matrix<double, 6, 1> v;
    v << w, kInertia.cwiseProduct(w).cross(w).cwiseQuotient(kInertia);
    return v;
  };
}
// d^r f / d(R, w): f does not depend on R; d/dw of J^-1 ((J w) x w) = J^-1 ([J w]x - [w]x J).
auto rigid_body_jacobian() {
  return [](const double&, const RigidBody& x) {
    const Eigen::Vector3d w = x.get<1>().vector();
    Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
    D.block<3, 3>(0, 3).setIdentity();
    D.block<3, 3>(3, 3) =
        kInertia.cwiseInverse().asDiagonal() *
        (SO3d::hat(kInertia.cwiseProduct(w)) - SO3d::hat(w) * kInertia.asDiagonal());
    return D;
  };
}
double energy(const RigidBody& x) {
  const Eigen::Vector3d w = x.get<1>().vector();
  return 0.5 * w.dot(kInertia.cwiseProduct(w));
}
Eigen::Vector3d world_momentum(const RigidBody& x) {
  return x.get<0>().rotation_matrix() * kInertia.cwiseProduct(x.get<1>().vector());
}
// Tumbling: w0 close to the (unstable) intermediate axis, so every component varies.
RigidBody rigid_body_start() {
  return RigidBody::from_parts(SO3d::exp(Eigen::Vector3d(0.3, -0.2, 0.5)),
                               R3d::from_vector(Eigen::Vector3d(0.4, 1.2, -0.3)));
}

// ---- typed tests over the groups ---------------------------------------------------------
template <class G>
class OdeOnGroups : public ::testing::Test {};
using Groups = ::testing::Types<SO3d, SE3d, SE2d, RigidBody>;
TYPED_TEST_SUITE(OdeOnGroups, Groups, liekit_test::GroupNames);

// (a): every method reproduces x0 exp(t a) for constant a (all stages see the same a and
// commuting increments), up to rounding: 50 steps of one exp and one compose each, a few eps
// apiece, give ~1e-14; 1e-12 leaves a factor 100.  (b) with b = 0 is the constant c, through
// the same right-hand side type as the other tests (one instantiation per method).
TYPED_TEST(OdeOnGroups, ConstantVelocityIsExactUpToRounding) {
  using G = TypeParam;
  TimeVarying<G> p(11);
  p.b.setZero();
  const G exact = p.x0 * G::exp(2.0 * p.c);
  for_each_method([&](auto method) {
    using M = decltype(method);
    EXPECT_TRUE(GroupNear(ode::integrate<M>(p.rhs(), 0.0, p.x0, 2.0, 50), exact, 1e-12)) << M::name;
  });
  const G x = ode::integrate<ode::Magnus4>(p.velocity(), 0.0, p.x0, 2.0, 50);
  EXPECT_TRUE(GroupNear(x, exact, 1e-12)) << "Magnus4";
}

// (b): the measured order of every method, Magnus4 included, on steps h = 1/8 ... 1/128.
TYPED_TEST(OdeOnGroups, OrderOnTimeVaryingVelocity) {
  using G = TypeParam;
  const TimeVarying<G> p(12);
  const G exact = p.exact(1.0);
  for_each_method([&](auto method) {
    using M = decltype(method);
    const double order = measured_order(1.0, 8, [&](int n) {
      return (ode::integrate<M>(p.rhs(), 0.0, p.x0, 1.0, n) - exact).norm();
    });
    EXPECT_NEAR(order, M::order, 0.2) << M::name;
  });
  const double order = measured_order(1.0, 8, [&](int n) {
    return (ode::integrate<ode::Magnus4>(p.velocity(), 0.0, p.x0, 1.0, n) - exact).norm();
  });
  EXPECT_NEAR(order, 4, 0.2) << "Magnus4";
}

// Magnus4 and RKMK4 are both fourth order on (b): at h = 1/64 each is within ~1e-10 of the
// exact solution (measured 2e-11 .. 3e-10), so they agree to 1e-9.
TYPED_TEST(OdeOnGroups, MagnusAgreesWithRKMK4) {
  using G = TypeParam;
  const TimeVarying<G> p(13);
  const G magnus = ode::integrate<ode::Magnus4>(p.velocity(), 0.0, p.x0, 1.0, 64);
  const G rkmk = ode::integrate<ode::RKMK4>(p.rhs(), 0.0, p.x0, 1.0, 64);
  EXPECT_TRUE(GroupNear(magnus, rkmk, 1e-9));
  EXPECT_TRUE(GroupNear(magnus, p.exact(1.0), 1e-9));
}

// The adaptive DP5(4) over tolerances 1e-4 .. 1e-10 (rtol = atol = tol) on (b) over [0, 3]:
// the global error at t1 and the dense output at three points inside every step stay within
// 10 tol.  Each accepted step has scaled RMS error <= 1 with scales tol (1 + |log x|_i) <=
// (1 + pi) tol, and the order-5 solution carried forward is more accurate than the order-4
// estimate; measured 0.8 .. 5 tol.
TYPED_TEST(OdeOnGroups, AdaptiveMeetsToleranceWithDenseOutput) {
  using G = TypeParam;
  const TimeVarying<G> p(14, 1.5);
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    ode::AdaptiveOptions<double> opt;
    opt.rtol = opt.atol = tol;
    double dense_error = 0;
    int observed = 0;
    const auto r =
        ode::integrate_adaptive(p.rhs(), 0.0, p.x0, 3.0, opt, [&](const ode::DenseStep<G>& step) {
          ++observed;
          for (double s : {0.25, 0.5, 0.75}) {
            const double t = step.t0() + s * (step.t1() - step.t0());
            dense_error = std::max(dense_error, (step(t) - p.exact(t)).norm());
          }
          // the ends of the interpolant are the step's end points, to rounding
          EXPECT_TRUE(GroupNear(step(step.t0()), step.x0(), 1e-14));
          EXPECT_TRUE(GroupNear(step(step.t1()), step.x1(), 1e-13));
        });
    ASSERT_TRUE(r.ok()) << ode::to_string(r.status);
    EXPECT_EQ(r.t, 3.0);
    EXPECT_LE((r.x - p.exact(3.0)).norm(), 10 * tol) << "tol " << tol;
    EXPECT_LE(dense_error, 10 * tol) << "tol " << tol;
    EXPECT_EQ(observed, r.accepted);
    // FSAL: 6 evaluations per attempted step, plus f(t0, x0) and the initial-step probe
    EXPECT_EQ(r.evaluations, 6 * (r.accepted + r.rejected) + 2);
  }
}

// S(t) = d^r x(t) / d x0 against central differences of the integrated flow (same method, same
// steps) on the state-dependent pulled (b).  Central differences with step 1e-5 are accurate
// to ~1e-10 relative (truncation eps^2 |S'''| / 6, rounding 1e-16 / 1e-5); the variational
// equation integrated by RKMK4 differs from the derivative of the discrete flow by O(h^4) = 1e-8
// at h = 0.01: 1e-7 relative.  d^r f_x is numerical here (the default).
//
// Example 6.1: f = a constant gives S(t) = Ad_{exp(-t a)} (6.18).  The S part is then classical
// RK4 on the linear S' = -ad_a S, whose relative error is ~ T |w|^5 h^4 / 120 (|w| ~ 1 the
// rotation rate) = 1e-10 at T = 2, h = 0.01: 1e-8.  Same right-hand side with k = 0, b = 0.
TYPED_TEST(OdeOnGroups, Sensitivity) {
  using G = TypeParam;
  TimeVarying<G> p(15, 0.5);
  p.x0 = G::exp(p.b);  // well inside the injectivity radius, where log is smooth
  const auto f = pulled(p, 0.5);
  const auto flow = [&](const G& x0) { return ode::integrate<ode::RKMK4>(f, 0.0, x0, 1.0, 100); };
  const auto sens = ode::integrate_sensitivity<ode::RKMK4>(f, 0.0, p.x0, 1.0, 100);
  EXPECT_TRUE(GroupNear(sens.x, flow(p.x0), 1e-15));  // the state is integrated as without S
  typename G::Jacobian fd;
  const double eps = 1e-5;
  for (int i = 0; i < G::Dof; ++i) {
    const typename G::Tangent d = eps * G::Tangent::Unit(i);
    fd.col(i) = (flow(p.x0 + d) - flow(p.x0 + typename G::Tangent(-d))) / (2 * eps);
  }
  EXPECT_LE(liekit_test::strict_rel_err(sens.S, fd), 1e-7);

  p.b.setZero();
  const auto constant = ode::integrate_sensitivity<ode::RKMK4>(pulled(p, 0.0), 0.0, p.x0, 2.0, 200);
  EXPECT_TRUE(MatrixNear(constant.S, G::exp(-2.0 * p.c).Ad(), 1e-8));
}

// ---- the free rigid body -----------------------------------------------------------------
// Order of every method against RKMK4 with 16384 steps (error ~1e-17, from the measured 2e-9 at
// 256 steps and h^4), on [0, 4] with 16 .. 256 steps.
TEST(OdeRigidBody, OrderAgainstFineReference) {
  const RigidBody x0 = rigid_body_start();
  const RigidBody ref = ode::integrate<ode::RKMK4>(rigid_body(), 0.0, x0, 4.0, 16384);
  for_each_method([&](auto method) {
    using M = decltype(method);
    const double order = measured_order(4.0, 16, [&](int n) {
      return (ode::integrate<M>(rigid_body(), 0.0, x0, 4.0, n) - ref).norm();
    });
    EXPECT_NEAR(order, M::order, 0.2) << M::name;
  });
}

// Energy 0.5 w.J w and world angular momentum R J w are invariants of the exact flow; none of
// the methods preserves them exactly, so their drift over [0, 20] at h = 0.01 is bounded per
// method, at about 3x the measured value (drift ~ T h^p).
TEST(OdeRigidBody, InvariantDriftIsBoundedPerMethod) {
  struct Bound {
    double energy, momentum;
  };
  const RigidBody x0 = rigid_body_start();
  const double e0 = energy(x0);
  const Eigen::Vector3d l0 = world_momentum(x0);
  const auto drift = [&](auto method, Bound bound) {
    using M = decltype(method);
    double de = 0, dl = 0;
    ode::integrate<M>(rigid_body(), 0.0, x0, 20.0, 2000, [&](double, const RigidBody& x) {
      de = std::max(de, std::abs(energy(x) - e0) / e0);
      dl = std::max(dl, (world_momentum(x) - l0).norm() / l0.norm());
    });
    EXPECT_LE(de, bound.energy) << M::name;
    EXPECT_LE(dl, bound.momentum) << M::name;
  };
  // measured: Euler 4.5e-2 / 2.3e-2, Heun 6.1e-7 / 3.9e-5, RKMK2 1.3e-5 / 3.9e-5,
  // CG3 2.1e-7 / 1.3e-7, RKMK4 1.1e-11 / 4.9e-10, CF4 1.1e-11 / 4.6e-10
  drift(ode::Euler{}, {0.15, 0.07});
  drift(ode::Heun{}, {2e-6, 1.2e-4});
  drift(ode::RKMK2{}, {4e-5, 1.2e-4});
  drift(ode::CG3{}, {7e-7, 4e-7});
  drift(ode::RKMK4{}, {4e-11, 1.5e-9});
  drift(ode::CF4{}, {4e-11, 1.5e-9});
}

// The sensitivity with the analytic d^r f_x agrees with the numerical one and with central
// differences of the flow (tolerances as in SensitivityMatchesFiniteDifferencesOfTheFlow; the
// two Jacobians differ by the ~1e-13 error of the extrapolated differences).
TEST(OdeRigidBody, SensitivityWithAnalyticJacobian) {
  const RigidBody x0 = rigid_body_start();
  const auto flow = [&](const RigidBody& y) {
    return ode::integrate<ode::RKMK4>(rigid_body(), 0.0, y, 2.0, 200);
  };
  const auto analytic = ode::integrate_sensitivity<ode::RKMK4>(rigid_body(), rigid_body_jacobian(),
                                                               0.0, x0, 2.0, 200);
  const auto numerical = ode::integrate_sensitivity<ode::RKMK4>(rigid_body(), 0.0, x0, 2.0, 200);
  RigidBody::Jacobian fd;
  const double eps = 1e-5;
  for (int i = 0; i < 6; ++i) {
    const RigidBody::Tangent d = eps * RigidBody::Tangent::Unit(i);
    fd.col(i) = (flow(x0 + d) - flow(x0 + RigidBody::Tangent(-d))) / (2 * eps);
  }
  EXPECT_LE(liekit_test::strict_rel_err(analytic.S, fd), 1e-7);
  EXPECT_LE(liekit_test::strict_rel_err(numerical.S, analytic.S), 1e-11);
}

// Remark 6.1: a parameter p is a state with p' = 0.  On Bundle<SO3, R3> with
// R' = R (p + 0.5 R^T e_z + (sin t, 0, 0))^, the upper-right block of S is d^r R(t) / dp;
// compared with central differences in p (tolerance as above).
TEST(OdeSensitivity, ParameterSensitivityFromTheExtendedState) {
  using X = Bundle<SO3d, R3d>;  // (R, p)
  const auto f = [](const double& t, const X& z) {
    const Eigen::Vector3d p = z.get<1>().vector();
    const Eigen::Matrix3d R = z.get<0>().rotation_matrix();
    Eigen::Matrix<double, 6, 1> v;
    v << p + 0.5 * R.transpose().col(2) + Eigen::Vector3d(std::sin(t), 0, 0),
        Eigen::Vector3d::Zero();
    return v;
  };
  const X z0 = X::from_parts(SO3d::exp(Eigen::Vector3d(0.1, 0.2, 0.3)),
                             R3d::from_vector(Eigen::Vector3d(0.3, -0.6, 0.2)));
  const auto s = ode::integrate_sensitivity<ode::RKMK4>(f, 0.0, z0, 2.0, 200);
  Eigen::Matrix3d fd;
  const double eps = 1e-5;
  for (int j = 0; j < 3; ++j) {
    X zp = z0, zm = z0;
    zp.get<1>().vector()(j) += eps;
    zm.get<1>().vector()(j) -= eps;
    fd.col(j) = (ode::integrate<ode::RKMK4>(f, 0.0, zp, 2.0, 200).get<0>() -
                 ode::integrate<ode::RKMK4>(f, 0.0, zm, 2.0, 200).get<0>()) /
                (2 * eps);
  }
  EXPECT_LE(liekit_test::strict_rel_err(Eigen::Matrix3d(s.S.block<3, 3>(0, 3)), fd), 1e-7);
  // p never moves, so its rows of S stay (0, I) exactly
  EXPECT_TRUE((s.S.bottomLeftCorner<3, 3>().isZero(0.0)));
  EXPECT_TRUE((s.S.bottomRightCorner<3, 3>().isIdentity(0.0)));
}

// ---- Magnus: the sign of the commutator ----------------------------------------------------
// For x' = x a^ the second Magnus term is +sqrt(3)/12 h^2 [a1, a2] (ode.hpp).  The sign of the
// left form (notes (6.27)/(6.32), x' = a^ x) leaves only order 2 here: the sign matters and
// liekit's is the right one.
TEST(OdeMagnus, LeftFormSignDropsToSecondOrder) {
  const TimeVarying<SO3d> p(17);
  const auto a = p.velocity();
  const auto left_sign_step = [&](double t, const SO3d& x, double h) {
    const double d = std::sqrt(3.0) / 6 * h;
    const Eigen::Vector3d a1 = a(t + h / 2 - d), a2 = a(t + h / 2 + d);
    return x +
           Eigen::Vector3d(h / 2 * (a1 + a2) - std::sqrt(3.0) / 12 * h * h * SO3d::bracket(a1, a2));
  };
  const double order = measured_order(1.0, 8, [&](int n) {
    SO3d x = p.x0;
    for (int k = 0; k < n; ++k) x = left_sign_step(k * (1.0 / n), x, 1.0 / n);
    return (x - p.exact(1.0)).norm();
  });
  EXPECT_NEAR(order, 2, 0.2);
}

// ---- the state stays on the group ---------------------------------------------------------
// 1e6 Euler steps on SE3 and 1e6 RKMK4 steps on SO3 (a state-dependent rate, no trigonometry in
// f), 2e5 of the latter in the sanitizer build (LIEKIT_TEST_LITE), where 1e6 takes 12 s of CPU.
// x (+) a = x exp(a) composes two group elements per step, whose rounding adds up as a random
// walk (~sqrt(1e6) eps = 2e-13; measured 1.8e-13 for 1e6 RKMK4 steps, 5.6e-14 for Euler), with
// no systematic drift.
TEST(OdeOnGroup, MillionStepsStayOnTheGroup) {
  const auto w = [](const double&, const SO3d& R) {
    return (Eigen::Vector3d(0.5, -0.3, 0.8) + 0.2 * R.rotation_matrix().row(2).transpose()).eval();
  };
#ifndef LIEKIT_TEST_LITE
  const int rkmk4_steps = 1000000;
#else
  const int rkmk4_steps = 200000;
#endif
  const SO3d R = ode::integrate<ode::RKMK4>(w, 0.0, SO3d::exp(Eigen::Vector3d(1, 2, 0.3)),
                                            rkmk4_steps / 1000.0, rkmk4_steps);
  const Eigen::Matrix3d M = R.rotation_matrix();
  EXPECT_LE((M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(M.determinant(), 1.0, 1e-12);

  const auto v = [](const double&, const SE3d& X) {
    SE3d::Tangent t;
    t << 1, 0.2, 0, 0.3 * X.rotation_matrix().row(2).transpose() + Eigen::Vector3d(0.1, 0.5, -0.2);
    return t;
  };
  const SE3d X = ode::integrate<ode::Euler>(v, 0.0, SE3d::Random(), 1e3, 1000000);
  EXPECT_LE(std::abs(X.coeffs().tail<4>().norm() - 1), 1e-12);
}

// ---- adaptive: limits and statuses --------------------------------------------------------
TEST(OdeAdaptive, MaxStepsStopsWithStatus) {
  const TimeVarying<SO3d> p(18);
  ode::AdaptiveOptions<double> opt;
  opt.rtol = opt.atol = 1e-10;
  opt.max_steps = 5;
  const auto r = ode::integrate_adaptive(p.rhs(), 0.0, p.x0, 100.0, opt);
  EXPECT_EQ(r.status, ode::Status::MaxStepsReached);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.accepted + r.rejected, 5);
  EXPECT_GT(r.t, 0.0);
  EXPECT_LT(r.t, 100.0);
  // what it returns is the solution at the time it reached (10 tol, as above)
  EXPECT_LE((r.x - p.exact(r.t)).norm(), 1e-9);
}

// A right-hand side that turns NaN at t > 0.5: no NaN ever reaches the state; the integrator
// stops before 0.5 with a status saying why.
TEST(OdeAdaptive, NaNNeverBecomesAnAnswer) {
  const TimeVarying<SE3d> p(19);
  const auto a = p.velocity();
  const auto f = [&](const double& t, const SE3d&) -> SE3d::Tangent {
    return t > 0.5 ? SE3d::Tangent::Constant(std::numeric_limits<double>::quiet_NaN()) : a(t);
  };
  ode::AdaptiveOptions<double> opt;
  opt.max_steps = 2000;
  const auto r = ode::integrate_adaptive(f, 0.0, p.x0, 1.0, opt);
  EXPECT_NE(r.status, ode::Status::Success);
  EXPECT_LE(r.t, 0.5);
  EXPECT_TRUE(r.x.coeffs().allFinite());
  EXPECT_LE((r.x - p.exact(r.t)).norm(), 1e-5);

  const auto nan_at_start = ode::integrate_adaptive(f, 0.6, p.x0, 1.0);
  EXPECT_EQ(nan_at_start.status, ode::Status::NonFinite);
  EXPECT_TRUE(liekit_test::SameCoeffs(nan_at_start.x, p.x0));
}

// Backwards in time: from the exact x(2) to t = 0 recovers x0 (10 tol as above).
TEST(OdeAdaptive, IntegratesBackwards) {
  const TimeVarying<SE3d> p(20, 1.5);
  ode::AdaptiveOptions<double> opt;
  opt.rtol = opt.atol = 1e-9;
  const auto r = ode::integrate_adaptive(p.rhs(), 2.0, p.exact(2.0), 0.0, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.t, 0.0);
  EXPECT_TRUE(GroupNear(r.x, p.x0, 1e-8));
}

// ---- API details --------------------------------------------------------------------------
TEST(OdeApi, IntegrateObservesEveryStepAndAcceptsMaps) {
  const TimeVarying<SO3d> p(21);
  std::vector<double> times;
  const SO3d x = ode::integrate<ode::CF4>(p.rhs(), 0.0, p.x0, 1.0, 10,
                                          [&](double t, const SO3d&) { times.push_back(t); });
  ASSERT_EQ(times.size(), 11u);
  EXPECT_EQ(times.front(), 0.0);
  EXPECT_EQ(times.back(), 1.0);
  for (int k = 0; k <= 10; ++k) EXPECT_NEAR(times[k], 0.1 * k, 1e-15);
  // a Map over the same coefficients takes the same path, bit for bit
  const Eigen::Map<const SO3d> view(p.x0.data());
  EXPECT_TRUE(liekit_test::SameCoeffs(ode::integrate<ode::CF4>(p.rhs(), 0.0, view, 1.0, 10), x));
  EXPECT_TRUE(liekit_test::SameCoeffs(ode::step<ode::RKMK4>(p.rhs(), 0.0, view, 0.1),
                                      ode::step<ode::RKMK4>(p.rhs(), 0.0, p.x0, 0.1)));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { ode::integrate<ode::Euler>(p.rhs(), 0.0, p.x0, 1.0, 0); },
      {"ode::integrate", "n_steps must be >= 1, got 0"}));
}

// The same generic right-hand side on SO3f: RKMK4 with 50 steps on (b).  The truncation error
// at h = 0.02 is ~1e-10 (double, measured), so what is left is float rounding: ~10 roundings of
// eps = 6e-8 per step, random over 50 steps, ~1e-6; 1e-5.
TEST(OdeFloat, RKMK4InSinglePrecision) {
  const TimeVarying<SO3d> p(22);
  const SO3f x0 = p.x0.cast<float>();
  const SO3f x = ode::integrate<ode::RKMK4>(p.rhs(), 0.0f, x0, 1.0f, 50);
  EXPECT_TRUE(GroupNear(x.cast<double>(), p.exact(1.0), 1e-5));
  EXPECT_FALSE(GroupNear(x.cast<double>(), p.exact(1.0), 1e-9));  // float, not double
}

}  // namespace test_ode

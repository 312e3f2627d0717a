// Tests of dynamics.hpp / ceres/linearization.hpp: linearization about a nominal trajectory
// (notes 6.1).
//
// Three systems: a unicycle on SE2, a heavy rigid body (attitude and body rate, torque input) on
// Bundle<SO3, R3>, and an SE3 kinematic system with a world-frame velocity input.  Each provides
// its Jacobians analytically; the checks are independent of the library's formula for A:
//  * (6.10) against the time derivative of X (-) X_l along the true flows (central differences);
//  * A, B, E analytic = numerical = autodiff of the whole of (6.10);
//  * the LTV system follows the nonlinear error to second order in its size, (6.12) does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <type_traits>
#include <vector>

#include "liekit/ceres/linearization.hpp"
#include "liekit/dynamics.hpp"
#include "liekit/liekit.hpp"
#include "liekit/ode.hpp"
#include "test_kit.hpp"

namespace test_linearization {

using liekit::Bundle;
using liekit::R3d;
using liekit::SE2d;
using liekit::SE3d;
using liekit::SO3d;
using liekit_test::MatrixNear;

template <class T>
Eigen::Matrix<T, 3, 3> skew(const Eigen::Matrix<T, 3, 1>& w) {
  Eigen::Matrix<T, 3, 3> S;
  S << T(0), -w(2), w(1), w(2), T(0), -w(0), -w(1), w(0), T(0);
  return S;
}

// d^r X = (v, 0, omega), u = (v, omega).
struct Unicycle {
  using G = SE2d;
  static constexpr int NU = 2;
  template <class X, class U>
  auto operator()(double, const X&, const U& u) const {
    using T = typename X::Scalar;
    return typename X::Tangent(u(0), T(0), u(1));
  }
  G::Tangent operator()(double t, const G& x, const Eigen::Vector2d& u, G::Jacobian* J_x,
                        Eigen::Matrix<double, 3, 2>* J_u) const {
    if (J_x) J_x->setZero();
    if (J_u) *J_u << 1, 0, 0, 0, 0, 1;
    return (*this)(t, x, u);
  }
  static Eigen::Vector2d nominal_input(double t) {
    return {1 + 0.3 * std::sin(t), 0.5 * std::cos(0.7 * t)};
  }
};

// A heavy rigid body: state (R, w) with body rate w, torque input u;
//   d^r R = w,  I dw/dt = u + m r_c x (R^T g) - w x I w.
struct HeavyBody {
  using G = Bundle<SO3d, R3d>;
  static constexpr int NU = 3;
  static Eigen::Matrix3d inertia() { return Eigen::Vector3d(0.5, 0.8, 1.1).asDiagonal(); }
  static Eigen::Vector3d mrc() { return {0.05, -0.02, 0.1}; }  // m r_c [kg m]
  static Eigen::Vector3d gravity() { return {0, 0, -9.81}; }
  template <class X, class U>
  auto operator()(double, const X& x, const U& u) const {
    using T = typename X::Scalar;
    using V3 = Eigen::Matrix<T, 3, 1>;
    const auto R = x.template get<0>();
    const V3 w = x.template get<1>().coeffs();
    const Eigen::Matrix<T, 3, 3> I = inertia().cast<T>();
    const V3 g_body = R.inverse().act(gravity().cast<T>());
    const V3 torque = u + mrc().cast<T>().cross(g_body) - w.cross(I * w);
    typename X::Tangent d;
    d << w, I.inverse() * torque;
    return d;
  }
  G::Tangent operator()(double t, const G& x, const Eigen::Vector3d& u, G::Jacobian* J_x,
                        Eigen::Matrix<double, 6, 3>* J_u) const {
    const Eigen::Matrix3d I = inertia(), Iinv = I.inverse();
    const Eigen::Vector3d w = x.get<1>().coeffs();
    if (J_x) {
      // (R exp(d))^T g = R^T g + (R^T g)^ d + O(d^2)
      const Eigen::Vector3d g_body = x.get<0>().inverse().act(gravity());
      J_x->setZero();
      J_x->topRightCorner<3, 3>().setIdentity();
      J_x->bottomLeftCorner<3, 3>() = Iinv * skew(mrc()) * skew(g_body);
      J_x->bottomRightCorner<3, 3>() = Iinv * (skew(Eigen::Vector3d(I * w)) - skew(w) * I);
    }
    if (J_u) {
      J_u->setZero();
      J_u->bottomRows<3>() = Iinv;
    }
    return (*this)(t, x, u);
  }
  static Eigen::Vector3d nominal_input(double t) {
    return {0.1 * std::sin(t), 0.2 * std::cos(t), 0.05};
  }
};

// SE3 kinematics with the linear velocity given in the world frame and the angular one in the
// body frame: d^r X = (R^T u_v, u_w).
struct Kinematic3d {
  using G = SE3d;
  static constexpr int NU = 6;
  template <class X, class U>
  auto operator()(double, const X& x, const U& u) const {
    typename X::Tangent d;
    d << x.so3().inverse().act(Eigen::Matrix<typename X::Scalar, 3, 1>(u.template head<3>())),
        u.template tail<3>();
    return d;
  }
  G::Tangent operator()(double t, const G& x, const Eigen::Matrix<double, 6, 1>& u,
                        G::Jacobian* J_x, Eigen::Matrix<double, 6, 6>* J_u) const {
    const Eigen::Matrix3d Rt = x.so3().inverse().matrix();
    if (J_x) {
      J_x->setZero();
      J_x->topRightCorner<3, 3>() = skew(Eigen::Vector3d(Rt * u.head<3>()));
    }
    if (J_u) {
      J_u->setZero();
      J_u->topLeftCorner<3, 3>() = Rt;
      J_u->bottomRightCorner<3, 3>().setIdentity();
    }
    return (*this)(t, x, u);
  }
  static Eigen::Matrix<double, 6, 1> nominal_input(double t) {
    Eigen::Matrix<double, 6, 1> u;
    u << std::cos(t), std::sin(t), 0.2, 0.3, -0.2 * std::sin(t), 0.5;
    return u;
  }
};

// The plain form only: linearize() must fall back to numerical differences.
template <class System>
struct PlainOnly {
  template <class X, class U>
  auto operator()(double t, const X& x, const U& u) const {
    return System{}(t, x, u);
  }
};

template <class System>
class Linearization : public ::testing::Test {};
using Systems = ::testing::Types<Unicycle, HeavyBody, Kinematic3d>;
TYPED_TEST_SUITE(Linearization, Systems);

template <class System>
struct Point {
  using G = typename System::G;
  using U = Eigen::Matrix<double, System::NU, 1>;
  G x;
  U u;
  typename G::Tangent xi, a;
};

// Random nominal states, inputs, nominal velocities (xi != f: E != 0) and errors.
template <class System>
std::vector<Point<System>> points(int n) {
  using G = typename System::G;
  auto urbg = liekit_test::make_rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Point<System>> out;
  for (int i = 0; i < n; ++i) {
    Point<System> p;
    p.x = G::Random(urbg);
    for (int k = 0; k < System::NU; ++k) p.u(k) = g(urbg);
    for (int k = 0; k < G::Dof; ++k) p.xi(k) = g(urbg), p.a(k) = 0.3 * g(urbg);
    out.push_back(p);
  }
  return out;
}

// (6.10) is the time derivative of a_e = X (-) X_l with X, X_l moving with velocities
// f(X) and xi_l.  X exp(h f(X)) differs from the flow by O(h^2) terms that are even in h, so
// the central difference in h is exact to O(h^2); numerical_jacobian extrapolates it
// (Richardson), leaving ~1e-11 relative: 1e-8 covers |f| ~ 10 (the heavy body's gravity).
TYPED_TEST(Linearization, ErrorDynamicsIsTheTimeDerivativeOfTheError) {
  using G = typename TypeParam::G;
  const TypeParam f;
  for (const auto& p : points<TypeParam>(5)) {
    const G X = p.x + p.a;
    const typename G::Tangent fX = f(0.0, X, p.u);
    const auto a_of_h = [&](const Eigen::Matrix<double, 1, 1>& h) {
      return ((X + h(0) * fX) - (p.x + h(0) * p.xi)).eval();
    };
    const Eigen::Matrix<double, G::Dof, 1> rate =
        liekit::numerical_jacobian(a_of_h, Eigen::Matrix<double, 1, 1>::Zero());
    const auto model = liekit::error_dynamics(
        f, 0.0, p.x, p.u, p.xi, p.a, Eigen::Matrix<double, TypeParam::NU, 1>::Zero().eval());
    EXPECT_TRUE(MatrixNear(model, rate, 1e-8));
  }
}

// Analytic (the closed form A = d^r f_X - ad_f/2 - ad_xi/2 with the user's Jacobians),
// numerical, and autodiff of the whole of (6.10) agree.  Analytic vs autodiff: both exact up
// to rounding in a few dozen operations on O(10) numbers, 1e-12; numerical: extrapolated
// central differences, ~1e-12 of the O(10) derivatives, 1e-9.
TYPED_TEST(Linearization, AnalyticNumericalAndAutodiffAgree) {
  const TypeParam f;
  for (const auto& p : points<TypeParam>(5)) {
    const auto an = liekit::linearize(f, 0.0, p.x, p.u, p.xi);
    const auto ad = liekit::linearize_autodiff(f, 0.0, p.x, p.u, p.xi);
    const auto nu = liekit::linearize(PlainOnly<TypeParam>{}, 0.0, p.x, p.u, p.xi);
    EXPECT_TRUE(MatrixNear(an.A, ad.A, 1e-12));
    EXPECT_TRUE(MatrixNear(an.B, ad.B, 1e-12));
    EXPECT_TRUE(MatrixNear(an.E, ad.E, 1e-12));
    EXPECT_TRUE(MatrixNear(nu.A, an.A, 1e-9));
    EXPECT_TRUE(MatrixNear(nu.B, an.B, 1e-9));
    EXPECT_TRUE(MatrixNear(nu.E, an.E, 1e-12));
    // A is also the derivative of the error dynamics by central differences (1e-9 as above).
    const auto rate = [&](const typename TypeParam::G::Tangent& a) {
      return liekit::error_dynamics(f, 0.0, p.x, p.u, p.xi, a,
                                    Eigen::Matrix<double, TypeParam::NU, 1>::Zero().eval());
    };
    EXPECT_TRUE(MatrixNear(liekit::numerical_jacobian(rate, p.a.Zero().eval()), an.A, 1e-9));
    // The notes' (6.12) misses -ad_xi/2: it is off by a matrix of the size of ad_xi.
    using G = typename TypeParam::G;
    const typename G::Jacobian A_notes = an.A + 0.5 * G::ad(p.xi);
    EXPECT_GT((A_notes - ad.A).norm(), 0.4 * G::ad(p.xi).norm());
  }
}

// On a solution nominal the two-argument linearize sets xi_l = f and E = 0 exactly.
TYPED_TEST(Linearization, NominalSolutionHasNoResidual) {
  const TypeParam f;
  for (const auto& p : points<TypeParam>(3)) {
    const auto lin = liekit::linearize(f, 0.0, p.x, p.u);
    EXPECT_EQ(lin.E.norm(), 0.0);
    EXPECT_TRUE(MatrixNear(lin.A, liekit::linearize(f, 0.0, p.x, p.u, f(0.0, p.x, p.u)).A, 0.0));
  }
}

// One Runge-Kutta-Munthe-Kaas step of order 4 for d^r X = F(t, X): X exp(Omega), with
// Omega' = dr_expinv(Omega) F(t, X exp(Omega)) integrated by the classical RK4.
template <class G, class F>
G rkmk4(const G& x, double t, double h, F&& F_) {
  using T = typename G::Tangent;
  const T k1 = F_(t, x);
  const T o2 = 0.5 * h * k1;
  const T k2 = G::dr_expinv(o2) * F_(t + 0.5 * h, x + o2);
  const T o3 = 0.5 * h * k2;
  const T k3 = G::dr_expinv(o3) * F_(t + 0.5 * h, x + o3);
  const T o4 = h * k3;
  const T k4 = G::dr_expinv(o4) * F_(t + h, x + o4);
  return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}

// The largest |a_LTV(t) - (X(t) (-) X_l(t))| over t in [0, 2] for an initial error eps d and
// an input error eps w; `notes` uses A as printed in (6.12).
template <class System>
double ltv_error(double eps, bool notes) {
  using G = typename System::G;
  constexpr int n = G::Dof;
  using Rn = liekit::Rn<double, n>;
  using State = Bundle<G, G, Rn>;  // nominal, true, LTV error
  using U = Eigen::Matrix<double, System::NU, 1>;
  const System f;
  auto urbg = liekit_test::make_rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  typename G::Tangent d;
  U w;
  for (int k = 0; k < n; ++k) d(k) = g(urbg);
  for (int k = 0; k < System::NU; ++k) w(k) = g(urbg);
  const G X0 = G::Random(urbg);
  const typename G::Tangent a0 = eps * d / d.norm();
  const U u_e = eps * w / w.norm();

  const auto field = [&](double t, const State& s) {
    const G Xl(s.template get<0>()), X(s.template get<1>());
    const typename G::Tangent a = s.template get<2>().coeffs();
    const U ul = System::nominal_input(t);
    const auto lin = liekit::linearize(f, t, Xl, ul);
    typename G::Jacobian A = lin.A;
    if (notes) A += 0.5 * G::ad(f(t, Xl, ul));
    typename State::Tangent out;
    out << f(t, Xl, ul), f(t, X, U(ul + u_e)), A * a + lin.B * u_e + lin.E;
    return out;
  };
  State s = State::from_parts(X0, X0 + a0, Rn::from_vector(a0));
  double worst = 0;
  const double h = 0.01;
  for (int k = 0; k < 200; ++k) {
    s = rkmk4(s, k * h, h, field);
    const G Xl(s.template get<0>()), X(s.template get<1>());
    const Eigen::Matrix<double, n, 1> a_true = X - Xl;
    worst = std::max(worst,
                     (Eigen::Matrix<double, n, 1>(s.template get<2>().coeffs()) - a_true).norm());
  }
  return worst;
}

// The LTV error is second order: halving eps divides it by ~4 (3 to 5.5 leaves room for the
// third-order terms at eps = 1e-3) and it stays below 10 eps^2 (the second-order
// coefficients of these systems are O(1) over 2 s).  The integration error, ~eps h^4 ~ 1e-11,
// is negligible.  With (6.12) as printed the error is first order: at least 100 times larger.
TYPED_TEST(Linearization, LtvSystemFollowsTheNonlinearErrorToSecondOrder) {
  const double eps = 1e-3;
  const double e1 = ltv_error<TypeParam>(eps, false);
  const double e2 = ltv_error<TypeParam>(eps / 2, false);
  EXPECT_LT(e1, 10 * eps * eps);
  EXPECT_GT(e1 / e2, 3.0);
  EXPECT_LT(e1 / e2, 5.5);
  const double e_notes = ltv_error<TypeParam>(eps, true);
  EXPECT_GT(e_notes, 100 * e1) << "e = " << e1 << ", with (6.12) as printed " << e_notes;
  std::cout << "[          ] LTV error at eps 1e-3: " << e1 << " (eps/2: " << e2
            << "), with (6.12) as printed: " << e_notes << "\n";
}

// ode.hpp over ceres::Jet (the integrators take a generic right-hand side): one Jet integration
// gives the derivative of the discrete RKMK4 flow with respect to x0, which must match the
// sensitivity S(t) of (6.17) integrated alongside the state (ode::integrate_sensitivity, with a
// numerical d^r f).  Both approximate the exact derivative to O(h^4) ~ 1e-8 at h = 0.01 over
// [0, 2]; the numerical d^r f adds ~1e-9: 1e-6 leaves room.
TEST(OdeOverJet, DerivativeOfTheFlowIsTheSensitivity) {
  using Jet = ceres::Jet<double, 3>;
  using liekit::SO3d;
  const auto f = [](const auto&, const auto& R) {
    using S = typename std::decay_t<decltype(R)>::Scalar;
    const Eigen::Matrix<S, 3, 1> w0(S(0.5), S(-0.3), S(0.8));
    return Eigen::Matrix<S, 3, 1>(w0 + S(0.2) * R.rotation_matrix().row(2).transpose());
  };
  const SO3d x0 = SO3d::exp(Eigen::Vector3d(1, 2, 0.3));
  Eigen::Matrix<Jet, 3, 1> d;
  for (int k = 0; k < 3; ++k) d(k) = Jet(0.0, k);
  const liekit::SO3<Jet> xj = liekit::ode::integrate<liekit::ode::RKMK4>(
      f, Jet(0.0), x0.cast<Jet>().rplus(d), Jet(2.0), 200);
  const SO3d x = liekit::ode::integrate<liekit::ode::RKMK4>(f, 0.0, x0, 2.0, 200);
  const Eigen::Matrix<Jet, 3, 1> e = xj.rminus(x.cast<Jet>());
  Eigen::Matrix3d dx;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e(i).a, 0.0, 1e-13);  // the same steps in double and in Jet values
    dx.row(i) = e(i).v.transpose();
  }
  const auto sens = liekit::ode::integrate_sensitivity<liekit::ode::RKMK4>(f, 0.0, x0, 2.0, 200);
  EXPECT_LT((dx - sens.S).cwiseAbs().maxCoeff(), 1e-6) << dx << "\n" << sens.S;
  EXPECT_GT((dx - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.1);  // not trivial
}

}  // namespace test_linearization

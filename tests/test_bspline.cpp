// liekit/spline/bspline.hpp: the cumulative B-spline BSpline<K, G> (reference notes chapter 19).
//
//  * On Rn it is the classical B-spline: against a de Boor evaluation written here, degrees 1..6,
//    uniform, random non-uniform (with and without a repeated interior knot) and clamped knots.
//  * Constant control points give a constant curve with zero derivatives (partition of unity);
//    on Rn the control points at the Greville abscissae give the line t (linear precision).
//  * The body-frame vel, acc and jerk against numerical time derivatives on the manifold; the
//    world-frame velocity x.Ad() vel against the numerical left derivative.
//  * The control-point Jacobians of the value, vel, acc and jerk against numerical_jacobian of the
//    spline rebuilt with one control point replaced; control points outside the active window
//    change nothing.
//  * Clamping of t, NaN t, the rejected inputs of both constructors, continuity at the knots,
//    set_control_point against a rebuild, the uniform constructor against explicit knots.
//
// Control points are random walks x_{i+1} = x_i exp(0.5 a), a a random tangent of angle < pi,
// so consecutive rotations differ by less than pi / 2 and every log stays far from its cut.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "liekit/spline.hpp"
#include "test_kit.hpp"

namespace test_bspline {

using namespace liekit_test;
using liekit::spline::BSpline;
using V1 = Eigen::Matrix<double, 1, 1>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- tolerances ------------------------------------------------------------------------------
// Values of the spline against de Boor on Rn, relative to max |c|: both sums of K + 1 terms of
// size |c| with weights in [0, 1] (a few eps each); the spline's basis is evaluated in the power
// form of u on [0, 1], whose coefficients (and so its rounding) grow with K and with the ratios
// of the knot gaps (here up to 20); the worst seen is 3.5e-15, so 1e-12 (~4500 eps) leaves ~300.
constexpr double kDeBoorTol = 1e-12;
// Time derivatives against numerical_jacobian in s, t = t + (h / 4) s (h the length of the
// segment; see time_derivative): the Richardson error is ~eps^(4/5) = 3e-13 times the size of the
// derivatives plus the rounding of the differentiated quantity (~eps |d_{r-1}|) over the step.
// Errors are relative to |d_r| + sigma / h^r (sigma = max |v_j|: a derivative of order r is
// ~sigma / h^r); the largest seen is ~1e-11 (acc and jerk on SE2 and SE3), so 1e-9 leaves a
// factor ~100.
constexpr double kTimeFdTol = 1e-9;
// Control-point Jacobians against numerical_jacobian on the group (step 7.4e-4 on the control
// point, error ~eps^(4/5) times the derivatives): Tol<double>::fd (1e-10) of the kit, relative to
// |J| + 1 / h^r (r = 0, 1, 2, 3 for value, vel, acc, jerk); the worst seen is 3e-12 for value,
// vel and acc (a factor ~30), 1.2e-11 for jerk (a factor ~8).
constexpr double kJacobianTol = Tol<double>::fd;
// A chain of K compose / exp / log of unit-size elements: Tol<double>::identity (1e-12).
constexpr double kIdTol = Tol<double>::identity;

// ---- helpers ---------------------------------------------------------------------------------
// f(std::integral_constant<int, K>{}) for K = First..Last.  The sanitizer build
// (LIEKIT_TEST_LITE) takes the first and the last degree: another K is the same code on sizes
// in between, and memory and undefined-behaviour errors depend on the code paths.  The unit
// preset beside it (LIEKIT_TEST_REST) takes the others.
template <int First, int Last, int K>
constexpr bool kLiteDegree = K == First || K == Last;
#if defined(LIEKIT_TEST_LITE)
template <int First, int Last, int K>
constexpr bool kRunDegree = kLiteDegree<First, Last, K>;
#elif defined(LIEKIT_TEST_REST)
template <int First, int Last, int K>
constexpr bool kRunDegree = !kLiteDegree<First, Last, K>;
#else
template <int, int, int>
constexpr bool kRunDegree = true;
#endif
template <int First, int Last, class F>
void for_degrees(F&& f) {
  [&]<int... I>(std::integer_sequence<int, I...>) {
    const auto one = [&]<int K>(std::integral_constant<int, K> k) {
      if constexpr (kRunDegree<First, Last, K>) f(k);
    };
    (one(std::integral_constant<int, First + I>{}), ...);
  }
  (std::make_integer_sequence<int, Last - First + 1>{});
}

// x_0 random, x_{i+1} = x_i exp(0.5 a_i) with a_i of rotation angle uniform in [0, pi).
template <class G>
std::vector<G> random_walk(std::mt19937_64& urbg, int n) {
  std::vector<G> x;
  x.reserve(static_cast<std::size_t>(n));
  x.push_back(G::Random(urbg));
  while (static_cast<int>(x.size()) < n) {
    const typename G::Tangent a = 0.5 * random_tangent<G>(urbg);
    x.push_back(x.back() * G::exp(a));
  }
  return x;
}

// count knots from start with gaps uniform in [lo, hi].
std::vector<double> random_knots(std::mt19937_64& urbg, int count, double start, double lo,
                                 double hi) {
  std::uniform_real_distribution<double> gap(lo, hi);
  std::vector<double> tau(static_cast<std::size_t>(count));
  tau[0] = start;
  for (std::size_t j = 1; j < tau.size(); ++j) tau[j] = tau[j - 1] + gap(urbg);
  return tau;
}

// How a spline's knots are given: uniform (t0, dt), or a knot vector for the second constructor
// (the full n + K + 1 knots, or the n - K + 1 knots of a clamped spline).
struct KnotSetup {
  std::string name;
  bool uniform = true;
  double t0 = 0.0, dt = 1.0;
  std::vector<double> knots;
};

// Uniform, random non-uniform (full) and random clamped knots for n control points of degree K,
// gaps in [lo, hi].
std::vector<KnotSetup> knot_setups(int K, int n, std::mt19937_64& urbg, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<KnotSetup> out;
  out.push_back({"uniform", true, -0.7, u(urbg), {}});
  out.push_back({"non-uniform", false, 0.0, 0.0, random_knots(urbg, n + K + 1, 0.3, lo, hi)});
  out.push_back({"clamped", false, 0.0, 0.0, random_knots(urbg, n - K + 1, -1.1, lo, hi)});
  return out;
}

template <int K, class G>
BSpline<K, G> make_spline(const KnotSetup& k, std::vector<G> ctrl) {
  return k.uniform ? BSpline<K, G>(k.t0, k.dt, std::move(ctrl))
                   : BSpline<K, G>(k.knots, std::move(ctrl));
}

// t = tau_i + u (tau_{i+1} - tau_i) for every non-empty segment i of the valid interval and every
// u, with the length of its segment.
struct TimeSample {
  double t, h;
};
template <int K, class G>
std::vector<TimeSample> segment_times(const BSpline<K, G>& s, const std::vector<double>& us) {
  const auto& tau = s.knots();
  std::vector<TimeSample> out;
  for (int i = K; i < s.num_control_points(); ++i) {
    const double a = tau[static_cast<std::size_t>(i)], b = tau[static_cast<std::size_t>(i + 1)];
    if (!(b > a)) continue;
    for (double u : us) out.push_back({a + u * (b - a), b - a});
  }
  return out;
}

// Every knot in [t_min, t_max] (ends included) and points in between.
template <int K, class G>
std::vector<double> interval_times(const BSpline<K, G>& s, int per_segment) {
  std::vector<double> out;
  const auto& tau = s.knots();
  for (int i = K; i <= s.num_control_points(); ++i) out.push_back(tau[static_cast<std::size_t>(i)]);
  for (const auto& ts : segment_times(s, {0.0})) {
    for (int k = 1; k <= per_segment; ++k) out.push_back(ts.t + ts.h * k / (per_segment + 1.0));
  }
  return out;
}

// max |v_j| = max |x_{j-1}^-1 x_j|: the size of a derivative of order r is ~ sigma / h^r.
template <class G>
double step_size(const std::vector<G>& ctrl) {
  double sigma = 0.0;
  for (std::size_t j = 1; j < ctrl.size(); ++j) {
    sigma = std::max(sigma, static_cast<double>(ctrl[j].rminus(ctrl[j - 1]).norm()));
  }
  return sigma;
}

// d/dt of f at t, f(t) a group element (read on the `out` side) or a vector, by numerical_jacobian
// in s for t + (h / 4) s, h the length of the segment: the step is 1.9e-4 h (stencil +-3.7e-4 h).
// With h itself (step 7.4e-4 h) the truncation term h^4 f^(5) / 30 dominates for K = 5 on SO3 and
// SE3 (jerk errors up to 3.5e-10 relative); at h / 4 it is 256 times smaller and the worst error
// is ~1e-11, where the rounding term (eps / step) takes over.
template <Side out = Side::Right, class F>
auto time_derivative(const F& f, double t, double segment) {
  const double h = segment / 4;
  const auto J = numerical_jacobian<Side::Right, out>([&](const V1& s) { return f(t + h * s(0)); },
                                                      V1::Zero());
  return (J / h).eval();
}

// 3 significant digits (std::to_string prints fixed %f).
std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

template <class A, class B>
double err_over(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<B>& ref, double scale) {
  return static_cast<double>((got - ref).norm()) / scale;
}

template <class T>
bool all_nan(const Eigen::MatrixBase<T>& m) {
  return m.array().isNaN().all();
}

// Two evaluations that must take the same path: the same coefficients and derivatives.
template <class G>
struct Eval {
  G x;
  typename G::Tangent vel, acc, jerk;
};
template <int K, class G>
Eval<G> eval_all(const BSpline<K, G>& s, double t) {
  Eval<G> e;
  e.x = s.eval(t, &e.vel, &e.acc, &e.jerk);
  return e;
}
template <class G>
::testing::AssertionResult SameEval(const Eval<G>& a, const Eval<G>& b) {
  auto r = SameCoeffs(a.x, b.x);
  if (!r) return r << " (value)";
  if (!(a.vel == b.vel)) return MatrixNear(a.vel, b.vel, 0.0) << " (vel)";
  if (!(a.acc == b.acc)) return MatrixNear(a.acc, b.acc, 0.0) << " (acc)";
  if (!(a.jerk == b.jerk)) return MatrixNear(a.jerk, b.jerk, 0.0) << " (jerk)";
  return ::testing::AssertionSuccess();
}
template <int K, class G>
::testing::AssertionResult SameJacobians(const typename BSpline<K, G>::Jacobians& a,
                                         const typename BSpline<K, G>::Jacobians& b) {
  if (a.first != b.first) return ::testing::AssertionFailure() << a.first << " != " << b.first;
  for (int i = 0; i <= K; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(a.value[k] == b.value[k] && a.vel[k] == b.vel[k] && a.acc[k] == b.acc[k])) {
      return ::testing::AssertionFailure() << "Jacobians of active control point " << i;
    }
  }
  return ::testing::AssertionSuccess();
}

// ---- the classical B-spline ------------------------------------------------------------------
// de Boor: sum_i c_i B_{i,K}(t) for t in [tau_K, tau_n], knots tau_0 .. tau_{n+K}; the segment is
// the last non-empty [tau_i, tau_{i+1}) (K <= i < n) with tau_i <= t (the last one at t = tau_n).
Eigen::Vector3d de_boor(int K, const std::vector<double>& tau,
                        const std::vector<Eigen::Vector3d>& c, double t) {
  const int n = static_cast<int>(c.size());
  int i = -1;
  for (int j = K; j < n; ++j) {
    const auto J = static_cast<std::size_t>(j);
    if (tau[J] <= t && tau[J] < tau[J + 1]) i = j;
  }
  EXPECT_GE(i, K) << "de_boor: t = " << t << " outside the valid interval";
  std::vector<Eigen::Vector3d> d(c.begin() + (i - K), c.begin() + i + 1);
  for (int r = 1; r <= K; ++r) {
    for (int j = K; j >= r; --j) {
      const double lo = tau[static_cast<std::size_t>(j + i - K)];
      const double hi = tau[static_cast<std::size_t>(j + 1 + i - r)];
      const double alpha = (t - lo) / (hi - lo);
      d[static_cast<std::size_t>(j)] =
          (1 - alpha) * d[static_cast<std::size_t>(j - 1)] + alpha * d[static_cast<std::size_t>(j)];
    }
  }
  return d[static_cast<std::size_t>(K)];
}

double max_abs(const Eigen::Vector3d& v) {
  return v.lpNorm<Eigen::Infinity>();
}

// The full knot vector of a setup, as the classical B-spline reads it: uniform t0 + (j - K) dt;
// clamped: the ends repeated to multiplicity K + 1.
std::vector<double> full_knots(const KnotSetup& k, int K, int n) {
  if (k.uniform) {
    std::vector<double> tau;
    for (int j = 0; j <= n + K; ++j) tau.push_back(k.t0 + (j - K) * k.dt);
    return tau;
  }
  if (static_cast<int>(k.knots.size()) == n + K + 1) return k.knots;
  std::vector<double> tau(static_cast<std::size_t>(K), k.knots.front());
  tau.insert(tau.end(), k.knots.begin(), k.knots.end());
  tau.insert(tau.end(), static_cast<std::size_t>(K), k.knots.back());
  return tau;
}

template <int K>
void check_against_de_boor(std::mt19937_64& urbg) {
  using liekit::R3d;
  const int n = K + 5;
  std::uniform_real_distribution<double> coord(-10.0, 10.0);
  std::vector<Eigen::Vector3d> c(static_cast<std::size_t>(n));
  std::vector<R3d> ctrl;
  double cmax = 0.0;
  for (auto& ci : c) {
    ci = Eigen::Vector3d(coord(urbg), coord(urbg), coord(urbg));
    cmax = std::max(cmax, ci.lpNorm<Eigen::Infinity>());
    ctrl.push_back(R3d::from_vector(ci));
  }
  // gaps in a ratio of up to 20
  auto setups = knot_setups(K, n, urbg, 0.05, 1.0);
  if constexpr (K >= 2) {  // a double interior knot: C^(K-2), still continuous
    auto tau = random_knots(urbg, n + K + 1, 0.0, 0.05, 1.0);
    tau[static_cast<std::size_t>(K + 2)] = tau[static_cast<std::size_t>(K + 1)];
    setups.push_back({"double knot", false, 0.0, 0.0, tau});
  }
  for (const auto& k : setups) {
    const BSpline<K, R3d> s = make_spline<K, R3d>(k, ctrl);
    const std::vector<double> tau = full_knots(k, K, n);
    ASSERT_EQ(s.knots().size(), tau.size());
    for (std::size_t j = 0; j < tau.size(); ++j) {
      EXPECT_DOUBLE_EQ(s.knots()[j], tau[j]) << k.name << " knot " << j;
    }
    double worst = 0.0;
    for (double t : interval_times(s, 7)) {
      const double e = max_abs(s.eval(t).vector() - de_boor(K, tau, c, t));
      worst = std::max(worst, e / cmax);
      EXPECT_LE(e, kDeBoorTol * cmax) << "K = " << K << ", " << k.name << ", t = " << t;
    }
    if (k.name == "clamped") {  // interpolates the first and last control points
      EXPECT_LE(max_abs(s.eval(s.t_min()).vector() - c.front()), kDeBoorTol * cmax);
      EXPECT_LE(max_abs(s.eval(s.t_max()).vector() - c.back()), kDeBoorTol * cmax);
    }
    ::testing::Test::RecordProperty("de_boor_K" + std::to_string(K) + "_" + k.name, sci(worst));
  }
}

TEST(BSplineRn, MatchesTheClassicalBSplineByDeBoor) {
  auto urbg = make_rng(101);
  for_degrees<1, 6>([&](auto k) { check_against_de_boor<decltype(k)::value>(urbg); });
}

// Constant control points c give c; control points c + xi_i e at the Greville abscissae
// xi_i = (tau_{i+1} + .. + tau_{i+K}) / K give c + t e (sum_i xi_i B_i(t) = t), vel = e, acc =
// jerk = 0.
template <int K>
void check_rn_precision(std::mt19937_64& urbg) {
  using liekit::R3d;
  const int n = K + 4;
  const Eigen::Vector3d c(0.3, -2.0, 1.5), e(1.0, -0.5, 2.0);
  for (const auto& k : knot_setups(K, n, urbg, 0.2, 1.0)) {
    const std::vector<double> tau = full_knots(k, K, n);
    std::vector<R3d> constant(static_cast<std::size_t>(n), R3d::from_vector(c)), linear;
    for (int i = 0; i < n; ++i) {
      double xi = 0.0;
      for (int j = 1; j <= K; ++j) xi += tau[static_cast<std::size_t>(i + j)];
      linear.push_back(R3d::from_vector(c + (xi / K) * e));
    }
    const auto s0 = make_spline<K, R3d>(k, constant);
    const auto s1 = make_spline<K, R3d>(k, linear);
    for (double t : interval_times(s0, 3)) {
      EXPECT_TRUE(s0.eval(t).vector() == c) << k.name << ", t = " << t;
      const Eval<R3d> y = eval_all(s1, t);
      const double scale = c.norm() + std::abs(t) * e.norm();
      EXPECT_LE((y.x.vector() - (c + t * e)).norm(), 1e-13 * scale) << k.name << ", t = " << t;
      EXPECT_TRUE(MatrixNear(y.vel, e, 1e-12)) << k.name << ", t = " << t;
      EXPECT_LE(y.acc.norm(), 1e-11) << k.name << ", t = " << t;
      EXPECT_LE(y.jerk.norm(), 1e-10) << k.name << ", t = " << t;
    }
  }
}

TEST(BSplineRn, ReproducesConstantsAndLines) {
  auto urbg = make_rng(102);
  for_degrees<1, 6>([&](auto k) { check_rn_precision<decltype(k)::value>(urbg); });
}

// ---- every group -----------------------------------------------------------------------------
template <class G>
class BSplineOnGroups : public ::testing::Test {};
// Every group over double (the sanitizer build's shorter list: see test_kit.hpp).
using SplineGroups = DoubleGroups;
TYPED_TEST_SUITE(BSplineOnGroups, SplineGroups, GroupNames);

TYPED_TEST(BSplineOnGroups, ConstantControlPointsGiveAConstant) {
  using G = TypeParam;
  auto urbg = make_rng(201);
  for_degrees<1, 5>([&](auto kc) {
    constexpr int K = decltype(kc)::value;
    const int n = K + 3;
    const G x = G::Random(urbg);
    for (const auto& k : knot_setups(K, n, urbg, 0.3, 1.0)) {
      const auto s = make_spline<K, G>(k, std::vector<G>(static_cast<std::size_t>(n), x));
      auto times = interval_times(s, 2);
      times.push_back(s.t_min() - 1.0);
      times.push_back(s.t_max() + 1.0);
      for (double t : times) {
        const Eval<G> y = eval_all(s, t);
        EXPECT_TRUE(GroupNear(y.x, x, kIdTol)) << "K = " << K << ", " << k.name << ", t = " << t;
        EXPECT_LE(y.vel.norm(), kIdTol) << "K = " << K << ", " << k.name << ", t = " << t;
        EXPECT_LE(y.acc.norm(), kIdTol) << "K = " << K << ", " << k.name << ", t = " << t;
        EXPECT_LE(y.jerk.norm(), kIdTol) << "K = " << K << ", " << k.name << ", t = " << t;
      }
    }
  });
}

// vel = d/dh log(x(t)^-1 x(t + h)), acc = d/dt vel, jerk = d/dt acc, inside the segments (the
// stencil +-1.5e-3 h stays in one segment, where every derivative is smooth).
template <int K, class G>
void check_time_derivatives(std::mt19937_64& urbg, std::vector<double>& worst) {
  using Tangent = typename G::Tangent;
  const int n = K + 4;
  const auto ctrl = random_walk<G>(urbg, n);
  const double sigma = step_size(ctrl);
  for (const auto& k : knot_setups(K, n, urbg, 0.4, 1.2)) {
    const auto s = make_spline<K, G>(k, ctrl);
    for (const TimeSample& ts : segment_times(s, {0.13, 0.5, 0.87})) {
      const double t = ts.t, h = ts.h;
      const Eval<G> y = eval_all(s, t);
      EXPECT_TRUE(SameCoeffs(y.x, s.eval(t))) << "the derivatives do not change the value";
      const auto vel = [&](double r) {
        Tangent v;
        s.eval(r, &v);
        return v;
      };
      const auto acc = [&](double r) {
        Tangent v, a;
        s.eval(r, &v, &a);
        return a;
      };
      const Tangent num_vel = time_derivative([&](double r) { return s.eval(r); }, t, h);
      const Tangent num_acc = time_derivative(vel, t, h);
      const Tangent num_jerk = time_derivative(acc, t, h);
      const double e1 = err_over(y.vel, num_vel, y.vel.norm() + sigma / h);
      const double e2 = err_over(y.acc, num_acc, y.acc.norm() + sigma / (h * h));
      const double e3 = err_over(y.jerk, num_jerk, y.jerk.norm() + sigma / (h * h * h));
      const std::string where = "K = " + std::to_string(K) + ", " + k.name +
                                ", t = " + std::to_string(t) + ", h = " + std::to_string(h);
      EXPECT_LE(e1, kTimeFdTol) << "vel " << where << "\n"
                                << y.vel.transpose() << "\n"
                                << num_vel.transpose();
      EXPECT_LE(e2, kTimeFdTol) << "acc " << where << "\n"
                                << y.acc.transpose() << "\n"
                                << num_acc.transpose();
      EXPECT_LE(e3, kTimeFdTol) << "jerk " << where << "\n"
                                << y.jerk.transpose() << "\n"
                                << num_jerk.transpose();
      worst[0] = std::max(worst[0], e1);
      worst[1] = std::max(worst[1], e2);
      worst[2] = std::max(worst[2], e3);
    }
  }
}

TYPED_TEST(BSplineOnGroups, TimeDerivativesMatchNumericalOnes) {
  auto urbg = make_rng(202);
  std::vector<double> worst(3, 0.0);
  for_degrees<1, 5>(
      [&](auto k) { check_time_derivatives<decltype(k)::value, TypeParam>(urbg, worst); });
  this->RecordProperty("worst_vel", sci(worst[0]));
  this->RecordProperty("worst_acc", sci(worst[1]));
  this->RecordProperty("worst_jerk", sci(worst[2]));
}

// J.value/vel/acc[a] = d/d(delta) of x(t) (read on the right), vel, acc with control point
// J.first + a replaced by ctrl exp(delta); any other control point changes nothing.
template <int K, class G>
void check_control_jacobians(std::mt19937_64& urbg, std::vector<double>& worst) {
  using Tangent = typename G::Tangent;
  using VelAccJerk = Eigen::Matrix<double, 3 * G::Dof, 1>;
  const int n = K + 3;
  const auto ctrl = random_walk<G>(urbg, n);
  std::uniform_real_distribution<double> uu(0.1, 0.9);
  for (const auto& k : knot_setups(K, n, urbg, 0.4, 1.2)) {
    const auto s = make_spline<K, G>(k, ctrl);
    for (const TimeSample& ts : segment_times(s, {uu(urbg)})) {
      const double t = ts.t, h = ts.h;
      typename BSpline<K, G>::Jacobians J;
      Tangent vel, acc;
      const G x = s.eval(t, &vel, &acc, J);
      EXPECT_TRUE(SameCoeffs(x, s.eval(t))) << "the Jacobians do not change the value";
      // J alone (value Jacobians only) and J with vel (no acc): the same value and Jacobians, to
      // the rounding of K products of O(1) matrices (kIdTol: the paths may differ)
      typename BSpline<K, G>::Jacobians J0, J1;
      Tangent vel1;
      EXPECT_TRUE(SameCoeffs(s.eval(t, nullptr, nullptr, J0), x));
      EXPECT_TRUE(SameCoeffs(s.eval(t, &vel1, nullptr, J1), x));
      EXPECT_TRUE(vel1 == vel);
      EXPECT_EQ(J0.first, J.first);
      EXPECT_EQ(J1.first, J.first);
      // and with jerk: the same value, vel, acc and their Jacobians, the jerk of eval()
      typename BSpline<K, G>::Jacobians J3;
      Tangent vel3, acc3, jerk3, jerk;
      EXPECT_TRUE(SameCoeffs(s.eval(t, &vel3, &acc3, &jerk3, J3), x));
      s.eval(t, nullptr, nullptr, &jerk);
      EXPECT_TRUE(vel3 == vel && acc3 == acc);
      EXPECT_TRUE(MatrixNear(jerk3, jerk, kIdTol));
      EXPECT_EQ(J3.first, J.first);
      for (std::size_t a = 0; a <= K; ++a) {
        EXPECT_TRUE(MatrixNear(J0.value[a], J.value[a], kIdTol)) << "J.value alone, " << a;
        EXPECT_TRUE(MatrixNear(J1.value[a], J.value[a], kIdTol)) << "J.value with vel, " << a;
        EXPECT_TRUE(MatrixNear(J1.vel[a], J.vel[a], kIdTol)) << "J.vel without acc, " << a;
        EXPECT_TRUE(MatrixNear(J3.value[a], J.value[a], kIdTol)) << "J.value with jerk, " << a;
        EXPECT_TRUE(MatrixNear(J3.vel[a], J.vel[a], kIdTol)) << "J.vel with jerk, " << a;
        EXPECT_TRUE(MatrixNear(J3.acc[a], J.acc[a], kIdTol)) << "J.acc with jerk, " << a;
      }
      ASSERT_GE(J.first, 0);
      ASSERT_LE(J.first + K, n - 1);
      EXPECT_GE(t, s.knots()[static_cast<std::size_t>(J.first + K)]);
      EXPECT_LE(t, s.knots()[static_cast<std::size_t>(J.first + K + 1)]);
      const std::string where = "K = " + std::to_string(K) + ", " + k.name +
                                ", t = " + std::to_string(t) + ", h = " + std::to_string(h);
      for (int a = 0; a <= K; ++a) {
        const auto m = static_cast<std::size_t>(J.first + a);
        const auto with = [&](const G& y) {
          auto c = ctrl;
          c[m] = y;
          return make_spline<K, G>(k, std::move(c));
        };
        const auto num_x = numerical_jacobian([&](const G& y) { return with(y).eval(t); }, ctrl[m]);
        const auto num_vaj = numerical_jacobian(
            [&](const G& y) {
              Tangent v, w, j;
              with(y).eval(t, &v, &w, &j);
              VelAccJerk r;
              r << v, w, j;
              return r;
            },
            ctrl[m]);
        const auto A = static_cast<std::size_t>(a);
        const auto num_v = num_vaj.template topRows<G::Dof>().eval();
        const auto num_a = num_vaj.template middleRows<G::Dof>(G::Dof).eval();
        const auto num_j = num_vaj.template bottomRows<G::Dof>().eval();
        const double e0 = err_over(J.value[A], num_x, num_x.norm() + 1.0);
        const double e1 = err_over(J.vel[A], num_v, num_v.norm() + 1.0 / h);
        const double e2 = err_over(J.acc[A], num_a, num_a.norm() + 1.0 / (h * h));
        const double e3 = err_over(J3.jerk[A], num_j, num_j.norm() + 1.0 / (h * h * h));
        EXPECT_LE(e0, kJacobianTol) << "value, control point " << m << ", " << where;
        EXPECT_LE(e1, kJacobianTol) << "vel, control point " << m << ", " << where;
        EXPECT_LE(e2, kJacobianTol) << "acc, control point " << m << ", " << where;
        EXPECT_LE(e3, kJacobianTol) << "jerk, control point " << m << ", " << where;
        worst[0] = std::max(worst[0], e0);
        worst[1] = std::max(worst[1], e1);
        worst[2] = std::max(worst[2], e2);
        worst[3] = std::max(worst[3], e3);
      }
      // the control points just outside the window J.first .. J.first + K
      for (int m : {J.first - 1, J.first + K + 1}) {
        if (m < 0 || m >= n) continue;
        auto c = ctrl;
        c[static_cast<std::size_t>(m)] = G::Random(urbg);
        const auto s2 = make_spline<K, G>(k, std::move(c));
        EXPECT_TRUE(SameEval(eval_all(s2, t), eval_all(s, t)))
            << "control point " << m << " is not active, " << where;
        typename BSpline<K, G>::Jacobians J2;
        Tangent v2, a2;
        s2.eval(t, &v2, &a2, J2);
        EXPECT_TRUE((SameJacobians<K, G>(J2, J))) << where;
      }
    }
  }
}

TYPED_TEST(BSplineOnGroups, ControlPointJacobiansMatchNumericalOnes) {
  auto urbg = make_rng(203);
  std::vector<double> worst(4, 0.0);
  for_degrees<1, 5>(
      [&](auto k) { check_control_jacobians<decltype(k)::value, TypeParam>(urbg, worst); });
  this->RecordProperty("worst_value", sci(worst[0]));
  this->RecordProperty("worst_vel", sci(worst[1]));
  this->RecordProperty("worst_acc", sci(worst[2]));
  this->RecordProperty("worst_jerk", sci(worst[3]));
}

// Outside [t_min, t_max] the spline is its value at the nearer end, derivatives and Jacobians
// included; a NaN t gives NaN everywhere.
TYPED_TEST(BSplineOnGroups, ClampsTimeAndPropagatesNaN) {
  using G = TypeParam;
  auto urbg = make_rng(204);
  for_degrees<1, 5>([&](auto kc) {
    constexpr int K = decltype(kc)::value;
    using Jac = typename BSpline<K, G>::Jacobians;
    const int n = K + 2;
    const auto ctrl = random_walk<G>(urbg, n);
    for (const auto& k : knot_setups(K, n, urbg, 0.3, 1.0)) {
      const auto s = make_spline<K, G>(k, ctrl);
      const std::string where = "K = " + std::to_string(K) + ", " + k.name;
      for (const auto& [end, outside] :
           {std::pair{s.t_min(), s.t_min() - 0.3}, std::pair{s.t_min(), -kInf},
            std::pair{s.t_max(), s.t_max() + 0.7}, std::pair{s.t_max(), kInf}}) {
        EXPECT_TRUE(SameEval(eval_all(s, outside), eval_all(s, end))) << where << ", " << outside;
        Jac Jo, Je;
        typename G::Tangent vo, ao, ve, ae;
        EXPECT_TRUE(SameCoeffs(s.eval(outside, &vo, &ao, Jo), s.eval(end, &ve, &ae, Je)));
        EXPECT_TRUE(vo == ve && ao == ae) << where << ", " << outside;
        EXPECT_TRUE((SameJacobians<K, G>(Jo, Je))) << where << ", " << outside;
      }
      const Eval<G> y = eval_all(s, kNaN);
      EXPECT_TRUE(all_nan(y.x.coeffs())) << where;
      EXPECT_TRUE(all_nan(y.vel) && all_nan(y.acc) && all_nan(y.jerk)) << where;
      EXPECT_TRUE(all_nan(s(kNaN).coeffs())) << where;
      Jac J;
      typename G::Tangent v, a;
      EXPECT_TRUE(all_nan(s.eval(kNaN, &v, &a, J).coeffs())) << where;
      EXPECT_TRUE(all_nan(v) && all_nan(a)) << where;
      for (int i = 0; i <= K; ++i) {
        const auto I = static_cast<std::size_t>(i);
        EXPECT_TRUE(all_nan(J.value[I]) && all_nan(J.vel[I]) && all_nan(J.acc[I])) << where;
      }
    }
  });
}

// set_control_point(i, y) is the spline rebuilt with ctrl[i] = y, to the last bit.
TYPED_TEST(BSplineOnGroups, SetControlPointEqualsARebuild) {
  using G = TypeParam;
  auto urbg = make_rng(205);
  for_degrees<1, 5>([&](auto kc) {
    constexpr int K = decltype(kc)::value;
    const int n = K + 3;
    auto ctrl = random_walk<G>(urbg, n);
    const auto replacement = random_walk<G>(urbg, n);
    for (const auto& k : knot_setups(K, n, urbg, 0.3, 1.0)) {
      auto s = make_spline<K, G>(k, ctrl);
      auto c = ctrl;
      // every index once, the ends first (they touch one v_j only)
      std::vector<int> order = {0, n - 1};
      for (int i = 1; i < n - 1; ++i) order.push_back(i);
      for (int i : order) {
        c[static_cast<std::size_t>(i)] = replacement[static_cast<std::size_t>(i)];
        s.set_control_point(i, c[static_cast<std::size_t>(i)]);
        const auto rebuilt = make_spline<K, G>(k, c);
        for (std::size_t j = 0; j < c.size(); ++j) {
          EXPECT_TRUE(SameCoeffs(s.control_points()[j], c[j]));
        }
        for (double t : interval_times(s, 2)) {
          EXPECT_TRUE(SameEval(eval_all(s, t), eval_all(rebuilt, t)))
              << "K = " << K << ", " << k.name << ", set " << i << ", t = " << t;
          typename BSpline<K, G>::Jacobians J1, J2;
          typename G::Tangent v1, a1, v2, a2;
          s.eval(t, &v1, &a1, J1);
          rebuilt.eval(t, &v2, &a2, J2);
          EXPECT_TRUE((SameJacobians<K, G>(J1, J2))) << "K = " << K << ", set " << i;
        }
      }
      const std::string range = " is outside 0.." + std::to_string(n - 1);
      EXPECT_TRUE(ThrowsNaming<std::out_of_range>(
          [&] { s.set_control_point(n, G::Identity()); },
          {"BSpline::set_control_point", "control point " + std::to_string(n) + range}));
      EXPECT_TRUE(ThrowsNaming<std::out_of_range>([&] { s.set_control_point(-1, G::Identity()); },
                                                  {"control point -1" + range}));
    }
  });
}

// The uniform constructor (compile-time basis) against the same knots given explicitly (basis
// per segment): the same curve to rounding.  A clamped spline passes through x_0 and x_{n-1}.
TYPED_TEST(BSplineOnGroups, UniformKnotsAndClampedEnds) {
  using G = TypeParam;
  auto urbg = make_rng(206);
  for_degrees<1, 5>([&](auto kc) {
    constexpr int K = decltype(kc)::value;
    const int n = K + 3;
    const auto ctrl = random_walk<G>(urbg, n);
    const double t0 = 1.25, dt = 0.4;
    const BSpline<K, G> u(t0, dt, ctrl);
    EXPECT_EQ(u.t_min(), t0);
    EXPECT_NEAR(u.t_max(), t0 + (n - K) * dt, 1e-15);
    ASSERT_EQ(u.knots().size(), static_cast<std::size_t>(n + K + 1));
    for (int j = 0; j <= n + K; ++j) {
      EXPECT_NEAR(u.knots()[static_cast<std::size_t>(j)], t0 + (j - K) * dt, 1e-15);
    }
    const BSpline<K, G> e(u.knots(), ctrl);
    const double sigma = step_size(ctrl);
    // At a knot the derivatives of order >= K jump, and the two may read different segments
    // there (see UniformKnotLookupIsRightContinuous): only orders < K are compared.
    for (double t : interval_times(u, 3)) {
      const Eval<G> a = eval_all(u, t), b = eval_all(e, t);
      const auto& tau = u.knots();
      const int order = std::find(tau.begin(), tau.end(), t) != tau.end() ? K - 1 : 3;
      const std::string where = "K = " + std::to_string(K) + ", t = " + std::to_string(t);
      EXPECT_TRUE(GroupNear(a.x, b.x, kIdTol)) << where;
      if (order >= 1) {
        EXPECT_LE(err_over(a.vel, b.vel, sigma / dt), kIdTol) << where;
      }
      if (order >= 2) {
        EXPECT_LE(err_over(a.acc, b.acc, sigma / (dt * dt)), kIdTol) << where;
      }
      if (order >= 3) {
        EXPECT_LE(err_over(a.jerk, b.jerk, sigma / (dt * dt * dt)), kIdTol) << where;
      }
    }
    const BSpline<K, G> c(random_knots(urbg, n - K + 1, 0.0, 0.3, 1.0), ctrl);
    EXPECT_TRUE(GroupNear(c.eval(c.t_min()), ctrl.front(), kIdTol)) << "K = " << K;
    EXPECT_TRUE(GroupNear(c.eval(c.t_max()), ctrl.back(), kIdTol)) << "K = " << K;
  });
}

// Evaluated exactly at a knot tau_i (K < i < n), the uniform spline should read segment i, as the
// non-uniform one does (right-continuous: u = 0, J.first = i - K).  It computes the segment as
// floor((t - t_min) / h), which rounds to i - 1 at some knots (t0 = 1.25, dt = 0.4: 0.4 / 0.4 =
// 0.9999999999999998), so it reads segment i - 1 at u = 1 instead: the same value and
// derivatives of order < K, but another derivative of order K (vel for K = 1, acc for K = 2,
// jerk for K <= 3) and another J.first.  Disabled until segment() is fixed (see the report).
TEST(BSpline, UniformKnotLookupIsRightContinuous) {
  using liekit::SE3d;
  auto urbg = make_rng(304);
  for_degrees<1, 3>([&](auto kc) {
    constexpr int K = decltype(kc)::value;
    const int n = K + 5;
    const auto ctrl = random_walk<SE3d>(urbg, n);
    const BSpline<K, SE3d> u(1.25, 0.4, ctrl);
    const BSpline<K, SE3d> e(u.knots(), ctrl);
    for (int i = K + 1; i < n; ++i) {
      const double t = u.knots()[static_cast<std::size_t>(i)];
      typename BSpline<K, SE3d>::Jacobians J;
      SE3d::Tangent v, a;
      u.eval(t, &v, &a, J);
      EXPECT_EQ(J.first, i - K) << "K = " << K << ", knot " << i << " = " << t;
      const Eval<SE3d> yu = eval_all(u, t), ye = eval_all(e, t);
      const double sigma = step_size(ctrl);
      EXPECT_LE(err_over(yu.vel, ye.vel, sigma), kIdTol) << "K = " << K << ", knot " << i;
      EXPECT_LE(err_over(yu.acc, ye.acc, sigma), kIdTol) << "K = " << K << ", knot " << i;
      EXPECT_LE(err_over(yu.jerk, ye.jerk, sigma), kIdTol) << "K = " << K << ", knot " << i;
    }
  });
}

// ---- single cases ----------------------------------------------------------------------------
TEST(BSpline, ConstructorsRejectBadInput) {
  using liekit::SE3d;
  using S3 = BSpline<3, SE3d>;
  auto urbg = make_rng(301);
  const auto ctrl = random_walk<SE3d>(urbg, 6);  // n = 6: 10 full knots, 4 clamped
  const std::vector<SE3d> four(ctrl.begin(), ctrl.begin() + 4),
      three(ctrl.begin(), ctrl.begin() + 3);
  const std::vector<double> full = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, clamped = {0, 1, 2, 3};

  EXPECT_NO_THROW(S3(0.0, 0.1, ctrl));
  EXPECT_NO_THROW(S3(0.0, 0.1, four));  // K + 1 control points: one segment
  EXPECT_NO_THROW(S3(full, ctrl));
  EXPECT_NO_THROW(S3(clamped, ctrl));
  EXPECT_NO_THROW(S3(std::vector<double>{0, 1}, four));
  EXPECT_NO_THROW(S3(std::vector<double>{0, 0, 0, 1, 2, 2, 2, 2, 9, 9}, ctrl));  // repeated knots

  // each message names the spline and what was wrong (one lambda per constructor: compile time)
  using Knots = std::vector<double>;
  using Points = std::vector<SE3d>;
  const auto uniform_rejects = [](double t0, double dt, const Points& points,
                                  const std::string& what) {
    return ThrowsNaming<std::invalid_argument>([&] { S3(t0, dt, points); },
                                               {"spline::BSpline: ", what});
  };
  const auto knots_reject = [](const Knots& knots, const Points& points, const std::string& what) {
    return ThrowsNaming<std::invalid_argument>([&] { S3(knots, points); },
                                               {"spline::BSpline: ", what});
  };
  // fewer than K + 1 control points
  const char* few = "control points, got 3";
  EXPECT_TRUE(uniform_rejects(0.0, 0.1, three, few));
  EXPECT_TRUE(uniform_rejects(0.0, 0.1, {}, "control points, got 0"));
  EXPECT_TRUE(knots_reject(Knots{0, 1, 2, 3, 4, 5, 6}, three, few));
  EXPECT_TRUE(knots_reject(Knots{0, 1}, three, few));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { BSpline<1, SE3d>(0.0, 1.0, {ctrl[0]}); },
                                                  {"spline::BSpline: ", "control points, got 1"}));
  // dt <= 0 or t0, dt not finite
  const char* uniform = "finite t0 and dt > 0";
  for (double dt : {0.0, -0.1, kNaN, kInf, -kInf}) {
    EXPECT_TRUE(uniform_rejects(0.0, dt, ctrl, uniform)) << "dt = " << dt;
  }
  for (double t0 : {kNaN, kInf, -kInf}) {
    EXPECT_TRUE(uniform_rejects(t0, 0.1, ctrl, uniform)) << "t0 = " << t0;
  }
  // decreasing knots (full and clamped)
  for (std::size_t j = 1; j < full.size(); ++j) {
    auto k = full;
    std::swap(k[j - 1], k[j]);
    EXPECT_TRUE(knots_reject(k, ctrl, "non-decreasing (knot " + std::to_string(j) + ")"))
        << "swap " << j;
  }
  EXPECT_TRUE(knots_reject(Knots{0, 2, 1, 3}, ctrl, "non-decreasing (knot 2)"));
  // wrong knot count: neither n + K + 1 = 10 nor n - K + 1 = 4
  for (std::size_t count : {0, 1, 2, 3, 5, 6, 8, 9, 11, 12}) {
    std::vector<double> k(count);
    for (std::size_t j = 0; j < count; ++j) k[j] = static_cast<double>(j);
    EXPECT_TRUE(knots_reject(k, ctrl, "knots (or n - K + 1), got " + std::to_string(count)))
        << count << " knots";
  }
  // non-finite knots
  for (double bad : {kNaN, kInf, -kInf}) {
    for (std::size_t j : {std::size_t{0}, std::size_t{4}, std::size_t{9}}) {
      auto k = full;
      k[j] = bad;
      EXPECT_TRUE(knots_reject(k, ctrl, "knot " + std::to_string(j) + " is not finite"))
          << "knot " << j << " = " << bad;
    }
    auto k = clamped;
    k[1] = bad;
    EXPECT_TRUE(knots_reject(k, ctrl, "knot 1 is not finite")) << "clamped knot 1 = " << bad;
  }
  // empty valid interval [tau_K, tau_n]
  const char* empty = "[tau_K, tau_n] is empty";
  EXPECT_TRUE(knots_reject(Knots(10, 2.0), ctrl, empty));
  EXPECT_TRUE(knots_reject(Knots{0, 1, 2, 3, 3, 3, 3, 7, 8, 9}, ctrl, empty));
  EXPECT_TRUE(knots_reject(Knots{1, 1, 1, 1}, ctrl, empty));
  EXPECT_TRUE(knots_reject(Knots{5, 5}, four, empty));
}

// At an interior knot x and its derivatives of order < K are continuous: across knot -+ delta
// they change by at most ~2 delta times the next derivative; the derivative of order K jumps.
template <int K>
void check_continuity(std::mt19937_64& urbg) {
  using liekit::SE3d;
  using Tangent = SE3d::Tangent;
  const int n = K + 5;
  const auto ctrl = random_walk<SE3d>(urbg, n);
  const double sigma = step_size(ctrl);
  const double delta = 1e-9;
  for (const auto& k : knot_setups(K, n, urbg, 0.4, 1.2)) {
    const auto s = make_spline<K, SE3d>(k, ctrl);
    for (int i = K + 1; i < n; ++i) {
      const double knot = s.knots()[static_cast<std::size_t>(i)];
      if (knot <= s.t_min() || knot >= s.t_max()) continue;  // clamped: no interior multiple knot
      const Eval<SE3d> l = eval_all(s, knot - delta), r = eval_all(s, knot + delta);
      const std::string where = "K = " + std::to_string(K) + ", " + k.name + ", knot " +
                                std::to_string(i) + " = " + std::to_string(knot);
      const std::array<Tangent, 4> dl = {Tangent::Zero(), l.vel, l.acc, l.jerk};
      const std::array<Tangent, 4> dr = {Tangent::Zero(), r.vel, r.acc, r.jerk};
      // order 0: |x(knot + delta) (-) x(knot - delta)| <= 2 delta |vel| (with a factor 2)
      const double jump0 = static_cast<double>(r.x.rminus(l.x).norm());
      EXPECT_LE(jump0, 4 * delta * (l.vel.norm() + r.vel.norm()) + kIdTol) << where;
      for (int d = 1; d < K; ++d) {
        const double jump = static_cast<double>((dr[d] - dl[d]).norm());
        const double bound =
            4 * delta * (dl[d + 1].norm() + dr[d + 1].norm()) + kIdTol * (dl[d].norm() + sigma);
        EXPECT_LE(jump, bound) << "derivative " << d << ", " << where;
      }
      if constexpr (K <= 3) {  // the derivative of order K jumps (a simple knot: C^(K-1) only)
        const double jump = static_cast<double>((dr[K] - dl[K]).norm());
        EXPECT_GT(jump, 1e-3 * sigma) << "derivative " << K << ", " << where;
      }
    }
  }
}

TEST(BSpline, SE3ContinuityAtKnots) {
  auto urbg = make_rng(302);
  check_continuity<2>(urbg);
  check_continuity<3>(urbg);
}

// World frame: x.Ad() vel = d/dh log(x(t + h) x(t)^-1).
TEST(BSpline, SE3WorldFrameVelocity) {
  using liekit::SE3d;
  auto urbg = make_rng(303);
  const auto ctrl = random_walk<SE3d>(urbg, 7);
  const BSpline<3, SE3d> s(random_knots(urbg, 11, 0.5, 0.4, 1.2), ctrl);
  const double sigma = step_size(ctrl);
  for (const TimeSample& ts : segment_times(s, {0.2, 0.6})) {
    const double t = ts.t, h = ts.h;
    SE3d::Tangent vel;
    const SE3d x = s.eval(t, &vel);
    const SE3d::Tangent world = x.Ad() * vel;
    const SE3d::Tangent num =
        time_derivative<Side::Left>([&](double r) { return s.eval(r); }, t, h);
    EXPECT_LE(err_over(world, num, world.norm() + sigma / h), kTimeFdTol) << "t = " << t;
    // and it is not the body-frame velocity
    EXPECT_GT((world - vel).norm(), 1e-3 * vel.norm()) << "t = " << t;
  }
}

// eval_segment (K + 1 control points, its own logs) is the uniform spline's segment: the same
// value, derivatives and Jacobians to rounding (the v_j are recomputed the same way, so up to a
// few eps; 1e-13 relative).
template <int K>
void check_eval_segment(std::mt19937_64& urbg) {
  using liekit::SE3d;
  const auto ctrl = random_walk<SE3d>(urbg, K + 4);
  const double t0 = 0.3, dt = 0.7;
  const BSpline<K, SE3d> s(t0, dt, ctrl);
  for (int seg = 0; seg < 4; ++seg) {
    std::array<SE3d, K + 1> window;
    for (int a = 0; a <= K; ++a)
      window[static_cast<std::size_t>(a)] = ctrl[static_cast<std::size_t>(seg + a)];
    for (const double u : {0.0, 0.3, 0.9}) {
      SE3d::Tangent v1, a1, v2, a2;
      typename BSpline<K, SE3d>::Jacobians J1, J2;
      const SE3d x1 = s.eval(t0 + (seg + u) * dt, &v1, &a1, J1);
      const SE3d x2 = BSpline<K, SE3d>::eval_segment(window, u, dt, &v2, &a2, &J2);
      EXPECT_LT(x2.rminus(x1).norm(), 1e-13);
      EXPECT_LT((v2 - v1).norm(), 1e-13 * (1 + v1.norm()));
      EXPECT_LT((a2 - a1).norm(), 1e-13 * (1 + a1.norm()));
      EXPECT_EQ(J2.first, 0);
      EXPECT_EQ(J1.first, seg);
      for (std::size_t a = 0; a <= K; ++a) {
        EXPECT_LT((J2.value[a] - J1.value[a]).norm(), 1e-13 * (1 + J1.value[a].norm()));
        EXPECT_LT((J2.vel[a] - J1.vel[a]).norm(), 1e-13 * (1 + J1.vel[a].norm()));
        EXPECT_LT((J2.acc[a] - J1.acc[a]).norm(), 1e-13 * (1 + J1.acc[a].norm()));
      }
    }
  }
}

TEST(BSpline, EvalSegmentIsTheUniformSegment) {
  auto urbg = make_rng(304);
  check_eval_segment<1>(urbg);
  check_eval_segment<3>(urbg);
  check_eval_segment<5>(urbg);
}

}  // namespace test_bspline

// BezierSpline (spline/bezier.hpp): quadratic and cubic factories hit their end values and
// velocities (19.8, 19.12); body velocity and acceleration agree with central differences;
// interpolate_c1 / interpolate_c2 pass through the data, are C1 (both) and C2 (c2 only; c1 is
// not C2 on curved groups); on R3 both are the natural cubic spline; the analytic Jacobians of
// the C2 residuals match numerical ones; bad input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/spline/bezier.hpp"
#include "test_throws.hpp"

namespace test_bezier {

using liekit_test::ThrowsNaming;

using liekit::R3d;
using liekit::SE2d;
using liekit::SE3d;
using liekit::SO3d;

template <class G>
typename G::Tangent random_tangent(double scale, std::mt19937_64& urbg) {
  std::normal_distribution<double> normal;
  typename G::Tangent a;
  for (int k = 0; k < G::Dof; ++k) a(k) = scale * normal(urbg);
  return a;
}

template <class G>
std::vector<G> random_walk(int n, double step, std::mt19937_64& urbg) {
  std::vector<G> x{G::Random(urbg)};
  for (int i = 1; i < n; ++i) x.push_back(x.back().rplus(random_tangent<G>(step, urbg)));
  return x;
}

// Non-uniform increasing times: gaps in [0.5, 1.5].
std::vector<double> random_times(int n, std::mt19937_64& urbg) {
  std::uniform_real_distribution<double> gap(0.5, 1.5);
  std::vector<double> t{-0.7};
  for (int i = 1; i < n; ++i) t.push_back(t.back() + gap(urbg));
  return t;
}

template <class G>
double dist(const G& a, const G& b) {
  return b.rminus(a).norm();
}

// Central differences of the curve: vel ~ (x(t+e) (-) x(t-e)) / 2e (body frame, error O(e^2)),
// acc ~ (vel(t+e) - vel(t-e)) / 2e.
template <class S>
void check_derivatives(const S& spline, double tol_vel, double tol_acc) {
  using Tangent = typename S::Tangent;
  const double e = 1e-5;
  for (int k = 1; k < 40; ++k) {
    const double t = spline.t_min() + (spline.t_max() - spline.t_min()) * (k + 0.37) / 40.0;
    Tangent vel, acc, vp, vm;
    spline.eval(t, &vel, &acc);
    const Tangent num_vel = spline(t + e).rminus(spline(t - e)) / (2 * e);
    // rminus is log(x(t-e)^-1 x(t+e)): the body velocity at the midpoint to O(e^2).
    spline.eval(t + e, &vp);
    spline.eval(t - e, &vm);
    const Tangent num_acc = (vp - vm) / (2 * e);
    EXPECT_LT((vel - num_vel).norm(), tol_vel * (1 + vel.norm())) << "t = " << t;
    EXPECT_LT((acc - num_acc).norm(), tol_acc * (1 + acc.norm())) << "t = " << t;
  }
}

template <class G>
class BezierTyped : public ::testing::Test {};
using Groups = ::testing::Types<SO3d, SE3d, SE2d, R3d>;
TYPED_TEST_SUITE(BezierTyped, Groups);

TYPED_TEST(BezierTyped, QuadraticHitsEndsAndStartVelocity) {
  using G = TypeParam;
  using Tangent = typename G::Tangent;
  std::mt19937_64 urbg(11);
  for (int trial = 0; trial < 20; ++trial) {
    const G xa = G::Random(urbg), xb = xa.rplus(random_tangent<G>(0.8, urbg));
    const Tangent aa = random_tangent<G>(0.7, urbg);
    const double t0 = 0.3, t1 = 1.9, h = t1 - t0;
    const auto s = liekit::spline::BezierSpline<2, G>::quadratic(xa, aa, xb, t0, t1);
    Tangent va, vb, acc;
    EXPECT_LT(dist(s.eval(t0, &va), xa), 1e-12);
    EXPECT_LT(dist(s.eval(t1, &vb, &acc), xb), 1e-12);
    EXPECT_LT((va - aa).norm(), 1e-12);
    const auto& seg = s.segments()[0];
    EXPECT_LT((vb - 2.0 * seg.v[1] / h).norm(), 1e-12);  // (19.9): d^r x at s = 1 is 2 v_2
    check_derivatives(s, 1e-8, 1e-7);
  }
}

TYPED_TEST(BezierTyped, CubicHitsEndsAndEndVelocities) {
  using G = TypeParam;
  using Tangent = typename G::Tangent;
  std::mt19937_64 urbg(12);
  for (int trial = 0; trial < 20; ++trial) {
    const G xa = G::Random(urbg), xb = xa.rplus(random_tangent<G>(0.8, urbg));
    const Tangent aa = random_tangent<G>(0.7, urbg), ab = random_tangent<G>(0.7, urbg);
    const double t0 = -1.0, t1 = 0.6, h = t1 - t0;
    const auto s = liekit::spline::BezierSpline<3, G>::cubic(xa, aa, xb, ab, t0, t1);
    Tangent va, vb, acca, accb;
    EXPECT_LT(dist(s.eval(t0, &va, &acca), xa), 1e-12);
    EXPECT_LT(dist(s.eval(t1, &vb, &accb), xb), 1e-12);
    EXPECT_LT((va - aa).norm(), 1e-12);
    EXPECT_LT((vb - ab).norm(), 1e-12);
    // (19.12) in t-units: 6 (v2 - v1) / h^2 and 6 (v3 - Ad_{exp(-v3)} v2) / h^2.
    const auto& v = s.segments()[0].v;
    EXPECT_LT((acca - 6.0 * (v[1] - v[0]) / (h * h)).norm(), 1e-12);
    const Tangent end = 6.0 * (v[2] - G::exp(-v[2]).Ad() * v[1]) / (h * h);
    EXPECT_LT((accb - end).norm(), 1e-12);
    check_derivatives(s, 1e-8, 1e-7);
  }
}

// The largest jump of vel (or acc) across the interior joints, from the two segments evaluated
// exactly at the joint, and from eval at t_i -/+ 1e-7; relative to the derivative's scale.
template <class S>
struct Jumps {
  double vel_exact = 0, acc_exact = 0, vel_near = 0, acc_near = 0, vel_scale = 0, acc_scale = 0;
};

template <class S>
Jumps<S> joint_jumps(const S& s) {
  using Tangent = typename S::Tangent;
  Jumps<S> j;
  const auto& t = s.times();
  for (int i = 0; i + 1 < s.num_segments(); ++i) {
    const double ha = t[i + 1] - t[i], hb = t[i + 2] - t[i + 1];
    Tangent va, aa, vb, ab;
    S::eval_segment(s.segments()[i], 1.0, ha, &va, &aa);
    S::eval_segment(s.segments()[i + 1], 0.0, hb, &vb, &ab);
    j.vel_exact = std::max(j.vel_exact, (va - vb).norm());
    j.acc_exact = std::max(j.acc_exact, (aa - ab).norm());
    j.vel_scale = std::max(j.vel_scale, va.norm());
    j.acc_scale = std::max(j.acc_scale, aa.norm());
    s.eval(t[i + 1] - 1e-7, &va, &aa);
    s.eval(t[i + 1] + 1e-7, &vb, &ab);
    j.vel_near = std::max(j.vel_near, (va - vb).norm());
    j.acc_near = std::max(j.acc_near, (aa - ab).norm());
  }
  return j;
}

template <class S, class G>
void expect_interpolates(const S& s, const std::vector<double>& t, const std::vector<G>& x) {
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_LT(dist(s(t[i]), x[i]), 1e-12) << i;
  // also the segment ends exactly (left and right limits at the joints)
  for (int i = 0; i < s.num_segments(); ++i) {
    EXPECT_LT(dist(S::eval_segment(s.segments()[i], 1.0), x[i + 1]), 1e-12) << i;
  }
}

TYPED_TEST(BezierTyped, InterpolateC1) {
  using G = TypeParam;
  std::mt19937_64 urbg(21);
  const int n = 12;
  const auto x = random_walk<G>(n, 0.6, urbg);
  const auto t = random_times(n, urbg);
  const auto s = liekit::spline::BezierSpline<3, G>::interpolate_c1(t, x);
  expect_interpolates(s, t, x);
  const auto j = joint_jumps(s);
  EXPECT_LT(j.vel_exact, 1e-12 * (1 + j.vel_scale));
  EXPECT_LT(j.vel_near, 1e-5 * (1 + j.vel_scale));  // ~ acc * 2e-7 (+ the acc jump)
  check_derivatives(s, 1e-8, 1e-7);
}

TYPED_TEST(BezierTyped, InterpolateC2) {
  using G = TypeParam;
  std::mt19937_64 urbg(22);
  const int n = 12;
  const auto x = random_walk<G>(n, 0.6, urbg);
  const auto t = random_times(n, urbg);
  typename liekit::spline::BezierSpline<3, G>::FitReport report;
  const auto s = liekit::spline::BezierSpline<3, G>::interpolate_c2(
      t, x, liekit::spline::BezierSpline<3, G>::default_options(), &report);
  EXPECT_LT(report.max_residual, 1e-10) << report.summary.message;
  expect_interpolates(s, t, x);
  const auto j = joint_jumps(s);
  EXPECT_LT(j.vel_exact, 1e-10 * (1 + j.vel_scale));
  EXPECT_LT(j.acc_exact, 1e-9 * (1 + j.acc_scale));
  EXPECT_LT(j.vel_near, 1e-5 * (1 + j.vel_scale));
  EXPECT_LT(j.acc_near, 1e-5 * (1 + j.acc_scale));  // ~ jerk * 2e-7
  // natural ends: zero acceleration at t_min and t_max
  typename G::Tangent v, a0, a1;
  s.eval(t.front(), &v, &a0);
  s.eval(t.back(), &v, &a1);
  EXPECT_LT(a0.norm(), 1e-9);
  EXPECT_LT(a1.norm(), 1e-9);
  check_derivatives(s, 1e-8, 1e-7);
}

// On curved groups the two-step C1 algorithm is not C2: the acceleration jumps by a large
// fraction of its size at the joints, while interpolate_c2 removes the jump.
template <class G>
void c1_is_not_c2() {
  std::mt19937_64 urbg(23);
  const int n = 10;
  const auto x = random_walk<G>(n, 1.0, urbg);
  const auto t = random_times(n, urbg);
  const auto c1 = liekit::spline::BezierSpline<3, G>::interpolate_c1(t, x);
  const auto c2 = liekit::spline::BezierSpline<3, G>::interpolate_c2(t, x);
  const auto j1 = joint_jumps(c1), j2 = joint_jumps(c2);
  EXPECT_GT(j1.acc_exact, 1e-2 * j1.acc_scale);
  EXPECT_GT(j1.acc_near, 1e-2 * j1.acc_scale);
  EXPECT_LT(j2.acc_exact, 1e-9 * (1 + j2.acc_scale));
}

TEST(Bezier, C1IsNotC2OnSO3) {
  c1_is_not_c2<SO3d>();
}
TEST(Bezier, C1IsNotC2OnSE3) {
  c1_is_not_c2<SE3d>();
}

// Classical natural cubic spline on R^3 via the second derivatives M_i (M_0 = M_n = 0):
// h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (D_i - D_{i-1}), D_i =
// (p_{i+1}-p_i)/h_i.
struct NaturalSpline {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p, M;
  NaturalSpline(std::vector<double> times, std::vector<Eigen::Vector3d> pts)
      : t(std::move(times)), p(std::move(pts)) {
    const int n = static_cast<int>(p.size()) - 1;
    M.assign(p.size(), Eigen::Vector3d::Zero());
    if (n < 2) return;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n - 1, n - 1);
    Eigen::MatrixXd b(n - 1, 3);
    for (int i = 1; i < n; ++i) {
      const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
      A(i - 1, i - 1) = 2 * (h0 + h1);
      if (i > 1) A(i - 1, i - 2) = h0;
      if (i < n - 1) A(i - 1, i) = h1;
      b.row(i - 1) = (6 * ((p[i + 1] - p[i]) / h1 - (p[i] - p[i - 1]) / h0)).transpose();
    }
    const Eigen::MatrixXd sol = A.partialPivLu().solve(b);
    for (int i = 1; i < n; ++i) M[i] = sol.row(i - 1).transpose();
  }
  Eigen::Vector3d operator()(double x) const {
    std::size_t i = 0;
    while (i + 2 < t.size() && x > t[i + 1]) ++i;
    const double h = t[i + 1] - t[i], a = t[i + 1] - x, c = x - t[i];
    return M[i] * a * a * a / (6 * h) + M[i + 1] * c * c * c / (6 * h) +
           (p[i] / h - M[i] * h / 6) * a + (p[i + 1] / h - M[i + 1] * h / 6) * c;
  }
};

TEST(Bezier, R3MatchesNaturalCubicSpline) {
  std::mt19937_64 urbg(31);
  const int n = 9;
  const auto x = random_walk<R3d>(n, 1.0, urbg);
  const auto t = random_times(n, urbg);
  std::vector<Eigen::Vector3d> p;
  for (const auto& xi : x) p.push_back(xi.coeffs());
  const NaturalSpline ref(t, p);
  const auto c1 = liekit::spline::BezierSpline<3, R3d>::interpolate_c1(t, x);
  const auto c2 = liekit::spline::BezierSpline<3, R3d>::interpolate_c2(t, x);
  for (int k = 0; k <= 200; ++k) {
    const double tk = t.front() + (t.back() - t.front()) * k / 200.0;
    EXPECT_LT((c1(tk).coeffs() - ref(tk)).norm(), 1e-10) << tk;
    EXPECT_LT((c2(tk).coeffs() - ref(tk)).norm(), 1e-10) << tk;
  }
}

// The analytic Jacobians of the residual pieces of (19.14) against numerical_jacobian.
template <class G>
void residual_jacobians() {
  using S = liekit::spline::BezierSpline<3, G>;
  using Tangent = typename G::Tangent;
  using Jacobian = typename G::Jacobian;
  std::mt19937_64 urbg(41);
  for (int trial = 0; trial < 10; ++trial) {
    const G dinv = G::Random(urbg);
    const Tangent v1 = random_tangent<G>(0.5, urbg), v2 = random_tangent<G>(0.5, urbg),
                  v3 = random_tangent<G>(0.5, urbg);
    Tangent r;
    Jacobian J1, J2, J3, E2, E3;
    ASSERT_TRUE(S::interpolation(dinv, v1, v2, v3, r, &J1, &J2, &J3));
    auto f = [&](const Tangent& a, const Tangent& b, const Tangent& c) {
      Tangent out;
      S::interpolation(dinv, a, b, c, out, nullptr, nullptr, nullptr);
      return out;
    };
    const Jacobian N1 =
        liekit::numerical_jacobian([&](const Tangent& a) { return f(a, v2, v3); }, v1);
    const Jacobian N2 =
        liekit::numerical_jacobian([&](const Tangent& b) { return f(v1, b, v3); }, v2);
    const Jacobian N3 =
        liekit::numerical_jacobian([&](const Tangent& c) { return f(v1, v2, c); }, v3);
    EXPECT_LT((J1 - N1).norm(), 1e-7);
    EXPECT_LT((J2 - N2).norm(), 1e-7);
    EXPECT_LT((J3 - N3).norm(), 1e-7);
    S::end_acceleration(v2, v3, r, &E2, &E3);
    auto g = [&](const Tangent& b, const Tangent& c) {
      Tangent out;
      S::end_acceleration(b, c, out, nullptr, nullptr);
      return out;
    };
    const Jacobian M2 = liekit::numerical_jacobian([&](const Tangent& b) { return g(b, v3); }, v2);
    const Jacobian M3 = liekit::numerical_jacobian([&](const Tangent& c) { return g(v2, c); }, v3);
    EXPECT_LT((E2 - M2).norm(), 1e-7);
    EXPECT_LT((E3 - M3).norm(), 1e-7);
  }
}

TEST(Bezier, ResidualJacobiansSO3) {
  residual_jacobians<SO3d>();
}
TEST(Bezier, ResidualJacobiansSE3) {
  residual_jacobians<SE3d>();
}
TEST(Bezier, ResidualJacobiansSE2) {
  residual_jacobians<SE2d>();
}

// The open question of the notes: does LM solve the C2 system?  Random walks with growing
// increments per segment (up to ~pi: SO3's log wraps there) and time gaps in [0.05, 5]
// (ratios up to 100): the largest residual reaches ~1e-14 in every case.
template <class G>
void c2_converges(double step, double gap_lo, double gap_hi, int seed) {
  std::mt19937_64 urbg(seed);
  const int n = 15;
  const auto x = random_walk<G>(n, step, urbg);
  std::uniform_real_distribution<double> gap(gap_lo, gap_hi);
  std::vector<double> t{0.0};
  for (int i = 1; i < n; ++i) t.push_back(t.back() + gap(urbg));
  using S = liekit::spline::BezierSpline<3, G>;
  typename S::FitReport report;
  const auto s = S::interpolate_c2(t, x, S::default_options(), &report);
  EXPECT_LT(report.max_residual, 1e-11)
      << "step " << step << " seed " << seed << ": " << report.summary.message;
  expect_interpolates(s, t, x);
  const auto j = joint_jumps(s);
  EXPECT_LT(j.acc_exact, 1e-9 * (1 + j.acc_scale)) << "step " << step << " seed " << seed;
}

TEST(Bezier, C2ConvergesOnRandomWalks) {
  // seeds 1 and 3 include cases where LM ends with |v_2| > pi on SO3 (see interpolate_c2)
  for (int seed : {1, 3}) {
    c2_converges<SO3d>(3.0, 0.05, 5.0, seed);
    c2_converges<SE3d>(3.0, 0.05, 5.0, seed);
    c2_converges<SE2d>(3.0, 0.05, 5.0, seed);
  }
  c2_converges<SO3d>(1.0, 0.05, 5.0, 1);
  c2_converges<SO3d>(0.1, 0.5, 1.5, 2);
}

TEST(Bezier, TwoPointsAndClampingAndNaN) {
  std::mt19937_64 urbg(61);
  const auto x = random_walk<SE3d>(2, 0.5, urbg);
  const std::vector<double> t{1.0, 3.0};
  const auto c1 = liekit::spline::BezierSpline<3, SE3d>::interpolate_c1(t, x);
  const auto c2 = liekit::spline::BezierSpline<3, SE3d>::interpolate_c2(t, x);
  // two points: the geodesic x0 exp(s log(x0^-1 x1)) for both
  const SE3d::Tangent d = x[1].rminus(x[0]);
  for (double s : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    const SE3d g = x[0].rplus(s * d);
    EXPECT_LT(dist(c1(1.0 + 2 * s), g), 1e-12);
    EXPECT_LT(dist(c2(1.0 + 2 * s), g), 1e-12);
  }
  // clamping: outside the interval, the end value and the end derivatives
  SE3d::Tangent v_out, v_end;
  EXPECT_LT(dist(c1.eval(-5.0, &v_out), x[0]), 1e-12);
  c1.eval(1.0, &v_end);
  EXPECT_LT((v_out - v_end).norm(), 1e-15);
  EXPECT_LT(dist(c1(10.0), x[1]), 1e-12);
  SE3d::Tangent v, a;
  const SE3d nan = c1.eval(std::numeric_limits<double>::quiet_NaN(), &v, &a);
  EXPECT_TRUE(nan.coeffs().array().isNaN().all());
  EXPECT_TRUE(v.array().isNaN().all());
  EXPECT_TRUE(a.array().isNaN().all());
}

TEST(Bezier, RejectsBadInput) {
  using S = liekit::spline::BezierSpline<3, SO3d>;
  std::mt19937_64 urbg(71);
  const auto x = random_walk<SO3d>(3, 0.5, urbg);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto rejects = [](auto make, const char* what) {
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(make, {"spline::BezierSpline", what}));
  };
  rejects([&] { S::interpolate_c1({0.0}, {x[0]}); }, "at least 2 points, got 1");
  rejects([&] { S::interpolate_c1({0.0, 1.0, 1.0}, x); }, "(time 2)");
  rejects([&] { S::interpolate_c1({0.0, 2.0, 1.0}, x); }, "(time 2)");
  rejects([&] { S::interpolate_c1({0.0, 1.0, inf}, x); }, "time 2 is not finite");
  rejects([&] { S::interpolate_c2({nan, 1.0, 2.0}, x); }, "time 0 is not finite");
  rejects([&] { S::interpolate_c2({0.0, 1.0}, x); }, "got 2 times for 3 points");
  const SO3d::Tangent zero = SO3d::Tangent::Zero();
  rejects([&] { S::cubic(x[0], zero, x[1], zero, 1.0, 1.0); }, "(time 1)");
  using Q = liekit::spline::BezierSpline<2, SO3d>;
  rejects([&] { Q::quadratic(x[0], zero, x[1], 2.0, 1.0); }, "(time 1)");
}

}  // namespace test_bezier

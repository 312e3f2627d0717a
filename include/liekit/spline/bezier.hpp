// Cumulative Bezier splines on Lie groups (reference notes 19.1, 19.3).
//
// A segment of degree K on [t_i, t_{i+1}], in s = (t - t_i) / h_i (h_i = t_{i+1} - t_i):
//
//     x(s) = x0 exp(b_1(s) v_1) exp(b_2(s) v_2) ... exp(b_K(s) v_K),   s in [0, 1]   (19.3)
//
// with b_j(s) = sum_{l >= j} B_{l,K}(s) the cumulative Bernstein basis (19.6).  On Rn this is the
// classical Bezier curve with control points P_0 = x0, P_j = P_{j-1} + v_j.  At the ends (19.8):
// x(0) = x0, x(1) = x0 exp(v_1) .. exp(v_K), dx/ds = K v_1 at s = 0 and K v_K at s = 1.
//
// Derivatives are in the body frame (right, d^r): vel = x^-1 dx/dt as a tangent (19.26), acc =
// d/dt vel (19.29), both with respect to t, so the s-derivatives carry 1/h_i and 1/h_i^2.  The
// world-frame velocity is x.Ad() * vel (19.27).
//
// Outside [t_min(), t_max()] t is clamped: the value and derivatives are those at the nearer end
// (the derivatives of the end segment there, not zero).  A NaN t gives a NaN element and NaN
// derivatives.  eval() never throws and never allocates; factories validate their input and
// throw std::invalid_argument.
//
// Interpolation through timestamped points (t_i, x_i), i = 0..n, with cubic segments
// (x0 of segment i = x_i, coefficients v_{1,i}, v_{2,i}, v_{3,i}):
//
//  - interpolate_c1(): the two-step algorithm of 19.1.2.  Step 1 solves the linearized system
//    (19.15) -- which, read with d_i = log(x_i^-1 x_{i+1}) as the increments of a flat curve, is
//    the natural cubic spline through p_0 = 0, p_{i+1} = p_i + d_i (a tridiagonal system for the
//    slopes m_i, solved here per tangent coordinate); v_{1,i} = h_i m_i / 3, v_{3,i} =
//    h_i m_{i+1} / 3.  Step 2 sets v_{2,i} = log(exp(-v_{1,i}) x_i^-1 x_{i+1} exp(-v_{3,i}))
//    (19.13), which makes each segment end exactly at x_{i+1}.  The velocities 3 v_{3,i} / h_i
//    and 3 v_{1,i+1} / h_{i+1} at a joint agree, so the spline is C1; the accelerations in
//    general do not agree on a curved group (on Rn it is the natural cubic spline, C2).
//
//  - interpolate_c2(): solves the nonlinear continuity system (19.14), rescaled for
//    non-uniform times, with the sparse Levenberg-Marquardt of optim/lm_sparse.hpp and analytic
//    Jacobians, starting from the C1 spline.  Derivation of the scaled system: by (19.12) a
//    segment has, in s-units, dx/ds = 3 v_1 at s = 0, 3 v_3 at s = 1, and d^2x/ds^2 (body) =
//    6 (v_2 - v_1) at s = 0, 6 (v_3 - Ad_{exp(-v_3)} v_2) at s = 1.  With d/dt = (1/h) d/ds
//    continuity of the t-derivatives at the joint x_{i+1} reads
//        v_{3,i} / h_i = v_{1,i+1} / h_{i+1},                                         (C1)
//        (v_{3,i} - Ad_{exp(-v_{3,i})} v_{2,i}) / h_i^2 = (v_{2,i+1} - v_{1,i+1}) / h_{i+1}^2 (C2)
//    for i = 0..n-2, plus the natural ends v_{2,0} = v_{1,0} and Ad_{exp(-v_{3,n-1})} v_{2,n-1}
//    = v_{3,n-1} (zero acceleration), and interpolation exp(v_{1,i}) exp(v_{2,i}) exp(v_{3,i}) =
//    x_i^-1 x_{i+1}.  For h_i = 1 this is (19.14) up to the sign of the second-derivative row:
//    the notes write Ad v_{2,i} - v_{3,i} = v_{2,i+1} - v_{1,i+1}, which contradicts (19.12)
//    (on R it would read P_1 - 2P_2 + P_3 = -(P'_0 - 2P'_1 + P'_2)); the version above is the
//    one that follows from (19.12) and gives the natural spline on Rn.  (C1) is multiplied by
//    hb = (h_i + h_{i+1}) / 2 and (C2) by hb^2 so that every residual is in tangent units.  The
//    system is square: 3 n Dof equations in 3 n Dof unknowns.  After the solve v_{2,i} is
//    polished by Newton steps on its own branch so that interpolation is exact to rounding
//    (falling back to step 2 above, i.e. a C1 segment, where the solver stopped far off).
//
//    Existence / convergence (the notes' open question).  On Rn the system is linear and
//    nonsingular (the natural-spline matrix is strictly diagonally dominant); the start is then
//    already the solution.  On a curved group it is a smooth perturbation of that nonsingular
//    system, so by the implicit function theorem a solution exists near the linearized one when
//    the increments |log(x_i^-1 x_{i+1})| are small (the curvature terms are of second order in
//    them), and Gauss-Newton / LM converge quadratically to it from the C1 start.  Beyond that
//    there is no proof here, and uniqueness is not claimed either (LM finds a solution reached
//    from the C1 start): interpolate_c2() reports the largest residual (FitReport) so that a
//    caller can tell.  With very non-uniform times the solution can be wild, as the flat natural
//    spline is (the cases tried: docs/spline.md).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "../lie_group_base.hpp"
#include "../optim/lm_sparse.hpp"
#include "../optim/problem.hpp"
#include "../rn.hpp"
#include "bspline.hpp"

namespace liekit::spline {

namespace detail {

// Cumulative Bernstein basis of degree K in the power basis: b_j(s) = sum_l M[l][j] s^l,
// j = 0..K (b_0 = 1).  B_{l,K}(s) = C(K,l) s^l (1-s)^(K-l) = C(K,l) sum_m C(K-l,m) (-1)^m s^(l+m).
template <int K>
constexpr std::array<std::array<double, K + 1>, K + 1> cumulative_bernstein() {
  auto binom = [](int n, int k) {
    double r = 1.0;
    for (int q = 1; q <= k; ++q) r = r * (n - k + q) / q;
    return r;
  };
  std::array<std::array<double, K + 1>, K + 1> c{};  // c[l][p]: coefficient of s^p in B_{l,K}
  for (int l = 0; l <= K; ++l) {
    for (int m = 0; m <= K - l; ++m) {
      c[l][l + m] = binom(K, l) * binom(K - l, m) * ((m % 2) ? -1.0 : 1.0);
    }
  }
  std::array<std::array<double, K + 1>, K + 1> M{};
  for (int p = 0; p <= K; ++p) {
    double sum = 0.0;
    for (int j = K; j >= 0; --j) {
      sum += c[j][p];
      M[p][j] = sum;
    }
  }
  return M;
}

}  // namespace detail

template <int K, LieGroupType G_>
class BezierSpline {
  static_assert(K >= 1, "the degree K must be at least 1");

 public:
  using G = typename G_::Group;
  using Tangent = typename G::Tangent;
  using Jacobian = typename G::Jacobian;
  static constexpr int Degree = K;
  static constexpr int Dof = G::Dof;

  // One Bezier segment: x(s) = x0 exp(b_1 v[0]) .. exp(b_K v[K-1]).
  struct Segment {
    G x0;
    std::array<Tangent, K> v;
  };

  // What interpolate_c2() reached: the LM summary and the largest |residual| component of the
  // scaled system (C1, C2, ends and interpolation) at the LM result, before the v_2 polish.
  struct FitReport {
    optim::SparseSummary summary;
    double max_residual = std::numeric_limits<double>::quiet_NaN();
  };

  // n segments on times t_0 < .. < t_n (n + 1 finite, strictly increasing times).
  BezierSpline(std::vector<double> times, std::vector<Segment> segments)
      : times_(std::move(times)), segments_(std::move(segments)) {
    check_times(times_);
    check(segments_.size() + 1 == times_.size(), "needs one segment per pair of times");
  }

  double t_min() const { return times_.front(); }
  double t_max() const { return times_.back(); }
  int num_segments() const { return static_cast<int>(segments_.size()); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<Segment>& segments() const { return segments_; }

  G operator()(double t) const { return eval(t); }

  // x(t) and, when asked for, the body velocity and acceleration with respect to t.
  G eval(double t, Tangent* vel = nullptr, Tangent* acc = nullptr) const {
    if (std::isnan(t)) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      if (vel) vel->setConstant(nan);
      if (acc) acc->setConstant(nan);
      typename G::Coeffs c;
      c.setConstant(nan);
      return G::from_coeffs_unchecked(c);
    }
    const double tc = std::clamp(t, t_min(), t_max());
    const auto it = std::upper_bound(times_.begin(), times_.end(), tc);
    std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - times_.begin() - 1, 0));
    i = std::min(i, segments_.size() - 1);
    const double h = times_[i + 1] - times_[i];
    const double s = std::clamp((tc - times_[i]) / h, 0.0, 1.0);
    return eval_segment(segments_[i], s, h, vel, acc);
  }

  // One segment at s in [0, 1]; derivatives with respect to t = t_i + h s: the product and the
  // recursion (19.26), (19.29) of BSpline, over the cumulative Bernstein basis.
  static G eval_segment(const Segment& seg, double s, double h = 1.0, Tangent* vel = nullptr,
                        Tangent* acc = nullptr) {
    static constexpr detail::Matrix<K> kBernstein = detail::cumulative_bernstein<K>();
    std::array<Tangent, K + 1> v;  // BSpline's indexing: v[1..K]
    v[0].setZero();
    for (int j = 1; j <= K; ++j) v[j] = seg.v[static_cast<std::size_t>(j - 1)];
    return BSpline<K, G>::evaluate_product(seg.x0, v.data(), kBernstein, s, h, vel, acc);
  }

  // ---- factories -------------------------------------------------------------------------

  // Quadratic from x(t0) = xa, body velocity aa at t0 (per unit t) and x(t1) = xb (19.9):
  // in s-units a_s = h aa, v_1 = a_s / 2, v_2 = log(exp(-v_1) xa^-1 xb).
  static BezierSpline quadratic(const G& xa, const Tangent& aa, const G& xb, double t0,
                                double t1) requires(K == 2) {
    check_times({t0, t1});
    check(aa.allFinite(), "the velocity is not finite");
    const double h = t1 - t0;
    Segment seg{xa, {}};
    seg.v[0] = 0.5 * h * aa;
    seg.v[1] = (G::exp(-seg.v[0]) * xa.inverse() * xb).log();
    return BezierSpline({t0, t1}, {seg});
  }

  // Cubic from end values xa, xb and body velocities aa, ab (per unit t) (19.13).
  static BezierSpline cubic(const G& xa, const Tangent& aa, const G& xb, const Tangent& ab,
                            double t0, double t1) requires(K == 3) {
    check_times({t0, t1});
    check(aa.allFinite() && ab.allFinite(), "the velocities are not finite");
    return BezierSpline({t0, t1},
                        {cubic_segment(xa, xb, (t1 - t0) * aa / 3.0, (t1 - t0) * ab / 3.0)});
  }

  // C1 interpolating cubic spline through (times[i], points[i]) (19.1.2, see the top).
  static BezierSpline interpolate_c1(const std::vector<double>& times,
                                     const std::vector<G>& points) requires(K == 3) {
    check_data(times, points);
    return BezierSpline(times, c1_segments(times, points));
  }

  // C2 interpolating cubic spline (the scaled system (19.14), see the top), by LM from the C1
  // spline.  report, when given, receives the solver summary and the largest residual.
  static BezierSpline interpolate_c2(const std::vector<double>& times, const std::vector<G>& points,
                                     const optim::SparseOptions& options = default_options(),
                                     FitReport* report = nullptr) requires(K == 3) {
    check_data(times, points);
    std::vector<Segment> segs = c1_segments(times, points);
    std::vector<double> z = stacked_coefficients(segs);  // the unknowns, solved in place
    optim::Problem problem;
    const std::vector<optim::Var<Unknown>> var = add_unknowns(problem, z);
    add_interpolation_residuals(problem, var, points);
    add_joint_residuals(problem, var, times);
    add_natural_ends(problem, var);
    const FitReport reached = solve_c2(problem, options);
    for (std::size_t i = 0; i < segs.size(); ++i) {
      segs[i] = exact_segment(points[i], points[i + 1], Eigen::Map<const Tangent>(at(z, i, 0)),
                              Eigen::Map<const Tangent>(at(z, i, 1)),
                              Eigen::Map<const Tangent>(at(z, i, 2)));
    }
    if (report) *report = reached;
    return BezierSpline(times, std::move(segs));
  }

  static optim::SparseOptions default_options() {
    optim::SparseOptions o;
    o.ftol = 1e-16;
    o.xtol = 1e-16;
    o.gtol = 1e-16;
    o.max_iterations = 200;
    return o;
  }

  // Residual pieces of the scaled (19.14), public so that the test can check the Jacobians.
  // Interpolation: r = log(d^-1 exp(v1) exp(v2) exp(v3)) with dinv = d^-1, d = x_i^-1 x_{i+1}.
  static bool interpolation(const G& dinv, const Tangent& v1, const Tangent& v2, const Tangent& v3,
                            Tangent& r, Jacobian* J1, Jacobian* J2, Jacobian* J3) {
    Jacobian D1, D2, D3, L;
    const G e1 = G::exp(v1, &D1), e2 = G::exp(v2, &D2), e3 = G::exp(v3, &D3);
    r = (dinv * e1 * e2 * e3).log(&L);
    if (!r.allFinite()) return false;
    if (J3) *J3 = L * D3;
    if (J2) *J2 = L * e3.inverse().Ad() * D2;
    if (J1) *J1 = L * (e2 * e3).inverse().Ad() * D1;
    return true;
  }

  // Acceleration at the end of a segment in s-units / 6: e = v3 - Ad_{exp(-v3)} v2.  With
  // z = Ad_{exp(-v3)} v2: dz/dv2 = Ad_{exp(-v3)}, dz/dv3 = ad_z dr_exp(v3) (exp(-(v3 + dv)) =
  // exp(-dr_exp(v3) dv) exp(-v3), and Ad_{exp(-u)} z = z - [u, z] to first order).
  static void end_acceleration(const Tangent& v2, const Tangent& v3, Tangent& e, Jacobian* J2,
                               Jacobian* J3) {
    Jacobian D3;
    const G e3 = G::exp(v3, &D3);
    const Jacobian adj = e3.inverse().Ad();
    const Tangent z = adj * v2;
    e = v3 - z;
    if (J2) *J2 = -adj;
    if (J3) *J3 = Jacobian::Identity() - G::ad(z) * D3;
  }

 private:
  // ---- the C2 system: unknowns v_{1,i}, v_{2,i}, v_{3,i} of every segment, stacked ----------
  using Unknown = Rn<double, Dof>;
  using Vec = Eigen::Matrix<double, Dof, 1>;
  using Blk = Eigen::Matrix<double, Dof, Dof>;

  // Coefficient j of segment i in the stacked unknowns.
  static double* at(std::vector<double>& z, std::size_t i, int j) {
    return z.data() + (3 * i + static_cast<std::size_t>(j)) * Dof;
  }

  static std::vector<double> stacked_coefficients(const std::vector<Segment>& segs) {
    std::vector<double> z(3 * segs.size() * Dof);
    for (std::size_t i = 0; i < segs.size(); ++i)
      for (int j = 0; j < 3; ++j) Eigen::Map<Tangent>(at(z, i, j)) = segs[i].v[j];
    return z;
  }

  static std::vector<optim::Var<Unknown>> add_unknowns(optim::Problem& problem,
                                                       std::vector<double>& z) {
    const std::size_t n = z.size() / (3 * Dof);
    std::vector<optim::Var<Unknown>> var(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int j = 0; j < 3; ++j) var[3 * i + j] = problem.add_variable<Unknown>(at(z, i, j));
    return var;
  }

  // exp(v_{1,i}) exp(v_{2,i}) exp(v_{3,i}) = x_i^-1 x_{i+1} (the residual functors have analytic
  // Jacobians; see the top of optim/problem.hpp).
  static void add_interpolation_residuals(optim::Problem& problem,
                                          const std::vector<optim::Var<Unknown>>& var,
                                          const std::vector<G>& points) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const G dinv = (points[i].inverse() * points[i + 1]).inverse();
      problem.add_analytic_residual<Dof>(
          [dinv](const Unknown& a, const Unknown& b, const Unknown& c, Vec& r, Blk* J1, Blk* J2,
                 Blk* J3) {
            return interpolation(dinv, a.coeffs(), b.coeffs(), c.coeffs(), r, J1, J2, J3);
          },
          var[3 * i], var[3 * i + 1], var[3 * i + 2]);
    }
  }

  // (C1) times hb and (C2) times hb^2 at every joint x_{i+1}, hb = (h_i + h_{i+1}) / 2.
  static void add_joint_residuals(optim::Problem& problem,
                                  const std::vector<optim::Var<Unknown>>& var,
                                  const std::vector<double>& times) {
    const Blk I = Blk::Identity();
    for (std::size_t i = 0; i + 2 < times.size(); ++i) {
      const double h0 = times[i + 1] - times[i], h1 = times[i + 2] - times[i + 1];
      const double hb = 0.5 * (h0 + h1);
      const double ca = hb / h0, cb = hb / h1;
      problem.add_analytic_residual<Dof>(
          [ca, cb, I](const Unknown& v3, const Unknown& v1n, Vec& r, Blk* Ja, Blk* Jb) {
            r = ca * v3.coeffs() - cb * v1n.coeffs();
            if (Ja) *Ja = ca * I;
            if (Jb) *Jb = -cb * I;
            return true;
          },
          var[3 * i + 2], var[3 * (i + 1)]);
      const double qa = ca * ca, qb = cb * cb;
      problem.add_analytic_residual<Dof>(
          [qa, qb, I](const Unknown& v2, const Unknown& v3, const Unknown& v1n, const Unknown& v2n,
                      Vec& r, Blk* J2, Blk* J3, Blk* J1n, Blk* J2n) {
            Vec e;
            end_acceleration(v2.coeffs(), v3.coeffs(), e, J2, J3);
            r = qa * e - qb * (v2n.coeffs() - v1n.coeffs());
            if (J2) *J2 *= qa;
            if (J3) *J3 *= qa;
            if (J1n) *J1n = qb * I;
            if (J2n) *J2n = -qb * I;
            return true;
          },
          var[3 * i + 1], var[3 * i + 2], var[3 * (i + 1)], var[3 * (i + 1) + 1]);
    }
  }

  // Zero acceleration at both ends: v_{2,0} = v_{1,0}, Ad_{exp(-v_{3,n-1})} v_{2,n-1} = v_{3,n-1}.
  static void add_natural_ends(optim::Problem& problem,
                               const std::vector<optim::Var<Unknown>>& var) {
    const Blk I = Blk::Identity();
    problem.add_analytic_residual<Dof>(
        [I](const Unknown& v1, const Unknown& v2, Vec& r, Blk* J1, Blk* J2) {
          r = v2.coeffs() - v1.coeffs();
          if (J1) *J1 = -I;
          if (J2) *J2 = I;
          return true;
        },
        var[0], var[1]);
    const std::size_t last = var.size() / 3 - 1;
    problem.add_analytic_residual<Dof>(
        [](const Unknown& v2, const Unknown& v3, Vec& r, Blk* J2, Blk* J3) {
          end_acceleration(v2.coeffs(), v3.coeffs(), r, J2, J3);
          return true;
        },
        var[3 * last + 1], var[3 * last + 2]);
  }

  // LM, and the largest residual component at its result.
  static FitReport solve_c2(optim::Problem& problem, const optim::SparseOptions& options) {
    FitReport reached;
    reached.summary = optim::solve_sparse(problem, options);
    Eigen::VectorXd r;
    reached.max_residual = optim::evaluate(problem, r) ? r.cwiseAbs().maxCoeff()
                                                       : std::numeric_limits<double>::infinity();
    return reached;
  }

  // Segment xa .. xb from the solved v1, v2, v3, interpolating exactly: v_2 is corrected by
  // Newton steps on its own branch, v_2 += dr_expinv(v_2) eps with eps = log(exp(-v_2)
  // exp(-v_1) d exp(-v_3)).  Not the principal log of step 2: LM may converge to |v_2| beyond
  // the log's range (e.g. pi on SO3), and the principal log would give another segment with the
  // same ends but a different acceleration.  Where that fails (LM stopped far from a solution)
  // step 2 closes the segment: C1 remains.
  static Segment exact_segment(const G& xa, const G& xb, const Tangent& v1, Tangent v2,
                               const Tangent& v3) {
    const G target = G::exp(-v1) * xa.inverse() * xb * G::exp(-v3);
    double err = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4 && err > 0; ++k) {
      const Tangent eps = (G::exp(-v2) * target).log();
      err = eps.allFinite() ? eps.norm() : std::numeric_limits<double>::infinity();
      if (!(err < 1e-6)) break;
      v2 += G::dr_expinv(v2) * eps;
    }
    if (err < 1e-6 && v2.allFinite() && (G::exp(-v2) * target).log().norm() < 1e-13) {
      return Segment{xa, {v1, v2, v3}};
    }
    return cubic_segment(xa, xb, v1, v3);
  }

  static void check(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("spline::BezierSpline: " + what);
  }

  static void check_times(const std::vector<double>& t) {
    check(t.size() >= 2, "needs at least 2 times");
    for (std::size_t i = 0; i < t.size(); ++i) {
      check(std::isfinite(t[i]), "time " + std::to_string(i) + " is not finite");
      check(i == 0 || t[i - 1] < t[i],
            "times must be strictly increasing (time " + std::to_string(i) + ")");
    }
  }

  static void check_data(const std::vector<double>& times, const std::vector<G>& points) {
    check(points.size() >= 2, "needs at least 2 points, got " + std::to_string(points.size()));
    check(times.size() == points.size(), "needs one time per point, got " +
                                             std::to_string(times.size()) + " times for " +
                                             std::to_string(points.size()) + " points");
    check_times(times);
    for (std::size_t i = 0; i < points.size(); ++i)
      check(points[i].coeffs().allFinite(), "point " + std::to_string(i) + " is not finite");
  }

  // (19.13) in s-units: v_1, v_3 given, v_2 closes the segment exactly at xb.
  static Segment cubic_segment(const G& xa, const G& xb, const Tangent& v1, const Tangent& v3) {
    Segment seg{xa, {}};
    seg.v[0] = v1;
    seg.v[2] = v3;
    seg.v[1] = (G::exp(-v1) * xa.inverse() * xb * G::exp(-v3)).log();
    return seg;
  }

  // Steps 1 and 2 of 19.1.2 (see the top).
  static std::vector<Segment> c1_segments(const std::vector<double>& times,
                                          const std::vector<G>& points) {
    const std::size_t n = points.size() - 1;
    std::vector<double> h(n);
    std::vector<Tangent> d(n);
    for (std::size_t i = 0; i < n; ++i) {
      h[i] = times[i + 1] - times[i];
      d[i] = (points[i].inverse() * points[i + 1]).log();
    }
    // Natural-spline slopes: symmetric tridiagonal, diagonal diag, off-diagonal 1/h_i.
    std::vector<double> diag(n + 1);
    std::vector<Tangent> rhs(n + 1), m(n + 1);
    for (std::size_t i = 0; i <= n; ++i) {
      diag[i] = 0.0;
      rhs[i].setZero();
      if (i > 0) {
        diag[i] += 2.0 / h[i - 1];
        rhs[i] += 3.0 * d[i - 1] / (h[i - 1] * h[i - 1]);
      }
      if (i < n) {
        diag[i] += 2.0 / h[i];
        rhs[i] += 3.0 * d[i] / (h[i] * h[i]);
      }
    }
    // Thomas algorithm (the matrix is strictly diagonally dominant).
    std::vector<double> cp(n + 1);
    for (std::size_t i = 0; i <= n; ++i) {
      double den = diag[i];
      if (i > 0) {
        const double off = 1.0 / h[i - 1];
        den -= off * cp[i - 1];
        rhs[i] -= off * rhs[i - 1];
      }
      cp[i] = i < n ? (1.0 / h[i]) / den : 0.0;
      rhs[i] /= den;
    }
    m[n] = rhs[n];
    for (std::size_t i = n; i-- > 0;) m[i] = rhs[i] - cp[i] * m[i + 1];
    std::vector<Segment> segs(n);
    for (std::size_t i = 0; i < n; ++i)
      segs[i] = cubic_segment(points[i], points[i + 1], h[i] * m[i] / 3.0, h[i] * m[i + 1] / 3.0);
    return segs;
  }

  std::vector<double> times_;
  std::vector<Segment> segments_;
};

}  // namespace liekit::spline

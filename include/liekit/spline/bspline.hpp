// Cumulative B-splines on Lie groups (reference notes chapter 19; Kim, Kim and Shin, "A general
// construction scheme for unit quaternion curves with simple high order derivatives",
// SIGGRAPH 1995; Sommer et al., "Efficient derivative computation for cumulative B-splines on Lie
// groups", CVPR 2020).
//
// Degree K (K = 3: cubic), n control points x_0 .. x_{n-1} and the knots tau_0 .. tau_{n+K}; on
// the segment [tau_i, tau_{i+1}) (K <= i < n) the spline reads the K + 1 control points
// x_{i-K} .. x_i:
//
//     x(t) = x_{i-K} prod_{j=1..K} exp(b_j(t) v_j),   v_j = log(x_{i-K+j-1}^-1 x_{i-K+j})   (19.20)
//
// with b_j the cumulative basis functions, sum of the classical B_{l,K} for l >= i-K+j (19.21).
// On Rn this is exactly the classical B-spline sum_i x_i B_{i,K}(t).  The basis polynomials of a
// segment, in u = (t - tau_i) / (tau_{i+1} - tau_i), come from the Cox-de Boor recursion written
// on their coefficients (19.32)-(19.35): a (K+1) x (K+1) matrix per segment, the same constant
// matrix for uniform knots (19.37), computed at compile time.
//
// Derivatives are in the body frame (right, d^r, (19.26)): vel = x^-1 dx/dt as a tangent; the
// world-frame velocity is x.Ad() * vel (19.27).  acc and jerk are d/dt of vel and of acc (19.29 and
// its derivative).  Jacobians with respect to the K + 1 active control points are right
// Jacobians: d/d(delta) of f(.., x_m exp(delta), ..) (-) f at delta = 0, for f = x(t) (read on the
// right), vel, acc and jerk; one backward pass over the exp, Ad and dr_exp of each factor,
// computed once in the forward pass, gives all of them (see jacobians()).  The Jacobians read
// dr_expinv(v_j), from the log's own trigonometry, and Ad_{exp(-v_j)} = Ad_{x_j^-1 x_{j-1}} (the
// product dl_expinv(v_j) = dr_expinv(v_j) Ad_{exp(-v_j)}, without a second trigonometry): on a
// spline object once per control point, in eval_segment once per evaluation.
//
// Over ceres::Jet (a spline residual under ceres::AutoDiffCostFunction): x(t), vel and acc are
// evaluated on the Jets' values with the analytic Jacobians above, and the derivative parts
// follow by the chain rule, x(t) exp(sum_a J_a eps_a) with eps_a the tangent part of control
// point a; the recursion itself is not differentiated (evaluate_dual; test_spline_jet checks it
// against central differences and against AutoDiffCostFunction).  Jacobians or jerk asked for
// over Jets take the generic, operation-by-operation path.
//
// Outside [t_min(), t_max()] t is clamped to the interval: the value and derivatives are those at
// the nearer end.  A NaN t gives a NaN element (and NaN derivatives).  Nothing here allocates
// after construction; the v_j of all control points are computed once at construction.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "../lie_group_base.hpp"

namespace liekit::spline {

namespace detail {

// The cumulative basis of one segment as polynomial coefficients: b_a(u) = sum_l M[l][a] u^l,
// a = 0..K (b_0 = 1).  tau are the 2K + 2 knots around the segment [tau[K], tau[K+1]].  Cox-de
// Boor: B_{a,d} = w_{a,d} B_{a,d-1} + (1 - w_{a+1,d}) B_{a+1,d-1}, w_{a,d} = (t - tau_a) /
// (tau_{a+d} - tau_a) = beta + gamma u (0 for repeated knots).
template <int K>
using Matrix = std::array<std::array<double, K + 1>, K + 1>;  // [power l][function a]

template <int K>
constexpr Matrix<K> cumulative_basis(const std::array<double, 2 * K + 2>& tau) {
  const double h = tau[K + 1] - tau[K];
  // c[a][l]: coefficient of u^l of the degree-d function a (support [tau_a, tau_{a+d+1}]).
  std::array<std::array<double, K + 1>, K + 2> c{};
  c[K][0] = 1.0;  // degree 0: the indicator of the segment
  for (int d = 1; d <= K; ++d) {
    std::array<std::array<double, K + 1>, K + 2> next{};
    for (int a = K - d; a <= K; ++a) {
      const double den0 = tau[a + d] - tau[a], den1 = tau[a + d + 1] - tau[a + 1];
      const double beta0 = den0 > 0 ? (tau[K] - tau[a]) / den0 : 0.0;
      const double gamma0 = den0 > 0 ? h / den0 : 0.0;
      const double beta1 = den1 > 0 ? (tau[K] - tau[a + 1]) / den1 : 0.0;
      const double gamma1 = den1 > 0 ? h / den1 : 0.0;
      for (int l = 0; l <= d; ++l) {
        const double lo = c[a][l], hi = c[a + 1][l];
        const double lo_shift = l > 0 ? c[a][l - 1] : 0.0, hi_shift = l > 0 ? c[a + 1][l - 1] : 0.0;
        next[a][l] = beta0 * lo + gamma0 * lo_shift + (1.0 - beta1) * hi - gamma1 * hi_shift;
      }
    }
    c = next;
  }
  Matrix<K> m{};
  for (int l = 0; l <= K; ++l) {
    double sum = 0.0;
    for (int a = K; a >= 0; --a) {  // cumulative: b_a = sum over a' >= a (19.22)
      sum += c[a][l];
      m[l][a] = sum;
    }
  }
  return m;
}

template <int K>
constexpr std::array<double, 2 * K + 2> integer_knots() {
  std::array<double, 2 * K + 2> tau{};
  for (int j = 0; j < 2 * K + 2; ++j) tau[j] = j;
  return tau;
}

// Values and the first three u-derivatives of the cumulative basis at u (row d: d-th
// derivative); rows from `rows` on are left 0.
template <int K>
std::array<std::array<double, K + 1>, 4> evaluate_basis(const Matrix<K>& m, double u,
                                                        int rows = 4) {
  std::array<std::array<double, K + 1>, 4> b{};
  std::array<double, K + 1> up{};  // u^l
  up[0] = 1.0;
  for (int l = 1; l <= K; ++l) up[l] = up[l - 1] * u;
  std::array<std::array<double, K + 1>, 4> pw{};  // d^d/du^d of u^l = l (l-1) .. (l-d+1) u^(l-d)
  for (int l = 0; l <= K; ++l) {
    double f = 1.0;
    for (int d = 0; d < rows && d <= l; ++d) {
      pw[d][l] = f * up[l - d];
      f *= l - d;
    }
  }
  for (int d = 0; d < rows; ++d) {
    for (int a = 0; a <= K; ++a) {
      double s = 0.0;
      for (int l = 0; l <= K; ++l) s += pw[d][l] * m[l][a];
      b[d][a] = s;
    }
  }
  return b;
}

// The arithmetic of the Jacobian chains: dense Dof x Dof matrices, or the kernel's structured
// JacobianAlgebra where it has one (SE3: detail/upper_block.hpp).
template <class G>
struct Algebra {
  using Jacobian = typename G::Jacobian;
  using Mat = Jacobian;
  static Mat Zero() { return Mat::Zero(); }
  static const Mat& from(const Jacobian& J) { return J; }
  static const Jacobian& dense(const Mat& M) { return M; }
  static void add_identity(Mat& M, double d) { M.diagonal().array() += typename G::Scalar(d); }
  // out = a b, out += a b, out -= a b, with no temporary (out is neither a nor b)
  static void mul(Mat& out, const Mat& a, const Mat& b) { out.noalias() = a * b; }
  static void add_mul(Mat& out, const Mat& a, const Mat& b) { out.noalias() += a * b; }
  static void sub_mul(Mat& out, const Mat& a, const Mat& b) { out.noalias() -= a * b; }
};
template <class G>
requires requires {
  typename G::Kernel::JacobianAlgebra;
}
struct Algebra<G> {
  using Jacobian = typename G::Jacobian;
  using Mat = typename G::Kernel::JacobianAlgebra;
  static Mat Zero() { return Mat::Zero(); }
  static Mat from(const Jacobian& J) { return Mat::from_dense(J); }
  static Jacobian dense(const Mat& M) { return M.dense(); }
  static void add_identity(Mat& M, double d) { M.add_identity(typename G::Scalar(d)); }
  static void mul(Mat& out, const Mat& a, const Mat& b) { out = a * b; }
  static void add_mul(Mat& out, const Mat& a, const Mat& b) { out += a * b; }
  static void sub_mul(Mat& out, const Mat& a, const Mat& b) { out = out - a * b; }
};

}  // namespace detail

template <int K, LieGroupType G_>
class BSpline {
  static_assert(K >= 1, "the degree K must be at least 1");

 public:
  using G = typename G_::Group;
  using Scalar = typename G::Scalar;
  using Tangent = typename G::Tangent;
  using Jacobian = typename G::Jacobian;
  static constexpr int Degree = K;

  // Right Jacobians of x(t), vel, acc and jerk with respect to the control points first .. first
  // + K.
  struct Jacobians {
    int first = 0;
    std::array<Jacobian, K + 1> value, vel, acc, jerk;
  };

  // Uniform knots tau_j = t0 + (j - K) dt, j = 0..n+K: valid on [t0, t0 + (n - K) dt].
  BSpline(double t0, double dt, std::vector<G> ctrl) : ctrl_(std::move(ctrl)), uniform_(true) {
    check(ctrl_.size() > static_cast<std::size_t>(K),
          "needs at least K + 1 control points, got " + std::to_string(ctrl_.size()));
    check(std::isfinite(t0) && std::isfinite(dt) && dt > 0, "needs finite t0 and dt > 0");
    const int n = num_control_points();
    knots_.resize(static_cast<std::size_t>(n + K + 1));
    for (int j = 0; j <= n + K; ++j) knots_[static_cast<std::size_t>(j)] = t0 + (j - K) * dt;
    finish_construction();
  }

  // Non-uniform knots, non-decreasing and finite, either
  //  - the full vector tau_0 .. tau_{n+K} (n + K + 1 knots): valid on [tau_K, tau_n]; or
  //  - the n - K + 1 knots of the valid interval only: the ends are then repeated K times (a
  //    clamped spline through x_0 and x_{n-1}; the boundary knots of (19.36)).
  BSpline(std::vector<double> knots, std::vector<G> ctrl)
      : ctrl_(std::move(ctrl)), knots_(std::move(knots)), uniform_(false) {
    check(ctrl_.size() > static_cast<std::size_t>(K),
          "needs at least K + 1 control points, got " + std::to_string(ctrl_.size()));
    const std::size_t n = ctrl_.size();
    for (std::size_t j = 0; j < knots_.size(); ++j) {
      check(std::isfinite(knots_[j]), "knot " + std::to_string(j) + " is not finite");
      check(j == 0 || knots_[j - 1] <= knots_[j],
            "knots must be non-decreasing (knot " + std::to_string(j) + ")");
    }
    if (knots_.size() == n - K + 1) {
      std::vector<double> full(static_cast<std::size_t>(K), knots_.front());
      full.insert(full.end(), knots_.begin(), knots_.end());
      full.insert(full.end(), static_cast<std::size_t>(K), knots_.back());
      knots_ = std::move(full);
    }
    check(knots_.size() == n + K + 1,
          "needs n + K + 1 knots (or n - K + 1), got " + std::to_string(knots_.size()));
    finish_construction();
  }

  int num_control_points() const { return static_cast<int>(ctrl_.size()); }
  const std::vector<G>& control_points() const { return ctrl_; }
  const std::vector<double>& knots() const { return knots_; }
  double t_min() const { return knots_[K]; }
  double t_max() const { return knots_[ctrl_.size()]; }

  // Replaces control point i (and the two v_j that read it).
  void set_control_point(int i, const G& x) {
    if (i < 0 || i >= num_control_points()) {
      throw std::out_of_range("spline::BSpline::set_control_point: control point " +
                              std::to_string(i) + " is outside 0.." +
                              std::to_string(num_control_points() - 1));
    }
    ctrl_[static_cast<std::size_t>(i)] = x;
    for (int j = std::max(i, 1); j <= std::min(i + 1, num_control_points() - 1); ++j) set_delta(j);
  }

  G operator()(double t) const { return eval(t); }

  // One segment of a uniform spline from its K + 1 control points x[0..K], at u in [0, 1] of a
  // segment of length dt, without a spline object: the v_j are computed here (K logs).  J.first
  // is 0.  What a fitting residual over K + 1 variables evaluates.
  static G eval_segment(const std::array<G, K + 1>& x, double u, double dt, Tangent* vel = nullptr,
                        Tangent* acc = nullptr, Jacobians* J = nullptr) {
    if constexpr (kDualScalar) {
      if (!J) return evaluate_dual(x.data(), kUniform, u, dt, vel, acc);
    }
    std::array<Tangent, K + 1> v;
    std::array<DexpInv, K + 1> dinv;
    DexpInv* const d = J ? dinv.data() : nullptr;  // read only for the Jacobians
    deltas(x.data(), v.data(), d);
    return evaluate_core(x[0], v.data(), d, kUniform, u, dt, vel, acc, nullptr, J);
  }

  // The cumulative product x0 exp(b_1 v_1) .. exp(b_K v_K) of one segment and its body-frame
  // derivatives, for any cumulative basis given by its polynomial coefficients (a B-spline
  // segment's, or BezierSpline's Bernstein basis), at u in [0, 1] of a segment of length h.
  // v[1..K] are read (v[0] is not).
  static G evaluate_product(const G& x0, const Tangent* v, const detail::Matrix<K>& basis, double u,
                            double h, Tangent* vel = nullptr, Tangent* acc = nullptr,
                            Tangent* jerk = nullptr) {
    return evaluate_core(x0, v, nullptr, basis, u, h, vel, acc, jerk, nullptr);
  }

  // x(t); vel, acc and jerk (body frame), when asked for, from the same pass.
  G eval(double t, Tangent* vel = nullptr, Tangent* acc = nullptr, Tangent* jerk = nullptr) const {
    return evaluate(t, vel, acc, jerk, nullptr);
  }

  // x(t) and the Jacobians of x(t) (and of vel and acc when those are asked for) with respect to
  // the active control points J.first .. J.first + K.
  G eval(double t, Tangent* vel, Tangent* acc, Jacobians& J) const {
    return evaluate(t, vel, acc, nullptr, &J);
  }

  // The same with jerk: the Jacobians of x(t), vel, acc and jerk (vel and acc may be null).
  G eval(double t, Tangent* vel, Tangent* acc, Tangent* jerk, Jacobians& J) const {
    return evaluate(t, vel, acc, jerk, &J);
  }

 private:
  using Alg = detail::Algebra<G>;
  using Mat = typename Alg::Mat;       // a Jacobian in the form the chains multiply fastest
  using DexpInv = std::array<Mat, 2>;  // {dr_expinv(v_j), Ad_{exp(-v_j)}}

  static void check(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("spline::BSpline: " + what);
  }

  void finish_construction() {
    const int n = num_control_points();
    check(t_max() > t_min(), "the valid interval [tau_K, tau_n] is empty");
    deltas_.resize(static_cast<std::size_t>(n));
    dexpinv_.resize(static_cast<std::size_t>(n));
    deltas_[0].setZero();
    dexpinv_[0] = {Alg::from(Jacobian::Identity()), Alg::from(Jacobian::Identity())};  // unused
    for (int j = 1; j < n; ++j) set_delta(j);
    if (!uniform_) {
      basis_.resize(static_cast<std::size_t>(n - K));
      for (int i = K; i < n; ++i) {
        std::array<double, 2 * K + 2> tau{};
        for (int a = 0; a < 2 * K + 2; ++a) tau[a] = knots_[static_cast<std::size_t>(i - K + a)];
        basis_[static_cast<std::size_t>(i - K)] =
            knots_[i + 1] > knots_[i] ? detail::cumulative_basis<K>(tau)
                                      : detail::Matrix<K>{};  // empty segment: never used
      }
    }
  }

  // v_j = log(d), d = x_{j-1}^-1 x_j; with dinv, its dr_expinv (the log's own Jacobian) and
  // Ad_{d^-1}.
  static void delta(const G& x0, const G& x1, Tangent& v, DexpInv* dinv) {
    const G d = x0.inverse() * x1;
    if (!dinv) {
      v = d.log();
      return;
    }
    Jacobian hi;
    v = d.log(&hi);
    *dinv = {Alg::from(hi), Alg::from(d.inverse().Ad())};
  }
  // v[1..K] of the K + 1 control points x[0..K] (v[0] = 0), and their dinv when asked for.
  static void deltas(const G* x, Tangent* v, DexpInv* dinv) {
    v[0].setZero();
    for (int j = 1; j <= K; ++j) delta(x[j - 1], x[j], v[j], dinv ? &dinv[j] : nullptr);
  }
  void set_delta(int j) {
    const auto k = static_cast<std::size_t>(j);
    delta(ctrl_[k - 1], ctrl_[k], deltas_[k], &dexpinv_[k]);
  }

  // The segment index i (K <= i < n) holding t (clamped), and u in [0, 1].
  int segment(double& t, double& u, double& h) const {
    const int n = num_control_points();
    t = std::clamp(t, t_min(), t_max());
    int i;
    if (uniform_) {
      h = knots_[1] - knots_[0];
      const double s = std::floor((t - t_min()) / h);
      i = K + static_cast<int>(std::clamp(s, 0.0, static_cast<double>(n - K - 1)));
      // floor() may land one segment off at a knot: [tau_i, tau_{i+1}) as the knots are stored
      if (i + 1 < n && t >= knots_[static_cast<std::size_t>(i + 1)]) {
        ++i;
      } else if (i > K && t < knots_[static_cast<std::size_t>(i)]) {
        --i;
      }
    } else {
      // the last i with tau_i <= t, among the non-empty segments of [tau_K, tau_n)
      const auto first = knots_.begin() + K, last = knots_.begin() + n;
      i = static_cast<int>(std::upper_bound(first, last, t) - knots_.begin()) - 1;
      i = std::clamp(i, K, n - 1);
      while (i > K &&
             !(knots_[static_cast<std::size_t>(i + 1)] > knots_[static_cast<std::size_t>(i)]))
        --i;
      h = knots_[static_cast<std::size_t>(i + 1)] - knots_[static_cast<std::size_t>(i)];
    }
    u = (t - knots_[static_cast<std::size_t>(i)]) / h;
    return i;
  }

  static constexpr detail::Matrix<K> kUniform =
      detail::cumulative_basis<K>(detail::integer_knots<K>());

  G evaluate(double t, Tangent* vel, Tangent* acc, Tangent* jerk, Jacobians* J) const {
    if (std::isnan(t)) return nan_result(vel, acc, jerk, J);
    double u, h;
    const int i = segment(t, u, h);
    const auto& m = uniform_ ? kUniform : basis_[static_cast<std::size_t>(i - K)];
    const int first = i - K;
    const auto f = static_cast<std::size_t>(first);
    if constexpr (kDualScalar) {
      if (!J && !jerk) return evaluate_dual(&ctrl_[f], m, u, h, vel, acc);
    }
    const G x = evaluate_core(ctrl_[f], &deltas_[f], &dexpinv_[f], m, u, h, vel, acc, jerk, J);
    if (J) J->first = first;
    return x;
  }

  // One segment from its first control point and v[1..K] (v[0] unused), with dr_expinv(v_j) and
  // Ad_{exp(-v_j)} of each (read only for Jacobians).  A forward pass builds x, vel, acc, jerk by
  // (19.26), (19.29) and keeps each factor's exp, Ad and the derivatives of its step; the
  // Jacobians then come from one backward pass (see jacobians()).
  static G evaluate_core(const G& x0, const Tangent* v, const DexpInv* dinv,
                         const detail::Matrix<K>& m, double u, double h, Tangent* vel, Tangent* acc,
                         Tangent* jerk, Jacobians* J) {
    // Jacobians of vel (acc, jerk) only when vel (acc, jerk) is asked for.
    const int jac_level = J == nullptr ? -1 : jerk ? 3 : acc ? 2 : vel ? 1 : 0;
    const bool want_vel = vel || acc || jerk || jac_level >= 1, want_acc = acc || jerk;
    // the basis derivatives read: b' for vel, b'' for acc and the vel Jacobians, b''' for jerk
    const int rows = jerk ? 4 : (want_acc || jac_level >= 1) ? 3 : want_vel ? 2 : 1;
    const auto b = detail::evaluate_basis<K>(m, u, rows);
    const double s1 = 1.0 / h, s2 = s1 * s1, s3 = s2 * s1;  // d/dt = (1/h) d/du
    Steps steps;
    if constexpr (K == 1) {  // GCC 12 -Wmaybe-uninitialized false positive at K = 1
      steps.dexp.fill(Alg::Zero());
      steps.dw.fill(Alg::Zero());
      steps.dq.fill(Alg::Zero());
      steps.dr.fill(Alg::Zero());
      steps.adj.fill(Alg::Zero());
    }
    G x = x0;
    Tangent w = Tangent::Zero(), q = Tangent::Zero(), r = Tangent::Zero();
    for (int j = 1; j <= K; ++j) {
      const Tangent& vj = v[j];
      const double bj = b[0][j], d1 = b[1][j] * s1, d2 = b[2][j] * s2, d3 = b[3][j] * s3;
      Jacobian dexp;  // dr_exp(b_j v_j)
      const G A = G::exp(bj * vj, J ? &dexp : nullptr);
      x = x * A;
      if (J) {
        steps.factor[j] = A;
        steps.dexp[j] = Alg::from(dexp) * bj;
        steps.d1[j] = d1;
        steps.d2[j] = d2;
      }
      if (!want_vel) continue;
      const Mat adj = Alg::from(A.inverse().Ad());  // Ad_{exp(-b_j v_j)}
      // d/dv of Ad_{exp(-b v)} y is b ad_{Ad_{exp(-b v)} y} dr_exp(b v)
      if (jac_level >= 1) steps.dw[j] = Alg::from(G::ad(adj * w)) * steps.dexp[j];
      if (jac_level >= 2) steps.dq[j] = Alg::from(G::ad(adj * q)) * steps.dexp[j];
      if (jac_level >= 3) steps.dr[j] = Alg::from(G::ad(adj * r)) * steps.dexp[j];
      w = adj * w + d1 * vj;  // (19.26)
      Tangent wv = Tangent::Zero();
      if (want_acc || jac_level >= 1) {
        wv = G::bracket(w, vj);
        q = d1 * wv + adj * q + d2 * vj;  // (19.29)
      }
      if (jerk) {  // d/dt of (19.29)
        r = adj * r + d3 * vj + d2 * wv + 2.0 * d1 * G::bracket(q, vj) -
            d1 * d1 * G::bracket(wv, vj);
      }
      if (jac_level >= 1) Alg::add_identity(steps.dw[j], d1);  // dw_j/dv_j
      if (jac_level >= 2) {
        steps.adj[j] = adj;
        steps.dq[j] += Alg::from(G::ad(w)) * d1;  // dq_j/dv_j at fixed w_j: d[w, v]/dv = ad_w
        Alg::add_identity(steps.dq[j], d2);
      }
      if (jac_level >= 3) {
        // dr_j/dv_j at fixed w_j, q_j: d[[w, v], v]/dv = ad_{[w, v]} - ad_v ad_w
        const Mat ad_w = Alg::from(G::ad(w)), ad_v = Alg::from(G::ad(vj));
        steps.dr[j] += ad_w * d2 + Alg::from(G::ad(q)) * (2.0 * d1) -
                       (Alg::from(G::ad(wv)) - ad_v * ad_w) * (d1 * d1);
        Alg::add_identity(steps.dr[j], d3);
      }
    }
    if (J) jacobians(*J, v, dinv, steps, jac_level);
    if (vel) *vel = w;
    if (acc) *acc = q;
    if (jerk) *jerk = r;
    return x;
  }

  // ceres::Jet scalars (recognized by their members a and v; the core never includes Ceres).
  // The segment is evaluated on the values, with the analytic Jacobians, and the Jets'
  // derivative parts follow by the chain rule: control point a is its value exp(eps_a), eps_a
  // (Dof x N) read from its coefficients' parts through the ambient minus Jacobian, and
  //   x(t) = x exp(sum_a J_a eps_a),   vel + sum_a J^vel_a eps_a,   acc + sum_a J^acc_a eps_a.
  // That costs the analytic evaluation and a few products with N columns (coefficient-wise:
  // Eigen's blocked GEMM, which it picks from these sizes, is slower for them), instead of
  // differentiating every operation of the recursion (docs/spline.md).  Parts off the group, as
  // when Ceres differentiates raw coefficients, are projected onto it: no change once the
  // manifold's PlusJacobian multiplies them.
  static constexpr bool kDualScalar =
      !std::is_same_v<liekit::detail::real_scalar_t<Scalar>, Scalar>;

  template <int, LieGroupType>
  friend class BSpline;

  static G evaluate_dual(const G* x, const detail::Matrix<K>& m, double u, double h, Tangent* vel,
                         Tangent* acc) {
    using Real = liekit::detail::real_scalar_t<Scalar>;
    using GR = Rebind<G, Real>;
    using TR = typename GR::Tangent;
    constexpr int N = decltype(Scalar::v)::RowsAtCompileTime;
    // Row-major: a row is one Jet's derivative vector.
    using Part = Eigen::Matrix<Real, G::Dof, N, Eigen::RowMajor>;
    using AmbientPart = Eigen::Matrix<Real, G::RepSize, N, Eigen::RowMajor>;
    std::array<GR, K + 1> xr;
    std::array<Part, K + 1> eps;
    for (int a = 0; a <= K; ++a) {
      typename GR::Coeffs c;
      AmbientPart D;
      for (int i = 0; i < G::RepSize; ++i) {
        c(i) = x[a].coeffs()(i).a;
        D.row(i) = x[a].coeffs()(i).v.transpose();
      }
      xr[a] = GR::from_coeffs_unchecked(c);
      eps[a].noalias() = xr[a].ambient_minus_jacobian().lazyProduct(D);
    }
    using OnValues = BSpline<K, GR>;
    std::array<TR, K + 1> v;
    std::array<typename OnValues::DexpInv, K + 1> dinv;
    OnValues::deltas(xr.data(), v.data(), dinv.data());
    typename OnValues::Jacobians J;
    TR vr, ar;
    const GR y = OnValues::evaluate_core(xr[0], v.data(), dinv.data(), m, u, h, vel ? &vr : nullptr,
                                         acc ? &ar : nullptr, nullptr, &J);
    Part dy = Part::Zero(), dv = Part::Zero(), da = Part::Zero();
    for (int a = 0; a <= K; ++a) {
      dy.noalias() += J.value[a].lazyProduct(eps[a]);
      if (vel) dv.noalias() += J.vel[a].lazyProduct(eps[a]);
      if (acc) da.noalias() += J.acc[a].lazyProduct(eps[a]);
    }
    if (vel) *vel = dual(vr, dv);
    if (acc) *acc = dual(ar, da);
    const AmbientPart dc = y.ambient_plus_jacobian().lazyProduct(dy);
    return G::from_coeffs_unchecked(dual(y.coeffs(), dc));
  }

  // The Jet vector with values value(i) and derivative parts d.row(i).
  template <class V, class D>
  static Eigen::Matrix<Scalar, V::RowsAtCompileTime, 1> dual(const V& value, const D& d) {
    Eigen::Matrix<Scalar, V::RowsAtCompileTime, 1> out;
    for (int i = 0; i < value.size(); ++i) {
      out(i).a = value(i);
      out(i).v = d.row(i).transpose();
    }
    return out;
  }

  // What the backward pass needs of factor j = 1..K (index 0 unused).
  struct Steps {
    std::array<G, K + 1> factor;  // A_j = exp(b_j v_j)
    std::array<Mat, K + 1> dexp;  // b_j dr_exp(b_j v_j) = dx_j/dv_j
    // dw_j/dv_j, dq_j/dv_j (w_j fixed), dr_j/dv_j (w_j, q_j fixed), Ad_{A_j^-1}
    std::array<Mat, K + 1> dw, dq, dr, adj;
    std::array<double, K + 1> d1{}, d2{};  // b'_j / h, b''_j / h^2
  };

  // Reverse mode.  With R_j = A_{j+1} .. A_K, P_j = Ad_{R_j^-1} = dx/dx_j = dvel/dw_j = dacc/dq_j,
  // and H_j = dacc/dw_j = P_j dq_j/dw_j + H_{j+1} Ad_{A_{j+1}^-1}, where dq_j/dw_j = -b'_j ad_{v_j}
  // (the bracket of (19.29)):
  //   dx/dv_j = P_j dexp_j,  dvel/dv_j = P_j dw_j,  dacc/dv_j = P_j dq_j + H_j dw_j;
  // v_j = log(x_{j-1}^-1 x_j) reads control points j (dr_expinv(v_j)) and j - 1 (-dl_expinv(v_j)
  // = -dr_expinv(v_j) Ad_{exp(-v_j)}), and x_0 moves x by Ad_{R_0^-1}.  About 5K matrix products
  // for x, vel and acc, against the K(K + 3)/2 per output of forward propagation.
  //
  // Jerk, r_j = Ad_{A_j^-1} r_{j-1} + d3 v_j + d2 [w_j, v_j] + 2 d1 [q_j, v_j] - d1^2 [[w_j, v_j],
  // v_j] (d1, d2, d3 the first three derivatives of b_j in t), by the same pass with w_j and q_j
  // as intermediates: P_j = djerk/dr_j, and with ad = ad_{v_j}
  //   Q_j = djerk/dq_j = Q_{j+1} Ad_{A_{j+1}^-1} - 2 d1 P_j ad,
  //   W_j = djerk/dw_j = W_{j+1} Ad_{A_{j+1}^-1} - d1 Q_j ad - P_j (d2 ad + d1^2 ad ad),
  //   djerk/dv_j = P_j dr_j + Q_j dq_j + W_j dw_j.
  static void jacobians(Jacobians& J, const Tangent* v, const DexpInv* dinv, const Steps& s,
                        int level) {
    J.first = 0;
    // Dense Jacobians are built in J itself; the structured ones (SE3) in their own form first.
    using Blocks = std::array<Mat, K + 1>;
    [[maybe_unused]] Blocks own_value, own_vel, own_acc, own_jerk;
    const auto out = [](auto& dense, Blocks& own) -> Blocks& {
      if constexpr (std::is_same_v<std::remove_reference_t<decltype(dense)>, Blocks>) {
        return dense;
      } else {
        return own;
      }
    };
    Blocks &value = out(J.value, own_value), &vel = out(J.vel, own_vel);
    Blocks &acc = out(J.acc, own_acc), &jerk = out(J.jerk, own_jerk);
    // Step j adds d/dv_j dr_expinv(v_j) to block j and its -(...) Ad_{exp(-v_j)} to block j - 1
    // (which step j - 1 then adds to).
    const auto spread = [&](Blocks& blocks, int j, const Mat& d_dv) {
      Mat part;
      Alg::mul(part, d_dv, dinv[j][0]);
      if (j == K) {
        blocks[j] = part;
      } else {
        blocks[j] += part;
      }
      blocks[j - 1] = Alg::Zero();
      Alg::sub_mul(blocks[j - 1], part, dinv[j][1]);
    };
    Mat H_carry = Alg::Zero();                         // H_{j+1} Ad_{A_{j+1}^-1}
    Mat Q_carry = Alg::Zero(), W_carry = Alg::Zero();  // Q_{j+1}, W_{j+1} times Ad_{A_{j+1}^-1}
    G R = G::Identity();
    Mat d_dv;
    for (int j = K; j >= 1; --j) {
      const Mat P = Alg::from(R.inverse().Ad());
      Alg::mul(d_dv, P, s.dexp[j]);
      spread(value, j, d_dv);
      if (level >= 1) {
        Alg::mul(d_dv, P, s.dw[j]);
        spread(vel, j, d_dv);
      }
      if (level >= 2) {
        const Mat ad = Alg::from(G::ad(v[j]));
        const Mat H = H_carry - P * ad * s.d1[j];
        Alg::mul(d_dv, P, s.dq[j]);
        Alg::add_mul(d_dv, H, s.dw[j]);
        spread(acc, j, d_dv);
        Alg::mul(H_carry, H, s.adj[j]);
        if (level >= 3) {
          const double d1 = s.d1[j], d2 = s.d2[j];
          const Mat Pad = P * ad;
          const Mat Q = Q_carry - Pad * (2.0 * d1);
          const Mat W = W_carry - Q * ad * d1 - Pad * d2 - Pad * ad * (d1 * d1);
          Alg::mul(d_dv, P, s.dr[j]);
          Alg::add_mul(d_dv, Q, s.dq[j]);
          Alg::add_mul(d_dv, W, s.dw[j]);
          spread(jerk, j, d_dv);
          Alg::mul(Q_carry, Q, s.adj[j]);
          Alg::mul(W_carry, W, s.adj[j]);
        }
      }
      R = s.factor[j] * R;
    }
    value[0] += Alg::from(R.inverse().Ad());  // x_0 moves x by Ad_{R_0^-1}
    if constexpr (!std::is_same_v<Mat, Jacobian>) {
      for (int m = 0; m <= K; ++m) {
        J.value[m] = Alg::dense(value[m]);
        if (level >= 1) J.vel[m] = Alg::dense(vel[m]);
        if (level >= 2) J.acc[m] = Alg::dense(acc[m]);
        if (level >= 3) J.jerk[m] = Alg::dense(jerk[m]);
      }
    }
  }

  static G nan_result(Tangent* vel, Tangent* acc, Tangent* jerk, Jacobians* J) {
    const Scalar nan(std::numeric_limits<double>::quiet_NaN());
    if (vel) vel->setConstant(nan);
    if (acc) acc->setConstant(nan);
    if (jerk) jerk->setConstant(nan);
    if (J) {
      J->first = 0;
      for (int a = 0; a <= K; ++a) {
        J->value[a].setConstant(nan);
        J->vel[a].setConstant(nan);
        J->acc[a].setConstant(nan);
        J->jerk[a].setConstant(nan);
      }
    }
    typename G::Coeffs c;
    c.setConstant(nan);
    return G::from_coeffs_unchecked(c);
  }

  std::vector<G> ctrl_;
  std::vector<double> knots_;
  bool uniform_;
  std::vector<Tangent> deltas_;   // deltas_[j] = v_j = log(x_{j-1}^-1 x_j), deltas_[0] unused
  std::vector<DexpInv> dexpinv_;  // dexpinv_[j] = {dr_expinv(v_j), Ad_{exp(-v_j)}}
  std::vector<detail::Matrix<K>> basis_;  // non-uniform: per segment i - K
};

}  // namespace liekit::spline

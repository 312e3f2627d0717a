// Integrators for ordinary differential equations on Lie groups (reference notes chapter 6).
//
//   d^r x/dt = f(t, x),  x(t0) = x0,   i.e.  dX/dt = X hat(f(t, X))              (6.1), (6.3)
//
// f is the body-frame (right) velocity.  Every method advances the state by x (+) a = x exp(a),
// so the state never leaves the group.  f is any callable f(t, x) -> G::Tangent; a generic lambda
// runs unchanged on G<double>, G<float> and G<ceres::Jet>, because t and h have the group's
// scalar type throughout.
//
//   method    order  f per step  exp per step  scheme
//   Euler       1        1           1         x exp(h f(t, x))                    (Lie-Euler)
//   Heun        2        2           2         RKMK over the trapezoid tableau
//   RKMK2       2        2           2         RKMK over the explicit midpoint tableau
//   RKMK4       4        4           4         RKMK over the classical RK4 tableau
//   CG3         3        3           6         Crouch-Grossman: products of exponentials
//   CF4         4        4           5         commutator-free: exp of stage combinations
//   Magnus4     4     2 of a(t)      1         d^r x/dt = a(t) only (notes 6.4)
//   DP5(4)      5     6 (FSAL)       6         adaptive RKMK, error control, dense output
//
// RKMK (Munthe-Kaas, "High order Runge-Kutta methods on manifolds", Appl. Numer. Math. 29,
// 1999; Iserles, Munthe-Kaas, Norsett, Zanna, "Lie-group methods", Acta Numerica 2000): a
// classical explicit Runge-Kutta method applied, step by step, to the ODE of the increment theta
// in x(t) = x_n exp(theta(t)), theta' = dr_expinv(theta) f(t, x_n exp(theta)), theta(t_n) = 0
// (notes (6.8)):
//   theta_i = h sum_j a_ij k_j,   k_i = dr_expinv(theta_i) f(t + c_i h, x_n (+) theta_i),
//   x_{n+1} = x_n (+) h sum_i b_i k_i.
// By (5.33) with B_0 = 1, B_1 = -1/2, B_2 = 1/6, B_3 = 0:
//   dr_expinv(theta) v = v + [theta, v]/2 + [theta, [theta, v]]/12 + O(|theta|^4 |v|).
// Since theta_i = O(h) and [theta_i, f_i] = O(h^2), a method of order p only needs the terms up to
// ad^(p-2) (Munthe-Kaas 1999, section 4; Hairer, Lubich, Wanner, Geometric Numerical
// Integration, IV.8.2): none for order <= 2, the two commutators above for orders 3 to 5.  This
// truncated series is what is evaluated: it needs only the bracket, has no Taylor branch and
// costs two brackets instead of a second sin/cos per stage.
//
// CG3: Crouch and Grossman, "Numerical integration of ordinary differential equations on
// manifolds", J. Nonlinear Sci. 3, 1993; coefficients as in Owren and Marthinsen, "Runge-Kutta
// methods adapted to manifolds and based on rigid frames", BIT 39, 1999.  CF4: Celledoni,
// Marthinsen, Owren, "Commutator-free Lie group methods", Future Gener. Comput. Syst. 19, 2003.
// Both papers write the left form y' = F(y) y, y_{n+1} = exp(..) exp(..) y_n.  With z = x^-1 our
// right form becomes z' = -f(z^-1) z, so every product of exponentials is taken in the reverse
// order: x_{n+1} = x_n exp(first) exp(second) ...
//
// Magnus4 (Iserles and Norsett 1999; Blanes, Casas, Oteo, Ros, "The Magnus expansion and some
// of its applications", Phys. Rep. 470, 2009, eq. (253)): two Gauss-Legendre points
// t + (1/2 -+ sqrt(3)/6) h and, for the right form x' = x a^,
//   x_{n+1} = x_n exp(h/2 (a1 + a2) + sqrt(3)/12 h^2 [a1, a2]).
// The sign: x = x_n exp(Omega) gives Omega' = dr_expinv(Omega) a = a + [Omega, a]/2 + ..., so
// Omega_2 = 1/2 int_0^h [Omega_1(s), a(s)] ds, the opposite of the left form (6.27)/(6.32) and of
// the usual h^2 sqrt(3)/12 [a2, a1] of the left-form literature (checked by the measured order in
// tests/test_ode.cpp: the other sign gives order 2).
//
// DP5(4): Dormand and Prince, "A family of embedded Runge-Kutta formulae", J. Comput. Appl.
// Math. 6, 1980; dense output of Hairer, Norsett, Wanner, Solving ODEs I, II.6 (DOPRI5).
//
// Sensitivity (notes 6.2): S(t) = d^r x(t)/d x0 obeys S' = (-ad_{f(t,x)} + d^r f_x) S, S(t0) = I
// (6.17).  It is integrated alongside the state as the Rn part of the product
// Bundle<G, R^(Dof*Dof)>, by the same method over the same steps.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <numbers>
#include <type_traits>
#include <utility>

#include "bundle.hpp"
#include "detail/checks.hpp"
#include "lie_group_base.hpp"
#include "numerical_diff.hpp"
#include "rn.hpp"

namespace liekit::ode {

// ---- methods -----------------------------------------------------------------------------
// An explicit Butcher tableau (a strictly lower triangular).
template <int Stages>
struct ButcherTableau {
  std::array<double, Stages> c;
  std::array<std::array<double, Stages>, Stages> a;
  std::array<double, Stages> b;
};

// Lie-Euler: x (+) h f(t, x).
struct Euler {
  static constexpr const char* name = "Euler";
  static constexpr int order = 1;
  static constexpr ButcherTableau<1> tableau{.c = {0}, .a = {{{0}}}, .b = {1}};
};

// Heun (explicit trapezoid) on the group: x (+) h/2 (k1 + f(t + h, x (+) h k1)), k1 = f(t, x).
struct Heun {
  static constexpr const char* name = "Heun";
  static constexpr int order = 2;
  static constexpr ButcherTableau<2> tableau{.c = {0, 1}, .a = {{{0, 0}, {1, 0}}}, .b = {0.5, 0.5}};
};

// RKMK over the explicit midpoint rule: x (+) h f(t + h/2, x (+) h/2 f(t, x)).
struct RKMK2 {
  static constexpr const char* name = "RKMK2";
  static constexpr int order = 2;
  static constexpr ButcherTableau<2> tableau{.c = {0, 0.5}, .a = {{{0, 0}, {0.5, 0}}}, .b = {0, 1}};
};

// RKMK over the classical fourth-order Runge-Kutta method.
struct RKMK4 {
  static constexpr const char* name = "RKMK4";
  static constexpr int order = 4;
  static constexpr ButcherTableau<4> tableau{
      .c = {0, 0.5, 0.5, 1},
      .a = {{{0, 0, 0, 0}, {0.5, 0, 0, 0}, {0, 0.5, 0, 0}, {0, 0, 1, 0}}},
      .b = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6}};
};

// The Dormand-Prince 5(4) pair: b of order 5 (the last row of a: first same as last), b_hat of
// order 4 for the error estimate, d for the dense output.
struct DormandPrince54 {
  static constexpr const char* name = "DP5(4)";
  static constexpr int order = 5;
  static constexpr ButcherTableau<7> tableau{
      .c = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1},
      .a = {{{0, 0, 0, 0, 0, 0, 0},
             {1.0 / 5, 0, 0, 0, 0, 0, 0},
             {3.0 / 40, 9.0 / 40, 0, 0, 0, 0, 0},
             {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0, 0},
             {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0, 0},
             {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0, 0},
             {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0}}},
      .b = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0}};
  // b - b_hat, exact in rationals (b_hat = 5179/57600, 0, 7571/16695, 393/640, -92097/339200,
  // 187/2100, 1/40)
  static constexpr std::array<double, 7> error{
      71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
  static constexpr std::array<double, 7> dense{
      -12715105075.0 / 11282082432.0,  0,
      87487479700.0 / 32700410799.0,   -10690763975.0 / 1880347072.0,
      701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0,
      69997945.0 / 29380423.0};
};

// Crouch-Grossman, order 3:  Y2 = x exp(3/4 h k1),  Y3 = x exp(119/216 h k1) exp(17/108 h k2),
// x_{n+1} = x exp(13/51 h k1) exp(-2/3 h k2) exp(24/17 h k3),  k_i = f(t + c_i h, Y_i).
struct CG3 {
  static constexpr const char* name = "CG3";
  static constexpr int order = 3;
  static constexpr std::array<double, 3> c{0, 3.0 / 4, 17.0 / 24};
  static constexpr double a21 = 3.0 / 4, a31 = 119.0 / 216, a32 = 17.0 / 108;
  static constexpr std::array<double, 3> b{13.0 / 51, -2.0 / 3, 24.0 / 17};
};

// Commutator-free, order 4 (Celledoni, Marthinsen, Owren 2003, in the right form):
//   Y2 = x exp(h/2 k1),  Y3 = x exp(h/2 k2),  Y4 = Y2 exp(h (k3 - k1/2)),
//   x_{n+1} = x exp(h/12 (3 k1 + 2 k2 + 2 k3 - k4)) exp(h/12 (-k1 + 2 k2 + 2 k3 + 3 k4)).
struct CF4 {
  static constexpr const char* name = "CF4";
  static constexpr int order = 4;
};

// Fourth-order Magnus for d^r x/dt = a(t); the right-hand side is called as a(t).
struct Magnus4 {
  static constexpr const char* name = "Magnus4";
  static constexpr int order = 4;
};

// A method given by a Butcher tableau, run by the one RKMK driver.
template <class M>
concept RungeKuttaMethod = requires {
  M::tableau;
  M::order;
};

// The observer of integrate() when none is given.
struct NoObserver {
  template <class... Args>
  void operator()(const Args&...) const {}
};

namespace detail {

template <class G>
using ScalarOf = typename G::Scalar;
template <class G>
using TangentOf = typename G::Tangent;

// sum_{j < n} w[j] k[j] (zero weights skipped; with constexpr weights the loop folds away).
template <class Tangent, std::size_t N, std::size_t K>
Tangent weighted_sum(const std::array<double, N>& w, const std::array<Tangent, K>& k, int n) {
  using S = typename Tangent::Scalar;
  Tangent sum = Tangent::Zero();
  for (int j = 0; j < n; ++j) {
    if (w[j] != 0.0) sum += S(w[j]) * k[j];
  }
  return sum;
}

// [a, b]: zero on a commutative group, part by part on a Bundle, without forming the Dof x Dof
// matrix of ad (the sensitivity state Bundle<G, R^(Dof*Dof)> has Dof up to 42).
template <class Group>
TangentOf<Group> bracket(const TangentOf<Group>& a, const TangentOf<Group>& b) {
  using K = typename Group::Kernel;
  if constexpr (K::commutative) {
    return TangentOf<Group>::Zero();
  } else if constexpr (is_bundle_v<Group>) {
    TangentOf<Group> c;
    K::for_each_part([&](auto i) {
      using P = typename K::template Part<i>;
      c.template segment<P::Dof>(K::dof_offset[i]) =
          bracket<P>(a.template segment<P::Dof>(K::dof_offset[i]),
                     b.template segment<P::Dof>(K::dof_offset[i]));
    });
    return c;
  } else {
    return Group::bracket(a, b);
  }
}

template <class M>
constexpr int stages = static_cast<int>(M::tableau.c.size());

// The last stage is evaluated at x_n (+) theta_{n+1} itself (c = 1, last row of a = b), so its
// value of f is f(t_{n+1}, x_{n+1}), the first stage of the next step.  On a group this holds
// for f, not for the stage slope k = dr_expinv(theta) f, which is why the driver keeps f.
template <class M>
constexpr bool first_same_as_last() {
  constexpr int s = stages<M>;
  if (M::tableau.c[s - 1] != 1.0) return false;
  for (int j = 0; j < s; ++j) {
    if (M::tableau.a[s - 1][j] != M::tableau.b[j]) return false;
  }
  return true;
}

template <class Group, class F>
TangentOf<Group> eval(F& f, const ScalarOf<Group>& t, const Group& x) {
  static_assert(std::is_invocable_v<F&, const ScalarOf<Group>&, const Group&>,
                "the right-hand side must be callable as f(t, x), with t of the group's scalar "
                "type and x an element of the group");
  return TangentOf<Group>(f(t, x));
}

// dr_expinv(theta) v, truncated after ad^(Order - 2) (see the header comment).
template <int Order, class Group>
TangentOf<Group> dexpinv_series(const TangentOf<Group>& theta, const TangentOf<Group>& v) {
  static_assert(Order <= 5, "the truncated dr_expinv of the RKMK driver is exact to order 5");
  using S = ScalarOf<Group>;
  if constexpr (Order <= 2) {
    return v;
  } else {
    const TangentOf<Group> tv = bracket<Group>(theta, v);
    return v + S(0.5) * tv + bracket<Group>(theta, tv) / S(12);
  }
}

// One RKMK step with everything the adaptive driver needs.
template <class M, class Group>
struct RkStep {
  std::array<TangentOf<Group>, stages<M>> k;  // stage slopes, in the tangent at x_n
  TangentOf<Group> f_last;                    // f at the last stage
  TangentOf<Group> theta;                     // x_{n+1} = x_n (+) theta
  Group x1;
};

// f0, when given, is f(t, x) (reused from the previous step).
template <class M, class F, class Group>
RkStep<M, Group> rkmk_step(F& f, const ScalarOf<Group>& t, const Group& x, const ScalarOf<Group>& h,
                           const TangentOf<Group>* f0 = nullptr) {
  using S = ScalarOf<Group>;
  using Tangent = TangentOf<Group>;
  constexpr int s = stages<M>;
  constexpr bool fsal = first_same_as_last<M>();
  RkStep<M, Group> r;
  r.f_last = f0 ? *f0 : eval(f, t, x);
  r.k[0] = r.f_last;  // theta_1 = 0, dr_expinv(0) = I
  for (int i = 1; i < s; ++i) {
    const Tangent theta = h * weighted_sum(M::tableau.a[i], r.k, i);
    const Group xi = x + theta;
    r.f_last = eval(f, t + S(M::tableau.c[i]) * h, xi);
    r.k[i] = dexpinv_series<M::order, Group>(theta, r.f_last);
    if (fsal && i == s - 1) {
      r.theta = theta;
      r.x1 = xi;
    }
  }
  if constexpr (!fsal) {
    r.theta = h * weighted_sum(M::tableau.b, r.k, s);
    r.x1 = x + r.theta;
  }
  return r;
}

template <class F, class Group>
Group cg3_step(F& f, const ScalarOf<Group>& t, const Group& x, const ScalarOf<Group>& h) {
  using S = ScalarOf<Group>;
  using Tangent = TangentOf<Group>;
  using C = CG3;
  const Tangent k1 = eval(f, t, x);
  const Tangent k2 = eval(f, t + S(C::c[1]) * h, x + Tangent(S(C::a21) * h * k1));
  const Tangent k3 =
      eval(f, t + S(C::c[2]) * h, x + Tangent(S(C::a31) * h * k1) + Tangent(S(C::a32) * h * k2));
  return x + Tangent(S(C::b[0]) * h * k1) + Tangent(S(C::b[1]) * h * k2) +
         Tangent(S(C::b[2]) * h * k3);
}

template <class F, class Group>
Group cf4_step(F& f, const ScalarOf<Group>& t, const Group& x, const ScalarOf<Group>& h) {
  using S = ScalarOf<Group>;
  using Tangent = TangentOf<Group>;
  const S h2 = h / S(2), h12 = h / S(12);
  const Tangent k1 = eval(f, t, x);
  const Group y2 = x + Tangent(h2 * k1);
  const Tangent k2 = eval(f, t + h2, y2);
  const Tangent k3 = eval(f, t + h2, x + Tangent(h2 * k2));
  const Tangent k4 = eval(f, t + h, y2 + Tangent(h * (k3 - k1 / S(2))));
  const Tangent k23 = S(2) * (k2 + k3);
  return x + Tangent(h12 * (S(3) * k1 + k23 - k4)) + Tangent(h12 * (k23 - k1 + S(3) * k4));
}

template <class F, class Group>
Group magnus4_step(F& a, const ScalarOf<Group>& t, const Group& x, const ScalarOf<Group>& h) {
  using S = ScalarOf<Group>;
  using Tangent = TangentOf<Group>;
  static_assert(std::is_invocable_v<F&, const S&>,
                "Magnus4 integrates d^r x/dt = a(t): the right-hand side takes the time only");
  const S d = S(std::numbers::sqrt3 / 6) * h;  // Gauss-Legendre nodes t + h/2 -+ d
  const Tangent a1(a(t + h / S(2) - d)), a2(a(t + h / S(2) + d));
  return x + Tangent(h / S(2) * (a1 + a2) +
                     S(std::numbers::sqrt3 / 12) * h * h * bracket<Group>(a1, a2));
}

template <class>
inline constexpr bool always_false = false;

template <class M, class F, class Group>
Group step(F& f, const ScalarOf<Group>& t, const Group& x, const ScalarOf<Group>& h) {
  if constexpr (RungeKuttaMethod<M>) {
    return rkmk_step<M>(f, t, x, h).x1;
  } else if constexpr (std::same_as<M, CG3>) {
    return cg3_step(f, t, x, h);
  } else if constexpr (std::same_as<M, CF4>) {
    return cf4_step(f, t, x, h);
  } else if constexpr (std::same_as<M, Magnus4>) {
    return magnus4_step(f, t, x, h);
  } else {
    static_assert(always_false<M>, "unknown integration method");
  }
}

}  // namespace detail

// ---- fixed step --------------------------------------------------------------------------
// One step of size h (negative h integrates backwards) from x at time t.
template <class Method, class F, LieGroupType G>
typename G::Group step(F&& f, const typename G::Scalar& t, const G& x,
                       const typename G::Scalar& h) {
  const typename G::Group& x0 = x;  // binds directly unless x is a Map
  return detail::step<Method>(f, t, x0, h);
}

// x(t1) from x(t0) = x0 by n_steps equal steps.  observer(t, x), if given, is called at t0 and
// after every step.  Throws std::invalid_argument if n_steps < 1 (once, before any step).
template <class Method, class F, LieGroupType G, class Observer = NoObserver>
typename G::Group integrate(F&& f, const typename G::Scalar& t0, const G& x0,
                            const typename G::Scalar& t1, int n_steps,
                            Observer&& observer = Observer{}) {
  using S = typename G::Scalar;
  liekit::detail::require(n_steps >= 1, "ode::integrate", "n_steps must be >= 1, got ", n_steps);
  const S h = (t1 - t0) / S(n_steps);
  typename G::Group x(x0);
  observer(t0, std::as_const(x));
  for (int n = 0; n < n_steps; ++n) {
    x = detail::step<Method>(f, t0 + S(n) * h, x, h);
    observer(n + 1 == n_steps ? t1 : t0 + S(n + 1) * h, std::as_const(x));
  }
  return x;
}

// ---- adaptive (RKMK with the Dormand-Prince 5(4) pair) ------------------------------------
enum class Status {
  Success,           // reached t1
  MaxStepsReached,   // accepted + rejected steps hit max_steps first
  StepSizeTooSmall,  // the controller asked for |h| below 16 eps |t|
  NonFinite,         // f(t0, x0) or x0 is not finite
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::Success:
      return "success";
    case Status::MaxStepsReached:
      return "maximum number of steps reached";
    case Status::StepSizeTooSmall:
      return "step size too small";
    case Status::NonFinite:
      return "non-finite state or right-hand side";
  }
  return "unknown";
}

// Error control.  The error of a step is the difference of the order-5 and order-4 increments,
// a tangent at x_n.  Its norm is the scaled RMS  sqrt(mean_i (e_i / sc_i)^2),
// sc_i = atol + rtol max(|m0_i|, |m1_i|), where m = log(x) are the state's coordinates (on Rn
// the vector itself, so this is the classical controller there).  A step is accepted when the
// norm is <= 1; the next step is h min(max_factor, max(min_factor, safety norm^(-1/5))), with
// max_factor replaced by 1 right after a rejection.
template <class S>
struct AdaptiveOptions {
  S rtol{1e-6};
  S atol{1e-6};
  S initial_step{0};  // 0: chosen from f (Hairer, Norsett, Wanner, Solving ODEs I, II.4)
  S max_step{std::numeric_limits<double>::infinity()};
  long max_steps{100000};  // accepted + rejected
  S safety{0.9};
  S min_factor{0.2};
  S max_factor{10};
};

template <class Group>
struct AdaptiveResult {
  using Scalar = typename Group::Scalar;
  Status status = Status::Success;
  Scalar t;  // the time reached: t1 on success, else the last accepted time
  Group x;   // x(t)
  long accepted = 0, rejected = 0, evaluations = 0;
  bool ok() const { return status == Status::Success; }
};

// The continuous extension of one accepted step: x(t) = x0 (+) theta(t) for t in [t0, t1], of
// order 4 (the DOPRI5 interpolant of the increment theta, which lives in one tangent space).
template <class Group>
class DenseStep {
 public:
  using Scalar = typename Group::Scalar;
  using Tangent = typename Group::Tangent;
  using M = DormandPrince54;

  DenseStep(const Scalar& t0, const Scalar& h, const Group& x0, const detail::RkStep<M, Group>& st)
      : t0_(t0), h_(h), x0_(x0), x1_(st.x1), theta_(st.theta) {
    slope_ = h * st.k[0] - theta_;
    curve_ = theta_ - h * st.k[6] - slope_;
    quartic_ = h * detail::weighted_sum(M::dense, st.k, 7);
  }

  Scalar t0() const { return t0_; }
  Scalar t1() const { return t0_ + h_; }
  const Group& x0() const { return x0_; }
  const Group& x1() const { return x1_; }

  // theta(t) with theta(t0) = 0 and theta(t1) = the step's increment.
  Tangent theta(const Scalar& t) const {
    const Scalar s = (t - t0_) / h_, s1 = Scalar(1) - s;
    return s * (theta_ + s1 * (slope_ + s * (curve_ + s1 * quartic_)));
  }
  Group operator()(const Scalar& t) const { return x0_ + theta(t); }

 private:
  Scalar t0_, h_;
  Group x0_, x1_;
  Tangent theta_, slope_, curve_, quartic_;
};

namespace detail {

template <class Tangent, class S>
S scaled_rms(const Tangent& e, const Tangent& m0, const Tangent& m1, const S& atol, const S& rtol) {
  using std::abs;
  using std::fmax;
  using std::sqrt;
  S sum(0);
  for (int i = 0; i < e.size(); ++i) {
    const S r = e(i) / (atol + rtol * fmax(abs(m0(i)), abs(m1(i))));
    sum += r * r;
  }
  return sqrt(sum / S(e.size()));
}

// Hairer, Norsett, Wanner, Solving ODEs I, II.4, with the size of the state floored at 1 (a
// rotation's tangent is dimensionless).  h ~ 0.01 / |f0| in scaled units, refined by an estimate
// of the second derivative from one explicit Euler step.
template <class F, class Group, class S>
S initial_step(F& f, const S& t0, const Group& x0, const TangentOf<Group>& f0,
               const TangentOf<Group>& m0, const S& direction, const AdaptiveOptions<S>& opt,
               long& evaluations) {
  using std::abs;
  using std::fmax;
  using std::fmin;
  using std::pow;
  using Tangent = TangentOf<Group>;
  const Tangent one = Tangent::Ones();
  const S d0 = scaled_rms(Tangent(m0.cwiseAbs().cwiseMax(one)), m0, m0, opt.atol, opt.rtol);
  const S d1 = scaled_rms(f0, m0, m0, opt.atol, opt.rtol);
  const S h0 = (d1 < S(1e-5)) ? S(1e-6) : S(0.01) * d0 / d1;
  const Tangent f1 = eval(f, t0 + direction * h0, x0 + Tangent(direction * h0 * f0));
  ++evaluations;
  const S d2 = scaled_rms(Tangent(f1 - f0), m0, m0, opt.atol, opt.rtol) / h0;
  const S d = fmax(d1, d2);
  const S h1 = d <= S(1e-15) ? fmax(S(1e-6), h0 * S(1e-3))
                             : S(pow(S(0.01) / d, S(1) / S(DormandPrince54::order)));
  return fmin(S(100) * h0, h1);
}

}  // namespace detail

// x(t1) from x(t0) = x0 with step-size control.  observer(const DenseStep<Group>&), if given,
// is called after each accepted step.  Never throws; the status says how it ended.  The value
// of f at the end of a step is reused as the first stage of the next (6 evaluations per step).
template <class F, LieGroupType G, class Observer = NoObserver>
AdaptiveResult<typename G::Group> integrate_adaptive(
    F&& f, const typename G::Scalar& t0, const G& x0, const typename G::Scalar& t1,
    const AdaptiveOptions<typename G::Scalar>& opt = {}, Observer&& observer = Observer{}) {
  using Group = typename G::Group;
  using S = typename G::Scalar;
  using Tangent = typename G::Tangent;
  using M = DormandPrince54;
  using std::abs;
  using std::fmax;
  using std::fmin;
  using std::isfinite;
  using std::pow;

  AdaptiveResult<Group> r{Status::Success, t0, Group(x0)};
  if (t1 == t0) return r;
  const S direction = t1 > t0 ? S(1) : S(-1);
  Tangent f0 = detail::eval(f, t0, r.x);
  Tangent m0 = r.x.log();
  r.evaluations = 1;
  if (!f0.allFinite() || !m0.allFinite()) {
    r.status = Status::NonFinite;
    return r;
  }
  S h = opt.initial_step > S(0)
            ? opt.initial_step
            : detail::initial_step(f, t0, r.x, f0, m0, direction, opt, r.evaluations);
  h = fmin(h, opt.max_step);
  bool rejected_last = false;
  while (direction * (t1 - r.t) > S(0)) {
    if (r.accepted + r.rejected >= opt.max_steps) {
      r.status = Status::MaxStepsReached;
      break;
    }
    const S remaining = direction * (t1 - r.t);
    const bool last = h >= remaining;
    const S hs = last ? t1 - r.t : direction * h;  // signed
    if (!last && h < S(16) * std::numeric_limits<S>::epsilon() * fmax(abs(r.t), abs(t1))) {
      r.status = Status::StepSizeTooSmall;
      break;
    }
    const auto st = detail::rkmk_step<M>(f, r.t, r.x, hs, &f0);
    r.evaluations += detail::stages<M> - 1;
    const Tangent m1 = st.x1.log();
    const Tangent e = hs * detail::weighted_sum(M::error, st.k, 7);
    const S err = detail::scaled_rms(e, m0, m1, opt.atol, opt.rtol);
    const bool accept = err <= S(1);  // false for NaN
    S factor = isfinite(err) ? opt.safety * pow(err, S(-1) / S(M::order)) : opt.min_factor;
    factor = fmax(opt.min_factor, fmin(factor, rejected_last ? S(1) : opt.max_factor));
    if (accept) {
      ++r.accepted;
      if constexpr (!std::is_same_v<std::remove_cvref_t<Observer>, NoObserver>) {
        const DenseStep<Group> dense(r.t, hs, r.x, st);
        observer(dense);
      }
      r.t = last ? t1 : r.t + hs;
      r.x = st.x1;
      f0 = st.f_last;
      m0 = m1;
    } else {
      ++r.rejected;
    }
    rejected_last = !accept;
    h = fmin(abs(hs) * factor, opt.max_step);
  }
  return r;
}

// ---- sensitivity (notes 6.2) ---------------------------------------------------------------
// The state with its sensitivity: (x, vec S), S column-major in the Rn part.
template <LieGroupType G>
using SensitivityState = Bundle<typename G::Group, Rn<typename G::Scalar, G::Dof * G::Dof>>;

template <LieGroupType G>
struct Sensitivity {
  typename G::Group x;     // x(t1)
  typename G::Jacobian S;  // d^r x(t1) / d x0
};

// (x0, S = I).
template <LieGroupType G>
SensitivityState<G> with_sensitivity(const G& x0) {
  using Jacobian = typename G::Jacobian;
  using Vec = Eigen::Matrix<typename G::Scalar, G::Dof * G::Dof, 1>;
  const Jacobian I = Jacobian::Identity();
  return SensitivityState<G>::from_parts(
      typename G::Group(x0),
      Rn<typename G::Scalar, G::Dof * G::Dof>::from_vector(Eigen::Map<const Vec>(I.data())));
}

// The parts of a SensitivityState.
template <LieGroupType G, class Z>
typename G::Group state_of(const Z& z) {
  return typename G::Group(z.template get<0>());
}
template <LieGroupType G, class Z>
typename G::Jacobian sensitivity_of(const Z& z) {
  return Eigen::Map<const typename G::Jacobian>(z.template get<1>().data());
}

// The right-hand side on SensitivityState<G>: (f(t, x), vec((-ad_f + df(t, x)) S)) (6.17), with
// df(t, x) the right Jacobian d^r f / dx (Dof x Dof).
template <LieGroupType G, class F, class DF>
auto sensitivity_rhs(F f, DF df) {
  using Group = typename G::Group;
  using Jacobian = typename G::Jacobian;
  using Z = SensitivityState<G>;
  return [f = std::move(f), df = std::move(df)](const typename G::Scalar& t,
                                                const Z& z) -> typename Z::Tangent {
    const Group x = state_of<G>(z);
    const typename G::Tangent v(f(t, x));
    const Jacobian A = Jacobian(df(t, x)) - Group::ad(v);
    const Jacobian dS = A * sensitivity_of<G>(z);
    typename Z::Tangent out;
    out << v, Eigen::Map<const Eigen::Matrix<typename G::Scalar, G::Dof * G::Dof, 1>>(dS.data());
    return out;
  };
}

// The same with d^r f / dx by the extrapolated central differences of numerical_diff.hpp
// (4 Dof extra evaluations of f per stage).
template <LieGroupType G, class F>
auto sensitivity_rhs(F f) {
  using Group = typename G::Group;
  auto df = [f](const typename G::Scalar& t, const Group& x) {
    return numerical_jacobian([&](const Group& y) { return typename G::Tangent(f(t, y)); }, x);
  };
  return sensitivity_rhs<G>(std::move(f), std::move(df));
}

// x(t1) and S(t1) = d^r x(t1) / d x0 by n_steps of Method on the state and (6.17) together.
template <class Method, class F, class DF, LieGroupType G>
Sensitivity<typename G::Group> integrate_sensitivity(F f, DF df, const typename G::Scalar& t0,
                                                     const G& x0, const typename G::Scalar& t1,
                                                     int n_steps) {
  using Group = typename G::Group;
  const auto z = integrate<Method>(sensitivity_rhs<Group>(std::move(f), std::move(df)), t0,
                                   with_sensitivity(x0), t1, n_steps);
  return {state_of<Group>(z), sensitivity_of<Group>(z)};
}
template <class Method, class F, LieGroupType G>
Sensitivity<typename G::Group> integrate_sensitivity(F f, const typename G::Scalar& t0, const G& x0,
                                                     const typename G::Scalar& t1, int n_steps) {
  using Group = typename G::Group;
  const auto z = integrate<Method>(sensitivity_rhs<Group>(std::move(f)), t0, with_sensitivity(x0),
                                   t1, n_steps);
  return {state_of<Group>(z), sensitivity_of<Group>(z)};
}

}  // namespace liekit::ode

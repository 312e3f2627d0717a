// Linearization of a control system on a group around a nominal trajectory (reference notes
// 6.1, (6.9)-(6.14)).
//
//   system     d^r X_t = f(t, X, u)              (body velocity, right derivative)
//   nominal    (X_l(t), u_l(t)),  xi_l(t) = d^r (X_l)_t  (the nominal's own body velocity)
//   error      a_e = X (-) X_l = log(X_l^-1 X),  u_e = u - u_l
//
// Exact error dynamics (6.10), from (5.47) and (5.48):
//   da_e/dt = dr_expinv(a_e) f(t, X_l (+) a_e, u_l + u_e) - dl_expinv(a_e) xi_l
// Linearized at (a_e, u_e) = (0, 0), with dr_expinv(a) = I + ad_a / 2 + O(a^2),
// dl_expinv(a) = I - ad_a / 2 + O(a^2) and ad_a b = -ad_b a:
//   da_e/dt = A a_e + B u_e + E                                                   (6.11)
//   A = d^r f_X - ad_f / 2 - ad_xi_l / 2,    f = f(t, X_l, u_l)
//   B = d f / du                                                                  (6.13)
//   E = f - xi_l                                                                  (6.14)
// where d^r f_X = d/da f(t, X_l (+) a, u_l) at a = 0 (f is vector-valued: no (-) on the output).
// On a nominal that solves the system (xi_l = f, E = 0) this is A = d^r f_X - ad_f, the matrix
// of the sensitivity equation (6.17).
//
// Erratum.  (6.12) defines A as the derivative of the first term of (6.10) only, i.e.
// A = d^r f_X - ad_f / 2: it drops the a_e-dependence of the second term, -dl_expinv(a_e) xi_l,
// which contributes -ad_xi_l / 2.  tests/test_linearization.cpp shows it three ways: the A above
// equals the autodiff derivative of the whole of (6.10) (linearize_autodiff), the time derivative
// of a_e by central differences of the true flows matches (6.10), and the LTV system with this A
// follows the nonlinear error a_e(t) to second order in its initial size while (6.12) is wrong at
// first order.
//
// How f is called.  t is always the real scalar; X is an element of the group, u a fixed-size
// Eigen column of the same scalar, and f returns the group's Tangent:
//   f(t, X, u)                                   plain: Jacobians by numerical differences
//   f(t, X, u, Jacobian* J_x, Matrix<Dof, NU>* J_u)
//                                                analytic: J_x = d^r f_X, J_u = d f / du, each
//                                                written only when its pointer is not null
// linearize() uses the analytic form when f has it, central differences on the manifold
// (numerical_diff.hpp) otherwise; ceres/linearization.hpp adds linearize_autodiff for an f
// written generically in the scalar (a template or generic lambda), by ceres::Jet.
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <type_traits>

#include "lie_group_base.hpp"
#include "numerical_diff.hpp"

namespace liekit {

// The LTV error system (6.11) at one time: da_e/dt = A a_e + B u_e + E.
template <class G, int NU>
struct Linearization {
  using Scalar = typename G::Scalar;
  typename G::Jacobian A;
  Eigen::Matrix<Scalar, G::Dof, NU> B;
  typename G::Tangent E;
};

// f provides its Jacobians through out-pointers (see the header comment).
template <class F, class G, int NU>
concept DynamicsWithJacobians = requires(F& f, const typename G::Scalar& t, const G& x,
                                         const Eigen::Matrix<typename G::Scalar, NU, 1>& u,
                                         typename G::Jacobian* J_x,
                                         Eigen::Matrix<typename G::Scalar, G::Dof, NU>* J_u) {
  { f(t, x, u, J_x, J_u) } -> std::convertible_to<typename G::Tangent>;
};

namespace detail {

// f(t, x, u) for either form of f.
template <class F, class G, class U>
typename G::Tangent eval_dynamics(F& f, const detail::real_scalar_t<typename G::Scalar>& t,
                                  const G& x, const U& u) {
  if constexpr (requires { f(t, x, u); }) {
    return f(t, x, u);
  } else {
    using Ju = Eigen::Matrix<typename G::Scalar, G::Dof, U::RowsAtCompileTime>;
    return f(t, x, u, static_cast<typename G::Jacobian*>(nullptr), static_cast<Ju*>(nullptr));
  }
}

}  // namespace detail

// The exact error dynamics (6.10): da_e/dt at the error (a_e, u_e) about the nominal
// (X_l, u_l, xi_l).  Generic in the scalar, so linearize_autodiff differentiates it whole.
template <class F, class X, int NU>
typename X::Tangent error_dynamics(F&& f, const detail::real_scalar_t<typename X::Scalar>& t,
                                   const LieGroupBase<X>& X_l,
                                   const Eigen::Matrix<typename X::Scalar, NU, 1>& u_l,
                                   const typename X::Tangent& xi_l, const typename X::Tangent& a_e,
                                   const Eigen::Matrix<typename X::Scalar, NU, 1>& u_e) {
  using G = typename X::Group;
  const G x = X_l.rplus(a_e);
  const typename X::Tangent fx =
      detail::eval_dynamics(f, t, x, Eigen::Matrix<typename X::Scalar, NU, 1>(u_l + u_e));
  return (G::dr_expinv(a_e) * fx - G::dl_expinv(a_e) * xi_l).eval();
}

// A, B, E from f(t, X_l, u_l), xi_l and the Jacobians of f (the formulas of the header).
template <class G, int NU>
Linearization<G, NU> linearization_from_jacobians(
    const typename G::Tangent& f_l, const typename G::Tangent& xi_l,
    const typename G::Jacobian& J_x, const Eigen::Matrix<typename G::Scalar, G::Dof, NU>& J_u) {
  using S = typename G::Scalar;
  Linearization<G, NU> lin;
  lin.A = J_x - S(0.5) * (G::ad(f_l) + G::ad(xi_l));
  lin.B = J_u;
  lin.E = f_l - xi_l;
  return lin;
}

// The Jacobians by central differences on the manifold, whatever form f has.
template <class F, class X, int NU>
Linearization<typename X::Group, NU> linearize_numerical(
    F&& f, const detail::real_scalar_t<typename X::Scalar>& t, const LieGroupBase<X>& X_l,
    const Eigen::Matrix<typename X::Scalar, NU, 1>& u_l, const typename X::Tangent& xi_l) {
  using G = typename X::Group;
  using U = Eigen::Matrix<typename X::Scalar, NU, 1>;
  const G x(X_l);
  const auto J_x =
      numerical_jacobian([&](const G& y) { return detail::eval_dynamics(f, t, y, u_l); }, x);
  const auto J_u =
      numerical_jacobian([&](const U& v) { return detail::eval_dynamics(f, t, x, v); }, u_l);
  return linearization_from_jacobians<G, NU>(detail::eval_dynamics(f, t, x, u_l), xi_l, J_x, J_u);
}

// A, B, E at time t: analytic when f provides its Jacobians, numerical otherwise.
template <class F, class X, int NU>
Linearization<typename X::Group, NU> linearize(F&& f,
                                               const detail::real_scalar_t<typename X::Scalar>& t,
                                               const LieGroupBase<X>& X_l,
                                               const Eigen::Matrix<typename X::Scalar, NU, 1>& u_l,
                                               const typename X::Tangent& xi_l) {
  using G = typename X::Group;
  if constexpr (DynamicsWithJacobians<std::remove_reference_t<F>, G, NU>) {
    typename G::Jacobian J_x;
    Eigen::Matrix<typename G::Scalar, G::Dof, NU> J_u;
    const typename G::Tangent f_l = f(t, G(X_l), u_l, &J_x, &J_u);
    return linearization_from_jacobians<G, NU>(f_l, xi_l, J_x, J_u);
  } else {
    return linearize_numerical(f, t, X_l, u_l, xi_l);
  }
}

// The same about a nominal that solves the system, xi_l = f(t, X_l, u_l) (then E = 0).
template <class F, class X, int NU>
Linearization<typename X::Group, NU> linearize(
    F&& f, const detail::real_scalar_t<typename X::Scalar>& t, const LieGroupBase<X>& X_l,
    const Eigen::Matrix<typename X::Scalar, NU, 1>& u_l) {
  using G = typename X::Group;
  return linearize(f, t, X_l, u_l, detail::eval_dynamics(f, t, G(X_l), u_l));
}

}  // namespace liekit

// linearize_autodiff (component `ceres`): A, B, E of (6.11) by forward-mode automatic
// differentiation with ceres::Jet (see dynamics.hpp for the formulas and the erratum of (6.12)).
//
// f must be generic in the scalar, e.g. a generic lambda
//   [](double t, const auto& X, const auto& u) { ... return Tangent; }
// called with X of the group over ceres::Jet<double, Dof + NU> and u of the same scalar.
// Unlike linearize(), which assembles A from d^r f_X and the ad terms, this differentiates the
// whole exact error dynamics (6.10) at (a_e, u_e) = (0, 0), dr_expinv and dl_expinv included,
// so it checks those formulas independently.
#pragma once

#include <ceres/jet.h>

#include <type_traits>

#include "../dynamics.hpp"

namespace liekit {

template <class F, class X, int NU>
Linearization<typename X::Group, NU> linearize_autodiff(
    F&& f, const typename X::Scalar& t, const LieGroupBase<X>& X_l,
    const Eigen::Matrix<typename X::Scalar, NU, 1>& u_l, const typename X::Tangent& xi_l) {
  using G = typename X::Group;
  using S = typename G::Scalar;
  static_assert(std::is_floating_point_v<S>,
                "linearize_autodiff takes a group over double or float");
  constexpr int n = G::Dof;
  using J = ceres::Jet<S, n + NU>;
  using GJ = Rebind<G, J>;
  using TJ = typename GJ::Tangent;
  using UJ = Eigen::Matrix<J, NU, 1>;

  TJ a_e;
  for (int i = 0; i < n; ++i) a_e(i) = J(S(0), i);
  UJ u_e;
  for (int j = 0; j < NU; ++j) u_e(j) = J(S(0), n + j);
  const TJ rate = error_dynamics(f, t, X_l.template cast<J>(), UJ(u_l.template cast<J>()),
                                 TJ(xi_l.template cast<J>()), a_e, u_e);

  Linearization<G, NU> lin;
  for (int r = 0; r < n; ++r) {
    lin.E(r) = rate(r).a;
    lin.A.row(r) = rate(r).v.template head<n>().transpose();
    lin.B.row(r) = rate(r).v.template tail<NU>().transpose();
  }
  return lin;
}

}  // namespace liekit

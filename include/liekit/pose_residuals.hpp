// The pose residuals both solvers use, written once: optim/residuals.hpp adapts them to
// optim::Problem, ceres/costs.hpp to ceres::CostFunction.
//
//   RelativePoseError<G>(Z, L):  r = L log(Z^-1 X_a^-1 X_b)    odometry, loop closures
//   AbsolutePoseError<G>(Z, L):  r = L log(Z^-1 X)             priors, GPS-like fixes
//
// Z is the measurement and L a square-root information matrix (L^T L = Sigma^-1, reference
// notes (17.8)).  The Jacobians are right Jacobians dr/d(delta) for the step x (+) delta =
// x exp(delta).  With d = X_a^-1 X_b and e = log(Z^-1 d):
//   dr/d(delta_b) =  L dr_expinv(e)                 (5.42)
//   dr/d(delta_a) = -L dr_expinv(e) Ad(d^-1)        (5.42 and the Jacobians of inverse and compose,
//                                                    5.5: d(X_a^-1 X_b)/d(delta_a) = -Ad(d^-1))
//   dr/d(delta)   =  L dr_expinv(log(Z^-1 X))       (absolute)
//
// Over another scalar (ceres::Jet) the same functors give r alone: the Jets carry the derivatives.
#pragma once

#include <type_traits>

#include "lie_group_base.hpp"

namespace liekit {

namespace detail {
// z x for a constant z (a measurement, over double) and x over double or a dual number: over a
// dual number z stays over double and the base's mixed product does the least Jet work (SO3:
// a double-by-Jet matrix product); other scalars cast z.
template <class G, class X>
auto times_constant(const G& z, const LieGroupBase<X>& x) {
  if constexpr (SameGroup<G, X> || RealAndDualGroup<G, X>) {
    return z * x;
  } else {
    return z.template cast<typename X::Scalar>() * x;
  }
}
}  // namespace detail

template <LieGroupType G_>
class RelativePoseError {
 public:
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = typename G::Tangent;

  explicit RelativePoseError(const G& measurement,
                             const Jacobian& sqrt_information = Jacobian::Identity())
      : z_inv_(measurement.inverse()), sqrt_information_(sqrt_information) {}

  // r at (X_a, X_b) and, for each pointer not null, its right Jacobian (double only).
  template <class A, class B>
  typename A::Tangent operator()(const LieGroupBase<A>& a, const LieGroupBase<B>& b,
                                 Jacobian* J_a = nullptr, Jacobian* J_b = nullptr) const {
    using T = typename A::Scalar;
    if constexpr (std::is_same_v<T, double>) {
      if (J_a != nullptr || J_b != nullptr) return with_jacobians(a.between(b), J_a, J_b);
    }
    return sqrt_information_.template cast<T>() *
           detail::times_constant(z_inv_, a.between(b)).log();
  }

  const G& measurement_inverse() const { return z_inv_; }
  const Jacobian& sqrt_information() const { return sqrt_information_; }

 private:
  Residual with_jacobians(const G& d, Jacobian* J_a, Jacobian* J_b) const {
    Jacobian J_log;
    const Residual r = sqrt_information_ * (z_inv_ * d).log(&J_log);
    const Jacobian LJ = sqrt_information_ * J_log;
    if (J_a != nullptr) *J_a = -LJ * d.inverse().Ad();
    if (J_b != nullptr) *J_b = LJ;
    return r;
  }

  G z_inv_;
  Jacobian sqrt_information_;
};

template <LieGroupType G_>
class AbsolutePoseError {
 public:
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = typename G::Tangent;

  explicit AbsolutePoseError(const G& measurement,
                             const Jacobian& sqrt_information = Jacobian::Identity())
      : z_inv_(measurement.inverse()), sqrt_information_(sqrt_information) {}

  // r at X and, when J is not null, its right Jacobian (double only).
  template <class X>
  typename X::Tangent operator()(const LieGroupBase<X>& x, Jacobian* J = nullptr) const {
    using T = typename X::Scalar;
    if constexpr (std::is_same_v<T, double>) {
      if (J != nullptr) {
        Jacobian J_log;
        const Residual r = sqrt_information_ * (z_inv_ * x).log(&J_log);
        *J = sqrt_information_ * J_log;
        return r;
      }
    }
    return sqrt_information_.template cast<T>() * detail::times_constant(z_inv_, x).log();
  }

  const G& measurement_inverse() const { return z_inv_; }
  const Jacobian& sqrt_information() const { return sqrt_information_; }

 private:
  G z_inv_;
  Jacobian sqrt_information_;
};

}  // namespace liekit

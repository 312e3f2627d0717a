// Automatic residuals for optim::Problem, differentiated with ceres::Jet (component `ceres`).
//
//   liekit::optim::Problem problem;
//   auto a = problem.add_variable(pose_a);
//   auto b = problem.add_variable(pose_b);
//   liekit::optim::add_autodiff_residual<6>(problem, Between{z}, a, b);
//
// The functor is templated on the scalar,
//     template <class T> bool operator()(const G1<T>& x1, ..., T* r) const;
// with G<T> the same group over T (liekit::Rebind<G, T>).  It sees x_i (+) delta_i with delta_i
// a Jet at zero in the tangent (ceres/tangent_jet.hpp), so the derivative is the right Jacobian
// dr/d(delta_i) the solvers want, with no ambient chain rule.  It returns false where r cannot be
// evaluated; a solver then rejects the trial point.
//
// The residual is an ordinary optim::ResidualFunction: Problem itself needs no Ceres, and offers
// the same API in every translation unit.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <memory>
#include <type_traits>
#include <utility>

#include "../optim/problem.hpp"
#include "tangent_jet.hpp"

namespace liekit {

namespace detail {

// r = f(x_1, ..., x_n) as a residual block of optim::Problem, Jacobians from TangentJet.
template <int M, class F, class... Gs>
class AutoDiffResidual final : public optim::ResidualFunction {
  static_assert(M > 0, "residual blocks have a fixed positive size");
  static_assert(sizeof...(Gs) > 0, "a residual reads at least one variable");
  static_assert((std::is_same_v<typename Gs::Scalar, double> && ...), "variables are double");
  using Tangent = TangentJet<Gs...>;

 public:
  explicit AutoDiffResidual(F f) : optim::ResidualFunction(M, {Gs::Dof...}), f_(std::move(f)) {}

  bool evaluate(const double* const* x, double* r, double* const* J) const override {
    if (!any_of(J)) return Tangent::value(f_, x, r);
    return with_jacobians(x, r, J, std::index_sequence_for<Gs...>());
  }

 private:
  static bool any_of(double* const* J) {
    for (std::size_t i = 0; i < sizeof...(Gs); ++i) {
      if (J[i] != nullptr) return true;
    }
    return false;
  }

  template <std::size_t... I>
  bool with_jacobians(const double* const* x, double* r, double* const* J,
                      std::index_sequence<I...>) const {
    std::array<typename Tangent::Jet, M> rj;
    if (!Tangent::evaluate(f_, x, rj)) return false;
    for (int i = 0; i < M; ++i) r[i] = rj[i].a;
    (write(Tangent::template jacobian<I, Gs::Dof>(rj), J[I]), ...);
    return true;
  }
  template <class B>
  static void write(const B& block, double* out) {
    if (out == nullptr) return;
    Eigen::Map<optim::JacobianBlock<M, B::ColsAtCompileTime>>{out} = block;
  }

  F f_;
};

}  // namespace detail

namespace optim {

// Adds r = f(x_1, ..., x_j), M residuals, with Jacobians by ceres::Jet (see the top of the file);
// returns the block's index, as Problem::add_residual does.
template <int M, class F, class... Gs>
int add_autodiff_residual(Problem& problem, F f, Var<Gs>... vars) {
  return problem.add_residual(
      std::make_shared<const liekit::detail::AutoDiffResidual<M, F, Gs...>>(std::move(f)),
      {vars.index...});
}

}  // namespace optim

}  // namespace liekit

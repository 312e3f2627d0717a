// TangentAutoDiffCost (component `ceres`): a ceres::CostFunction differentiated with Jets in the
// tangents of its blocks (ceres/tangent_jet.hpp): sum Dof derivatives per Jet, where
// ceres::AutoDiffCostFunction over the same blocks carries sum RepSize (four SO3 blocks: 12
// instead of 36).  The functor takes the blocks as groups:
//   template <class T> bool operator()(const G1<T>& x1, ..., T* residuals) const;
// with G<T> the group over T (liekit::Rebind<G, T>), the functor optim::add_autodiff_residual
// takes.
//
// The Jacobian written for block i is J_i MinusJacobian(x_i), J_i the right Jacobian
// (detail::write_jacobian, ceres/manifold.hpp).  Give every block a CeresManifold<G_i> (any
// manifold with that PlusJacobian); without one, Ceres would step in the ambient coefficients,
// off the group.
#pragma once

#include <ceres/sized_cost_function.h>

#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "../lie_group_base.hpp"
#include "manifold.hpp"
#include "tangent_jet.hpp"

namespace liekit {

template <class F, int M, LieGroupType... G>
class TangentAutoDiffCost final : public ceres::SizedCostFunction<M, G::RepSize...> {
  static_assert((std::is_same_v<typename G::Scalar, double> && ...), "blocks are double");
  using Tangent = detail::TangentJet<typename G::Group...>;

 public:
  explicit TangentAutoDiffCost(F functor) : f_(std::move(functor)) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return evaluate(parameters, residuals, jacobians, std::index_sequence_for<G...>());
  }

  const F& functor() const { return f_; }
  F& functor() { return f_; }

 private:
  template <std::size_t... I>
  bool evaluate(double const* const* x, double* residuals, double** jacobians,
                std::index_sequence<I...>) const {
    if (jacobians == nullptr || ((jacobians[I] == nullptr) && ...)) {
      return Tangent::value(f_, x, residuals);
    }
    std::array<typename Tangent::Jet, M> r;
    if (!Tangent::evaluate(f_, x, r)) return false;
    for (int k = 0; k < M; ++k) residuals[k] = r[k].a;
    ((jacobians[I] == nullptr ? void()
                              : detail::write_jacobian<typename G::Group>(
                                    jacobians[I], Tangent::template jacobian<I, G::Dof>(r),
                                    Eigen::Map<const typename G::Group>(x[I]))),
     ...);
    return true;
  }

  F f_;
};

}  // namespace liekit

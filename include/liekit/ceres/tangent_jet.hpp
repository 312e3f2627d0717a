// Forward-mode differentiation in the tangent spaces of a residual's blocks, shared by the
// autodiff residuals of optim::Problem (ceres/problem_autodiff.hpp) and by
// liekit::TangentAutoDiffCost (ceres/tangent_autodiff.hpp).
//
// The functor sees x_i (+) delta_i with delta_i a Jet at zero in the derivative slots of block i,
// so the Jets' derivatives are the right Jacobians dr/d(delta_i): Dof slots a block, where Jets
// over the raw coefficients need RepSize (9 for SO3, 7 for SE3).  The Jet coefficients of
// x exp(delta) at delta = 0 are the value x and the derivative PlusJacobian(x); they are set
// directly, which costs one ambient Jacobian instead of a Jet exp and a Jet product.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <utility>

#include "../lie_group_base.hpp"

namespace liekit::detail {

// Jet widths are rounded up to whole SIMD registers of doubles: Eigen vectorizes a fixed-size
// vector only with packets that divide its size, so 18 derivatives run on SSE's pairs where
// 20 run on AVX's quadruples (the six SO3 blocks of a quintic spline residual: 1.5x faster with
// the two idle slots).
constexpr int simd_doubles() {
  return EIGEN_MAX_STATIC_ALIGN_BYTES >= 16 ? EIGEN_MAX_STATIC_ALIGN_BYTES / 8 : 1;
}
constexpr int padded_jet_width(int n) {
  const int lanes = simd_doubles();
  return (n + lanes - 1) / lanes * lanes;
}

template <class... Gs>
struct TangentJet {
  // one Jet carries every block's tangent
  static constexpr int N = padded_jet_width((Gs::Dof + ...));
  using Jet = ceres::Jet<double, N>;
  template <class G>
  using Dual = Rebind<G, Jet>;

  // Offset of block I in the Jet's derivative vector.
  template <std::size_t I>
  static constexpr int offset() {
    constexpr std::array<int, sizeof...(Gs)> dofs{Gs::Dof...};
    int o = 0;
    for (std::size_t k = 0; k < I; ++k) o += dofs[k];
    return o;
  }

  // x (+) delta_I at delta_I = 0, over Jets, from the coefficients at x.
  template <std::size_t I, class G>
  static Dual<G> perturbed(const double* x) {
    const Eigen::Map<const Eigen::Matrix<double, G::RepSize, 1>> c(x);
    const Eigen::Matrix<double, G::RepSize, G::Dof> P =
        Eigen::Map<const typename G::Group>(x).ambient_plus_jacobian();
    Dual<G> y = Dual<G>::from_coeffs_unchecked(c.template cast<Jet>());  // zero derivatives
    for (int i = 0; i < G::RepSize; ++i)
      y.coeffs()(i).v.template segment<G::Dof>(offset<I>()) = P.row(i).transpose();
    return y;
  }

  // f(x_1, ..., x_n, r) over double, the blocks read as groups: the residual alone.
  template <class F>
  static bool value(const F& f, const double* const* x, double* r) {
    return value(f, x, r, std::index_sequence_for<Gs...>());
  }

  // f(x_1 (+) delta_1, ..., x_n (+) delta_n, r) over Jets; false where f returns false.
  template <class F, std::size_t M>
  static bool evaluate(const F& f, const double* const* x, std::array<Jet, M>& r) {
    return evaluate(f, x, r, std::index_sequence_for<Gs...>());
  }

  // dr/d(delta_I), M x D (D = Dof of block I), from the Jets evaluate() returned.
  template <std::size_t I, int D, std::size_t M>
  static Eigen::Matrix<double, static_cast<int>(M), D> jacobian(const std::array<Jet, M>& r) {
    Eigen::Matrix<double, static_cast<int>(M), D> J;
    for (std::size_t k = 0; k < M; ++k)
      J.row(static_cast<int>(k)) = r[k].v.template segment<D>(offset<I>()).transpose();
    return J;
  }

 private:
  template <class F, std::size_t... I>
  static bool value(const F& f, const double* const* x, double* r, std::index_sequence<I...>) {
    return f(typename Gs::Group(Eigen::Map<const typename Gs::Group>(x[I]))..., r);
  }
  template <class F, std::size_t M, std::size_t... I>
  static bool evaluate(const F& f, const double* const* x, std::array<Jet, M>& r,
                       std::index_sequence<I...>) {
    return f(perturbed<I, Gs>(x[I])..., r.data());
  }
};

}  // namespace liekit::detail

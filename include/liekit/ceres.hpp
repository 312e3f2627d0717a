// liekit for Ceres Solver (component `ceres`, target liekit::ceres; Ceres 2.1 and newer).
//
//   CeresManifold<G>               a ceres::Manifold for every group G over double:
//                                  Plus(x, d) = x exp(d), Minus(y, x) = log(x^-1 y), with the
//                                  analytic ambient Jacobians of the group (reference notes 5.6.1)
//   CeresLocalParameterization<G>  the same for the deprecated API (Ceres < 2.2 only)
//   RelativePoseCost<G>            r = L log(Z^-1 X_i^-1 X_j), analytic Jacobians
//   AbsolutePoseCost<G>            r = L log(Z^-1 X), analytic Jacobians
//   RelativePoseResidual<G>        the relative-pose residual as a functor templated on the
//                                  scalar, for ceres::AutoDiffCostFunction
//   TangentAutoDiffCost<F, M, G...> autodiff with Jets over the blocks' tangents (Dof each)
//                                  instead of their coefficients (RepSize each)
//
// Everything works in place on the raw parameter blocks through Eigen::Map<G>.  A cost functor
// templated on T reads its blocks as Eigen::Map<const G<T>> and runs under
// ceres::AutoDiffCostFunction unchanged (see examples/ceres_pose_graph.cpp).
//
// The sign of the quaternion.  For SE3, where q and -q are the same rotation, Plus returns the
// quaternion with qw >= 0; Ceres compares coefficient vectors, and with this choice
// Plus(x, Minus(y, x)) = y holds for all x and all y with qw >= 0 (Minus takes the shortest
// rotation, whatever the signs).  PlusJacobian is the derivative of x exp(d) itself, which is that
// of Plus wherever qw > 0, i.e. at every point Plus produced.  S3 keeps its sign: it is the double
// cover, and its Minus is angle-preserving up to 2 pi.
//
// Cost functions and the chain rule.  Ceres multiplies the Jacobian a cost function returns for a
// block (in the ambient coefficients) by PlusJacobian.  The analytic costs here know their right
// Jacobian J_r (tangent) and return J_r * MinusJacobian(x), which Ceres maps back to exactly J_r
// because MinusJacobian(x) * PlusJacobian(x) = I.
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>
#include <ceres/version.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "ceres/problem_autodiff.hpp"
#include "ceres/tangent_jet.hpp"
#include "liekit.hpp"

#if CERES_VERSION_MAJOR == 2 && CERES_VERSION_MINOR < 2
#include <ceres/local_parameterization.h>
#define LIEKIT_HAS_CERES_LOCAL_PARAMETERIZATION 1
#else
#define LIEKIT_HAS_CERES_LOCAL_PARAMETERIZATION 0
#endif

namespace liekit {

namespace detail {

// Row-major views of the Jacobian buffers Ceres hands over.
template <int Rows, int Cols>
using CeresMatrix =
    Eigen::Matrix<double, Rows, Cols, (Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;

template <class K>
struct IsSE3Kernel : std::false_type {};
template <class S>
struct IsSE3Kernel<SE3Kernel<S>> : std::true_type {};
template <class K>
struct IsBundleKernel : std::false_type {};
template <LieGroupType... P>
struct IsBundleKernel<BundleKernel<P...>> : std::true_type {};

// The representative Ceres sees: SE3 quaternions with qw >= 0, in every part of a Bundle.
template <class G, class X>
void canonicalize_sign(X& x) {
  using K = typename G::Kernel;
  if constexpr (IsSE3Kernel<K>::value) {
    if (x(6) < 0.0) x.template tail<4>() = -x.template tail<4>();
  } else if constexpr (IsBundleKernel<K>::value) {
    K::for_each_part([&](auto i) {
      auto part = K::template rep<i()>(x);
      canonicalize_sign<typename K::template Part<i()>>(part);
    });
  }
}

// The parts of Plus / Minus shared by the manifold and the local parameterization.
template <class G>
struct CeresOps {
  static constexpr int N = G::RepSize, D = G::Dof;
  using Coeffs = Eigen::Matrix<double, N, 1>;
  using Tangent = Eigen::Matrix<double, D, 1>;

  static void plus(const double* x, const double* delta, double* x_plus_delta) {
    // through a temporary: Ceres allows x_plus_delta to alias x
    Coeffs y = Eigen::Map<const G>(x).rplus(Eigen::Map<const Tangent>(delta)).coeffs();
    canonicalize_sign<G>(y);
    Eigen::Map<Coeffs> out(x_plus_delta);
    out = y;
  }
  static void plus_jacobian(const double* x, double* jacobian) {
    Eigen::Map<CeresMatrix<N, D>> J(jacobian);
    J = Eigen::Map<const G>(x).ambient_plus_jacobian();
  }
  static void right_multiply(const double* x, int num_rows, const double* ambient,
                             double* tangent) {
    if constexpr (std::is_same_v<typename G::Kernel, RnKernel<double, N>>) {  // PlusJacobian = I
      Eigen::Map<Eigen::MatrixXd>(tangent, D, num_rows) =
          Eigen::Map<const Eigen::MatrixXd>(ambient, N, num_rows);
    } else {
      using Ambient = CeresMatrix<Eigen::Dynamic, N>;
      using Out = CeresMatrix<Eigen::Dynamic, D>;
      const Eigen::Matrix<double, N, D> J = Eigen::Map<const G>(x).ambient_plus_jacobian();
      Eigen::Map<Out>(tangent, num_rows, D).noalias() =
          Eigen::Map<const Ambient>(ambient, num_rows, N) * J;
    }
  }
};

}  // namespace detail

// ceres::Manifold for G (over double).  Default-constructible and stateless; one instance can be
// shared by every parameter block of the group, with Problem::Options::manifold_ownership set to
// ceres::DO_NOT_TAKE_OWNERSHIP.
template <LieGroupType G_>
class CeresManifold final : public ceres::Manifold {
 public:
  using G = typename G_::Group;
  static_assert(std::is_same_v<typename G::Scalar, double>, "Ceres parameter blocks are double");
  using Ops = detail::CeresOps<G>;
  static constexpr int kAmbientSize = G::RepSize, kTangentSize = G::Dof;

  int AmbientSize() const override { return G::RepSize; }
  int TangentSize() const override { return G::Dof; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Ops::plus(x, delta, x_plus_delta);
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Ops::plus_jacobian(x, jacobian);
    return true;
  }
  // ambient (num_rows x RepSize) * PlusJacobian, with the Jacobian of fixed size (Ceres' default
  // builds a dynamic PlusJacobian first).
  bool RightMultiplyByPlusJacobian(const double* x, const int num_rows,
                                   const double* ambient_matrix,
                                   double* tangent_matrix) const override {
    Ops::right_multiply(x, num_rows, ambient_matrix, tangent_matrix);
    return true;
  }
  // log(x^-1 y), also for y slightly off the group (Ceres differentiates it there).
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<typename G::Tangent> out(y_minus_x);
    out = (Eigen::Map<const G>(x).inverse() * Eigen::Map<const G>(y)).log();
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<detail::CeresMatrix<G::Dof, G::RepSize>> J(jacobian);
    J = Eigen::Map<const G>(x).ambient_minus_jacobian();
    return true;
  }
};

#if LIEKIT_HAS_CERES_LOCAL_PARAMETERIZATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#endif
// For code still on ceres::LocalParameterization (deprecated in 2.1, removed in 2.2): the same
// Plus and Jacobian as CeresManifold<G>.
template <LieGroupType G_>
class CeresLocalParameterization final : public ceres::LocalParameterization {
 public:
  using G = typename G_::Group;
  static_assert(std::is_same_v<typename G::Scalar, double>, "Ceres parameter blocks are double");
  using Ops = detail::CeresOps<G>;

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Ops::plus(x, delta, x_plus_delta);
    return true;
  }
  bool ComputeJacobian(const double* x, double* jacobian) const override {
    Ops::plus_jacobian(x, jacobian);
    return true;
  }
  bool MultiplyByJacobian(const double* x, const int num_rows, const double* global_matrix,
                          double* local_matrix) const override {
    Ops::right_multiply(x, num_rows, global_matrix, local_matrix);
    return true;
  }
  int GlobalSize() const override { return G::RepSize; }
  int LocalSize() const override { return G::Dof; }
};
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif

namespace detail {

// A measurement Z with its square-root information L; the residual of a cost is
// r = L log(Z^-1 y) for the y the cost forms from its blocks.
template <class G>
struct Whitened {
  using Jacobian = typename G::Jacobian;
  Whitened(const G& measurement, const Jacobian& L)
      : z_inv(measurement.inverse()), sqrt_information(L) {}

  // r = L log(Z^-1 y); LJ, when asked, receives L dr_expinv(log(Z^-1 y)), the right Jacobian of
  // r with respect to y (d(Z^-1 y)/dy is I on the right).
  void residual(const G& y, double* residuals, Jacobian* LJ) const {
    Jacobian J_log;
    Eigen::Map<typename G::Tangent> r(residuals);
    r = sqrt_information * (z_inv * y).log(LJ ? &J_log : nullptr);
    if (LJ) *LJ = sqrt_information * J_log;
  }

  G z_inv;
  Jacobian sqrt_information;
};

// Writes J MinusJacobian(x) to a Ceres Jacobian block (row-major, rows x RepSize); Ceres
// multiplies it by PlusJacobian(x), which gives back the right Jacobian J (rows x Dof).
template <class G, class J, class X>
void write_jacobian(double* block, const J& Jr, const X& x) {
  Eigen::Map<CeresMatrix<J::RowsAtCompileTime, G::RepSize>> out(block);
  out.noalias() = Jr * x.ambient_minus_jacobian();
}

}  // namespace detail

// r = L log(Z^-1 X_i^-1 X_j): the relative-pose (odometry, loop closure) residual, with Z the
// measured X_i^-1 X_j and L a square-root information matrix (L^T L = Sigma^-1).
// Parameter blocks: X_i, X_j (RepSize each), to be given CeresManifold<G>.
template <LieGroupType G_>
class RelativePoseCost final : public ceres::SizedCostFunction<G_::Dof, G_::RepSize, G_::RepSize> {
 public:
  using G = typename G_::Group;
  using Information = typename G::Jacobian;

  explicit RelativePoseCost(const G& measurement,
                            const Information& sqrt_information = Information::Identity())
      : w_(measurement, sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const G> xi(parameters[0]), xj(parameters[1]);
    const bool want = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
    typename G::Jacobian J_i, J_j, LJ;
    w_.residual(xi.between(xj, want ? &J_i : nullptr, want ? &J_j : nullptr), residuals,
                want ? &LJ : nullptr);
    if (want && jacobians[0] != nullptr) detail::write_jacobian<G>(jacobians[0], LJ * J_i, xi);
    if (want && jacobians[1] != nullptr) detail::write_jacobian<G>(jacobians[1], LJ * J_j, xj);
    return true;
  }

  const G& measurement_inverse() const { return w_.z_inv; }
  const Information& sqrt_information() const { return w_.sqrt_information; }

 private:
  detail::Whitened<G> w_;
};

// The residual of RelativePoseCost as a functor templated on the scalar: the autodiff path.  Its
// blocks are read as Eigen::Map<const G<T>>, so the same code runs on double and ceres::Jet.
template <LieGroupType G_>
struct RelativePoseResidual {
  using G = typename G_::Group;
  using Information = typename G::Jacobian;
  using AutoDiffCost =
      ceres::AutoDiffCostFunction<RelativePoseResidual, G::Dof, G::RepSize, G::RepSize>;

  RelativePoseResidual(const G& measurement, const Information& sqrt_information)
      : z_inv(measurement.inverse()), sqrt_information(sqrt_information) {}

  template <class T>
  bool operator()(const T* xi, const T* xj, T* residuals) const {
    using GT = LieGroup<typename G::Kernel::template Rebind<T>>;
    const Eigen::Map<const GT> Xi(xi), Xj(xj);
    Eigen::Map<typename GT::Tangent> r(residuals);
    r = sqrt_information.template cast<T>() * (z_inv.template cast<T>() * Xi.between(Xj)).log();
    return true;
  }

  // A new ceres::AutoDiffCostFunction (the Problem takes ownership, as usual).
  static AutoDiffCost* create(const G& measurement,
                              const Information& sqrt_information = Information::Identity()) {
    return new AutoDiffCost(new RelativePoseResidual(measurement, sqrt_information));
  }

  G z_inv;
  Information sqrt_information;
};

// r = L log(Z^-1 X): a prior on one element (an absolute pose from GPS, a fixed anchor, ...).
template <LieGroupType G_>
class AbsolutePoseCost final : public ceres::SizedCostFunction<G_::Dof, G_::RepSize> {
 public:
  using G = typename G_::Group;
  using Information = typename G::Jacobian;

  explicit AbsolutePoseCost(const G& measurement,
                            const Information& sqrt_information = Information::Identity())
      : w_(measurement, sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const G> x(parameters[0]);
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    typename G::Jacobian LJ;
    w_.residual(G(x), residuals, want ? &LJ : nullptr);
    if (want) detail::write_jacobian<G>(jacobians[0], LJ, x);
    return true;
  }

  const G& measurement_inverse() const { return w_.z_inv; }
  const Information& sqrt_information() const { return w_.sqrt_information; }

 private:
  detail::Whitened<G> w_;
};

// A ceres::CostFunction of M residuals over blocks of the groups G..., differentiated with Jets
// in the tangents of its blocks (ceres/tangent_jet.hpp): sum Dof derivatives per Jet, where
// ceres::AutoDiffCostFunction over the same blocks carries sum RepSize (four SO3 blocks: 12
// instead of 36).  The functor takes the blocks as groups:
//   template <class T> bool operator()(const G1<T>& x1, ..., T* residuals) const;
// with G<T> the group over T (liekit::Rebind<G, T>), the functor optim::add_autodiff_residual
// takes.
//
// The Jacobian written for block i is J_i MinusJacobian(x_i), J_i the right Jacobian: the exact
// derivative of r(x_i (+) Minus(y_i, x_i)) at y_i = x_i, which agrees with r on the group, and
// which Ceres' evaluator maps back to J_i with PlusJacobian(x_i).  Give every block a
// CeresManifold<G_i> (any manifold with that PlusJacobian); without one, Ceres would step in the
// ambient coefficients, off the group.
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

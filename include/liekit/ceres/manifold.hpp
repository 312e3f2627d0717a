// Ceres manifolds for every group over double (component `ceres`):
//
//   CeresManifold<G>               Plus(x, d) = x exp(d), Minus(y, x) = log(x^-1 y), with the
//                                  analytic ambient Jacobians of the group (reference notes 5.6.1)
//   CeresLocalParameterization<G>  the same for the deprecated API (Ceres < 2.2 only;
//                                  LIEKIT_HAS_CERES_LOCAL_PARAMETERIZATION says which)
//
// The representative Ceres sees.  Where one element has two coefficient vectors (SE3's q and -q)
// Plus returns the kernel's canonical one (x.canonicalize(): qw >= 0 for SE3, part by part in a
// Bundle).  Ceres compares coefficient vectors, and with this choice Plus(x, Minus(y, x)) = y
// holds for all x and all canonical y (Minus takes the shortest rotation, whatever the signs).
// PlusJacobian is the derivative of x exp(d) itself, which is that of Plus wherever the
// canonical form is continuous (qw > 0), i.e. at every point Plus produced.  S3 keeps its sign:
// it is the double cover, and its Minus is angle-preserving up to 2 pi.
#pragma once

#include <ceres/manifold.h>
#include <ceres/version.h>

#include <Eigen/Core>
#include <type_traits>

#include "../liekit.hpp"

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

// The parts of Plus / Minus shared by the manifold and the local parameterization.
template <class G>
struct CeresOps {
  static constexpr int N = G::RepSize, D = G::Dof;
  using Tangent = Eigen::Matrix<double, D, 1>;

  static void plus(const double* x, const double* delta, double* x_plus_delta) {
    // through a temporary: Ceres allows x_plus_delta to alias x
    G y = Eigen::Map<const G>(x).rplus(Eigen::Map<const Tangent>(delta));
    y.canonicalize();
    Eigen::Map<Eigen::Matrix<double, N, 1>>{x_plus_delta} = y.coeffs();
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

// The chain rule a cost function owes Ceres.  Ceres multiplies the Jacobian returned for a block
// (in the ambient coefficients) by PlusJacobian(x).  A cost that knows its right Jacobian J
// (tangent) returns J MinusJacobian(x): the exact derivative of r(x (+) Minus(y, x)) at y = x, a
// function that agrees with r on the group, and Ceres maps it back to exactly J because
// MinusJacobian(x) PlusJacobian(x) = I.  Writes to a row-major rows x RepSize block.
template <class G, class J, class X>
void write_jacobian(double* block, const J& Jr, const X& x) {
  Eigen::Map<CeresMatrix<J::RowsAtCompileTime, G::RepSize>> out(block);
  out.noalias() = Jr * x.ambient_minus_jacobian();
}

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

}  // namespace liekit

// Pose cost functions for Ceres (component `ceres`): adaptors over the residuals of
// liekit/pose_residuals.hpp, which optim::RelativePose and optim::AbsolutePose share.
//
//   RelativePoseCost<G>      r = L log(Z^-1 X_i^-1 X_j), analytic Jacobians
//   AbsolutePoseCost<G>      r = L log(Z^-1 X), analytic Jacobians
//   RelativePoseResidual<G>  the relative-pose residual as a functor templated on the scalar,
//                            for ceres::AutoDiffCostFunction
//
// Z is the measurement, L a square-root information matrix (L^T L = Sigma^-1).  The parameter
// blocks are the coefficients of the poses (RepSize each), to be given CeresManifold<G>.  The
// analytic costs return their right Jacobians times MinusJacobian (detail::write_jacobian), which
// Ceres maps back to the right Jacobians.
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "../pose_residuals.hpp"
#include "manifold.hpp"

namespace liekit {

// The relative-pose (odometry, loop closure) cost, Z the measured X_i^-1 X_j.
template <LieGroupType G_>
class RelativePoseCost final : public ceres::SizedCostFunction<G_::Dof, G_::RepSize, G_::RepSize> {
 public:
  using G = typename G_::Group;
  using Information = typename G::Jacobian;

  explicit RelativePoseCost(const G& measurement,
                            const Information& sqrt_information = Information::Identity())
      : error_(measurement, sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const G> xi(parameters[0]), xj(parameters[1]);
    double* const ambient_i = jacobians != nullptr ? jacobians[0] : nullptr;
    double* const ambient_j = jacobians != nullptr ? jacobians[1] : nullptr;
    typename G::Jacobian J_i, J_j;
    Eigen::Map<typename G::Tangent>{residuals} =
        error_(xi, xj, ambient_i ? &J_i : nullptr, ambient_j ? &J_j : nullptr);
    if (ambient_i) detail::write_jacobian<G>(ambient_i, J_i, xi);
    if (ambient_j) detail::write_jacobian<G>(ambient_j, J_j, xj);
    return true;
  }

  const G& measurement_inverse() const { return error_.measurement_inverse(); }
  const Information& sqrt_information() const { return error_.sqrt_information(); }

 private:
  RelativePoseError<G> error_;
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
      : error(measurement, sqrt_information) {}

  template <class T>
  bool operator()(const T* xi, const T* xj, T* residuals) const {
    using GT = Rebind<G, T>;
    Eigen::Map<typename GT::Tangent>{residuals} =
        error(Eigen::Map<const GT>(xi), Eigen::Map<const GT>(xj));
    return true;
  }

  // A new ceres::AutoDiffCostFunction (the Problem takes ownership, as usual).
  static AutoDiffCost* create(const G& measurement,
                              const Information& sqrt_information = Information::Identity()) {
    return new AutoDiffCost(new RelativePoseResidual(measurement, sqrt_information));
  }

  RelativePoseError<G> error;
};

// A prior on one element (an absolute pose from GPS, a fixed anchor, ...).
template <LieGroupType G_>
class AbsolutePoseCost final : public ceres::SizedCostFunction<G_::Dof, G_::RepSize> {
 public:
  using G = typename G_::Group;
  using Information = typename G::Jacobian;

  explicit AbsolutePoseCost(const G& measurement,
                            const Information& sqrt_information = Information::Identity())
      : error_(measurement, sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const G> x(parameters[0]);
    double* const ambient = jacobians != nullptr ? jacobians[0] : nullptr;
    typename G::Jacobian J;
    Eigen::Map<typename G::Tangent>{residuals} = error_(x, ambient ? &J : nullptr);
    if (ambient) detail::write_jacobian<G>(ambient, J, x);
    return true;
  }

  const G& measurement_inverse() const { return error_.measurement_inverse(); }
  const Information& sqrt_information() const { return error_.sqrt_information(); }

 private:
  AbsolutePoseError<G> error_;
};

}  // namespace liekit

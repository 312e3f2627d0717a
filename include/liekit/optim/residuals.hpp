// Ready-made residual blocks for optim::Problem with analytic right Jacobians: thin adaptors
// over the pose residuals of liekit/pose_residuals.hpp (which liekit/ceres/costs.hpp adapts to
// Ceres as RelativePoseCost and AbsolutePoseCost).
//
//   RelativePose<G>(Z, L):  r = L log(Z^-1 X_a^-1 X_b)    odometry, loop closures
//   AbsolutePose<G>(Z, L):  r = L log(Z^-1 X)             priors, GPS-like fixes
//
// Z is the measurement and L a square-root information matrix (L^T L = Sigma^-1, (17.8)); the
// Jacobians are derived in pose_residuals.hpp.
#pragma once

#include "../pose_residuals.hpp"
#include "problem.hpp"

namespace liekit::optim {

template <LieGroupType G_>
struct RelativePose {
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = Eigen::Matrix<double, G::Dof, 1>;

  explicit RelativePose(const G& measurement, const Jacobian& L = Jacobian::Identity())
      : error(measurement, L) {}

  bool operator()(const G& a, const G& b, Residual& r, Jacobian* Ja, Jacobian* Jb) const {
    r = error(a, b, Ja, Jb);
    return true;
  }

  RelativePoseError<G> error;
};

template <LieGroupType G_>
struct AbsolutePose {
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = Eigen::Matrix<double, G::Dof, 1>;

  explicit AbsolutePose(const G& measurement, const Jacobian& L = Jacobian::Identity())
      : error(measurement, L) {}

  bool operator()(const G& x, Residual& r, Jacobian* J) const {
    r = error(x, J);
    return true;
  }

  AbsolutePoseError<G> error;
};

// problem.add_analytic_residual<G::Dof>(RelativePose<G>(z, L), a, b), spelled shorter.
template <class G>
int add_relative_pose(Problem& problem, Var<G> a, Var<G> b, const G& z,
                      const typename G::Jacobian& L = G::Jacobian::Identity()) {
  return problem.add_analytic_residual<G::Dof>(RelativePose<G>(z, L), a, b);
}
template <class G>
int add_absolute_pose(Problem& problem, Var<G> x, const G& z,
                      const typename G::Jacobian& L = G::Jacobian::Identity()) {
  return problem.add_analytic_residual<G::Dof>(AbsolutePose<G>(z, L), x);
}

}  // namespace liekit::optim

// Ready-made residual blocks for optim::Problem with analytic right Jacobians (the same
// residuals as liekit/ceres.hpp's RelativePoseCost and AbsolutePoseCost).
//
//   RelativePose<G>(Z, L):  r = L log(Z^-1 X_a^-1 X_b)    odometry, loop closures
//   AbsolutePose<G>(Z, L):  r = L log(Z^-1 X)             priors, GPS-like fixes
//
// Z is the measurement and L a square-root information matrix (L^T L = Sigma^-1, (17.8)).  With
// e = log(Z^-1 X_a^-1 X_b) the right Jacobians are L dr_expinv(e) for X_b and
// -L dr_expinv(e) Ad((X_a^-1 X_b)^-1) for X_a (reference notes (5.42) and the Jacobians of
// inverse and composition, 5.5).
#pragma once

#include "problem.hpp"

namespace liekit::optim {

template <LieGroupType G_>
struct RelativePose {
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = Eigen::Matrix<double, G::Dof, 1>;

  explicit RelativePose(const G& measurement, const Jacobian& L = Jacobian::Identity())
      : z_inv(measurement.inverse()), sqrt_information(L) {}

  bool operator()(const G& a, const G& b, Residual& r, Jacobian* Ja, Jacobian* Jb) const {
    const G ab = a.between(b);
    Jacobian J_log;
    r = sqrt_information * (z_inv * ab).log(Ja || Jb ? &J_log : nullptr);
    if (Ja || Jb) {
      const Jacobian LJ = sqrt_information * J_log;
      if (Ja) *Ja = -LJ * ab.inverse().Ad();
      if (Jb) *Jb = LJ;
    }
    return true;
  }

  G z_inv;
  Jacobian sqrt_information;
};

template <LieGroupType G_>
struct AbsolutePose {
  using G = typename G_::Group;
  using Jacobian = typename G::Jacobian;
  using Residual = Eigen::Matrix<double, G::Dof, 1>;

  explicit AbsolutePose(const G& measurement, const Jacobian& L = Jacobian::Identity())
      : z_inv(measurement.inverse()), sqrt_information(L) {}

  bool operator()(const G& x, Residual& r, Jacobian* J) const {
    Jacobian J_log;
    r = sqrt_information * (z_inv * x).log(J ? &J_log : nullptr);
    if (J) *J = sqrt_information * J_log;
    return true;
  }

  G z_inv;
  Jacobian sqrt_information;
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

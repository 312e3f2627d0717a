// A NIST StRD problem as a liekit::optim::DenseProblem, with the options nist_lm, nist_compare
// and the tests solve it with.
#pragma once

#include <ceres/jet.h>

#include "liekit/optim/lm_dense.hpp"
#include "nist.hpp"

namespace liekit::nist {

// Tolerances at the resolution of double: lmder then stops on its "cannot be improved" reasons
// (FtolTooSmall / XtolTooSmall), which is what certified values need.
inline optim::Options solver_options(int num_params) {
  optim::Options o;
  o.ftol = 1e-15;
  o.xtol = 1e-15;
  o.gtol = 0.0;
  o.max_evaluations = 1000 * (num_params + 1);
  return o;
}

// r_i(b) for model M over the observations of p, Jacobians by ceres::Jet<double, NumParams>.
// p must outlive the returned problem.
template <class M>
optim::DenseProblem<Eigen::VectorXd> dense_problem(const Problem& p) {
  constexpr int N = M::NumParams;
  using Jet = ceres::Jet<double, N>;
  optim::DenseProblem<Eigen::VectorXd> problem;
  problem.num_residuals = static_cast<int>(p.num_observations());
  problem.tangent_dim = N;
  problem.evaluate = [&p](const Eigen::VectorXd& b, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    if (J == nullptr) {
      for (Eigen::Index i = 0; i < p.num_observations(); ++i) r(i) = residual<M>(b.data(), p, i);
      return true;
    }
    Jet bj[Jet::DIMENSION];
    for (int k = 0; k < Jet::DIMENSION; ++k) bj[k] = Jet(b(k), k);
    for (Eigen::Index i = 0; i < p.num_observations(); ++i) {
      const Jet ri = residual<M>(bj, p, i);
      r(i) = ri.a;
      J->row(i) = ri.v.transpose();
    }
    return true;
  };
  problem.plus = [](const Eigen::VectorXd& b, const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return b + d;
  };
  problem.coordinates = [](const Eigen::VectorXd& b) { return b; };
  return problem;
}

}  // namespace liekit::nist

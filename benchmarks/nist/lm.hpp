// A NIST StRD problem as a liekit::optim::DenseProblem, with the options nist_lm, nist_compare
// and the tests solve it with.
#pragma once

#include <ceres/jet.h>

#include <algorithm>
#include <type_traits>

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

// All residuals of a problem with N parameters, in double and in the Jet that differentiates
// them, behind two function pointers: the solvers are then instantiated once per parameter count
// (eight among NIST's 27 problems) and each model's residual loop once for all of them.
template <int N>
struct ModelResiduals {
  using Jet = ceres::Jet<double, N>;
  static constexpr int NumParams = N;

  // r[k] = residual first + k of p at b, k < count.
  void (*value)(const Problem& p, const double* b, double* r) = nullptr;
  void (*jet)(const Problem& p, const Jet* b, Eigen::Index first, Eigen::Index count,
              Jet* r) = nullptr;

  // r = all residuals of p at b, for T = double or Jet.
  template <class T>
  void operator()(const Problem& p, const T* b, T* r) const {
    if constexpr (std::is_same_v<T, double>) {
      value(p, b, r);
    } else {
      jet(p, b, 0, p.num_observations(), r);
    }
  }

  // r = all residuals of p at b and J (column-major, observations x N) their Jacobian, by one
  // Jet pass in chunks that stay on the stack.
  void operator()(const Problem& p, const double* b, double* r, double* J) const {
    Jet bj[N];
    for (int k = 0; k < N; ++k) bj[k] = Jet(b[k], k);
    constexpr Eigen::Index kChunk = 32;
    Jet rj[kChunk];
    const Eigen::Index m = p.num_observations();
    for (Eigen::Index first = 0; first < m; first += kChunk) {
      const Eigen::Index count = std::min(kChunk, m - first);
      jet(p, bj, first, count, rj);
      for (Eigen::Index i = 0; i < count; ++i) {
        r[first + i] = rj[i].a;
        for (int k = 0; k < N; ++k) J[k * m + first + i] = rj[i].v[k];
      }
    }
  }
};

namespace detail {

template <class M>
void values(const Problem& p, const double* b, double* r) {
  for (Eigen::Index i = 0; i < p.num_observations(); ++i) r[i] = residual<M>(b, p, i);
}

template <class M, class Jet>
void jets(const Problem& p, const Jet* b, Eigen::Index first, Eigen::Index count, Jet* r) {
  for (Eigen::Index i = 0; i < count; ++i) r[i] = residual<M>(b, p, first + i);
}

}  // namespace detail

// The residuals of model M.
template <class M>
constexpr ModelResiduals<M::NumParams> model_residuals() {
  using Jet = typename ModelResiduals<M::NumParams>::Jet;
  return {&detail::values<M>, &detail::jets<M, Jet>};
}

// The residuals f over the observations of p as a dense problem. p must outlive it.
template <int N>
optim::DenseProblem<Eigen::VectorXd> dense_problem(const Problem& p, const ModelResiduals<N>& f) {
  optim::DenseProblem<Eigen::VectorXd> problem;
  problem.num_residuals = static_cast<int>(p.num_observations());
  problem.tangent_dim = N;
  problem.evaluate = [&p, f](const Eigen::VectorXd& b, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    if (J == nullptr) {
      f(p, b.data(), r.data());
    } else {
      f(p, b.data(), r.data(), J->data());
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

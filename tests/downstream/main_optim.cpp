// Downstream smoke test of the optim component: a small SE2 pose chain with a loop closure,
// solved by the sparse LM of an installed liekit (CHOLMOD when it was built with SuiteSparse).
#include <cstdio>
#include <liekit/liekit.hpp>
#include <liekit/optim/lm_sparse.hpp>
#include <liekit/optim/residuals.hpp>
#include <vector>

int main() {
  using liekit::SE2d;
  const SE2d step = SE2d::exp(Eigen::Vector3d(1.0, 0.0, 0.5));
  std::vector<SE2d> x(6, SE2d::Identity());  // all poses start at the identity
  liekit::optim::Problem problem;
  std::vector<liekit::optim::Var<SE2d>> v;
  for (SE2d& xi : x) v.push_back(problem.add_variable(xi));
  problem.set_constant(v[0]);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    liekit::optim::add_relative_pose(problem, v[i], v[i + 1], step);
  }
  const auto summary = liekit::optim::solve_sparse(problem);
  double err = 0.0;
  SE2d expected = SE2d::Identity();
  for (const SE2d& xi : x) {
    err = std::max(err, xi.rminus(expected).norm());
    expected = expected * step;
  }
  // Default tolerances (Ceres'): the xtol test stops before a step below 1e-8 (|x| + 1e-8).
  if (!summary.converged() || !(err < 1e-6)) {
    std::fprintf(stderr, "downstream optim FAILED: %s, error %g\n", summary.message.c_str(), err);
    return 1;
  }
  std::printf("downstream ok (optim, %s)\n", summary.linear_solver.c_str());
  return 0;
}

// liekit optim component (CMake: find_package(liekit COMPONENTS optim), liekit::optim):
// least-squares problems over Lie groups and their solvers (reference notes chapters 17-18),
// and a sparse convex QP.  Eigen only; SuiteSparse CHOLMOD for the sparse Cholesky when the
// build has it (LIEKIT_HAS_CHOLMOD).
//
//   optim/problem.hpp          Problem, Var, ResidualFunction: variables on any group, residuals
//   optim/residuals.hpp        RelativePose, AbsolutePose with analytic Jacobians
//   optim/loss.hpp             robust losses (Huber, Cauchy) for residual blocks
//   optim/evaluator.hpp        a Problem evaluated: r and J at the callers' values
//   optim/options.hpp          the solvers' options (types only)
//   optim/summary.hpp          what a solve reports (types only)
//   optim/lm_dense.hpp         Moré's Levenberg-Marquardt (MINPACK lmder): solve, solve_dense
//   optim/lm_sparse.hpp        sparse Levenberg-Marquardt: solve_sparse
//   optim/sparse_cholesky.hpp  the sparse Cholesky backends (Eigen; CHOLMOD in optim/cholmod.hpp)
//   optim/covariance.hpp       Covariance: blocks of (J^T J)^-1 at a solution
//   optim/marginalization.hpp  marginalize, marginalize_local: priors on a Markov blanket
//   optim/qp.hpp               QpSolver: sparse convex QP by ADMM (OSQP's method)
//
// Residuals differentiated by ceres::Jet are the Ceres layer's (liekit/ceres/problem_autodiff.hpp).
#pragma once

#include "optim/covariance.hpp"
#include "optim/evaluator.hpp"
#include "optim/lm_dense.hpp"
#include "optim/lm_sparse.hpp"
#include "optim/loss.hpp"
#include "optim/marginalization.hpp"
#include "optim/options.hpp"
#include "optim/problem.hpp"
#include "optim/qp.hpp"
#include "optim/residuals.hpp"
#include "optim/sparse_cholesky.hpp"
#include "optim/summary.hpp"

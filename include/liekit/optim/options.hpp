// What a solve is asked: the options of the dense solver (Options, optim/lm_dense.hpp) and of
// the sparse one (SparseOptions, optim/lm_sparse.hpp) with its choice of sparse Cholesky.  A
// types-only header, like optim/summary.hpp: the same definitions in every translation unit,
// whatever the build (the CHOLMOD default is the value Auto, resolved when a solve starts).
#pragma once

namespace liekit::optim {

// Defaults are lmder1's (MINPACK's easy driver): ftol = xtol = sqrt(eps) (the tolerance MINPACK's
// documentation recommends and its test driver uses), gtol = 0 (the cosine test then fires only
// on an exactly zero gradient, e.g. r = 0; set e.g. 1e-10 to stop on a flat gradient),
// maxfev = 100 (n + 1) and factor = 100.
struct Options {
  double ftol = 1.4901161193847656e-08;  // sqrt(2^-52)
  double xtol = 1.4901161193847656e-08;
  double gtol = 0.0;
  int max_iterations = 1000;      // accepted steps
  int max_evaluations = 0;        // residual evaluations incl. the first; <= 0: 100 (n + 1)
  double initial_factor = 100.0;  // Delta_0 = factor |D x0| (lmder's factor)
};

enum class SparseLinearSolver {
  Auto,       // CHOLMOD when the program has the backend (optim/cholmod.hpp), else EigenLDLT
  Cholmod,    // SuiteSparse CHOLMOD (optim/cholmod.hpp, built with LIEKIT_HAS_CHOLMOD)
  EigenLDLT,  // Eigen::SimplicialLDLT, AMD ordering
};
enum class SparseOrdering { Amd, Metis };  // Metis: CHOLMOD only
// CHOLMOD's factorization: Auto lets CHOLMOD choose, supernodal when the factor is dense enough
// (flops / nnz(L) >= 40) for its BLAS-3 kernels to pay, simplicial otherwise (as Ceres does).
enum class CholmodFactorization { Auto, Supernodal, Simplicial };

constexpr const char* to_string(SparseLinearSolver s) {
  switch (s) {
    case SparseLinearSolver::Auto:
      return "Auto";
    case SparseLinearSolver::Cholmod:
      return "CHOLMOD";
    case SparseLinearSolver::EigenLDLT:
      return "Eigen SimplicialLDLT";
  }
  return "?";
}

// Defaults are Ceres' (Solver::Options, LEVENBERG_MARQUARDT) except max_iterations (Ceres: 50).
struct SparseOptions {
  double ftol = 1e-6;        // Ceres' function_tolerance
  double gtol = 1e-10;       // gradient_tolerance
  double xtol = 1e-8;        // parameter_tolerance
  int max_iterations = 100;  // accepted and rejected steps
  double initial_radius = 1e4;
  double max_radius = 1e16;
  double min_radius = 1e-32;
  double min_relative_decrease = 1e-3;
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;
  SparseLinearSolver linear_solver = SparseLinearSolver::Auto;
  SparseOrdering ordering = SparseOrdering::Amd;
  CholmodFactorization factorization = CholmodFactorization::Auto;  // CHOLMOD only
  // Threads that evaluate the residual blocks and assemble J^T J (std::thread; the blocks must
  // be safe to evaluate concurrently, as liekit's are).  CHOLMOD's own threads are OpenMP's:
  // OMP_NUM_THREADS / OMP_THREAD_LIMIT (docs/posegraph.md).
  int num_threads = 1;
  // A solve runs min(num_threads, blocks / min_blocks_per_thread) threads, at least one: a
  // second thread costs about 80 us per assembly (its start and join, its copy of H), the work
  // of some 150 SE3 pose-graph blocks (bench_lm_sparse's assemble rows), so two pay from about
  // 300 blocks.  Lower it for costly blocks.
  int min_blocks_per_thread = 256;
};

}  // namespace liekit::optim

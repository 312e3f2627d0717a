// The sparse Cholesky backends of the sparse solver (optim/lm_sparse.hpp) and the covariance
// (optim/covariance.hpp): a symmetric matrix given by its upper triangle in compressed columns,
// the pattern analyzed once (fill-reducing ordering, elimination tree) and the values
// refactorized at each iteration.
//
// Backends.  Eigen's SimplicialLDLT with AMD, always here; SuiteSparse CHOLMOD (supernodal or
// simplicial, AMD or METIS) in optim/cholmod.hpp, which registers itself with the factory below
// when a translation unit of the program includes it.  SparseLinearSolver::Auto picks CHOLMOD
// when it is registered, Eigen otherwise.
//
// LIEKIT_HAS_CHOLMOD.  The one thing the macro decides is the conditional include at the bottom
// of this file: built with it (the CMake target liekit::optim defines it and links CHOLMOD when
// SuiteSparse is found), every includer brings in optim/cholmod.hpp.  Every class, default and
// function has the same definition with and without the macro, so translation units built both
// ways can share a program (One Definition Rule); which backend Auto picks is then decided by
// the program, not by each translation unit.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "../detail/checks.hpp"
#include "options.hpp"

namespace liekit::optim {

namespace detail {

// Sparse Cholesky of a symmetric matrix given by its upper triangle in compressed columns, with
// the pattern fixed at analyze() and new values at each factorize().
class Cholesky {
 public:
  virtual ~Cholesky() = default;
  virtual bool analyze(int n, const int* col_ptr, const int* row_idx) = 0;
  // False when the matrix is not positive definite (or the backend failed).
  virtual bool factorize(const double* values) = 0;
  // Solves A X = B in place (B: n x k, column-major).
  virtual bool solve(Eigen::MatrixXd& B) = 0;
  // A cheap estimate of the reciprocal condition number of the last factorized matrix
  // (CHOLMOD's and Eigen's: the squared ratio of extreme diagonal entries of the factor).
  virtual double rcond() const = 0;
  virtual std::string name() const = 0;
};

class EigenLdlt final : public Cholesky {
 public:
  bool analyze(int n, const int* col_ptr, const int* row_idx) override {
    n_ = n;
    col_ptr_ = col_ptr;
    row_idx_ = row_idx;
    A_ = Eigen::SparseMatrix<double>(n, n);
    std::vector<Eigen::Triplet<double>> t;
    for (int c = 0; c < n; ++c) {
      for (int q = col_ptr[c]; q < col_ptr[c + 1]; ++q) t.emplace_back(row_idx[q], c, 1.0);
    }
    A_.setFromTriplets(t.begin(), t.end());
    A_.makeCompressed();
    ldlt_.analyzePattern(A_);
    return ldlt_.info() == Eigen::Success;
  }
  bool factorize(const double* values) override {
    // Same pattern, same order: the values go straight in.
    std::copy(values, values + col_ptr_[n_], A_.valuePtr());
    ldlt_.factorize(A_);
    if (ldlt_.info() != Eigen::Success) return false;
    const auto& d = ldlt_.vectorD();
    return (d.array() > 0.0).all() && d.allFinite();  // LDL^T exists for indefinite A too
  }
  bool solve(Eigen::MatrixXd& B) override {
    B = ldlt_.solve(B).eval();
    return ldlt_.info() == Eigen::Success && B.allFinite();
  }
  double rcond() const override {
    const auto& d = ldlt_.vectorD();
    return d.minCoeff() / d.maxCoeff();  // D of LDL^T is the square of the diagonal of L
  }
  std::string name() const override { return "Eigen SimplicialLDLT (AMD)"; }

 private:
  int n_ = 0;
  const int* col_ptr_ = nullptr;
  const int* row_idx_ = nullptr;
  Eigen::SparseMatrix<double> A_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::AMDOrdering<int>> ldlt_;
};

using CholmodFactory = std::unique_ptr<Cholesky> (*)(SparseOrdering, CholmodFactorization);

// The CHOLMOD backend's factory, set by optim/cholmod.hpp during static initialization; null
// when no translation unit of the program includes that header.  Constant-initialized, so it
// is null before any dynamic initialization runs.
constinit inline CholmodFactory cholmod_factory = nullptr;

}  // namespace detail

// True when the program has the CHOLMOD backend (a translation unit included optim/cholmod.hpp,
// as every includer of the solvers does when built with LIEKIT_HAS_CHOLMOD).
inline bool has_cholmod() {
  return detail::cholmod_factory != nullptr;
}

namespace detail {

// The backend a solve runs on; throws std::invalid_argument for a backend the program does not
// have or an ordering the backend does not offer.
inline std::unique_ptr<Cholesky> make_cholesky(SparseLinearSolver solver, SparseOrdering ordering,
                                               CholmodFactorization factorization) {
  if (solver == SparseLinearSolver::Auto) {
    solver = has_cholmod() ? SparseLinearSolver::Cholmod : SparseLinearSolver::EigenLDLT;
  }
  if (solver == SparseLinearSolver::Cholmod) {
    liekit::detail::require(has_cholmod(), "optim::lm_sparse",
                            "CHOLMOD requested but the program has no CHOLMOD backend (build with "
                            "LIEKIT_HAS_CHOLMOD and link CHOLMOD, or include "
                            "liekit/optim/cholmod.hpp)");
    return cholmod_factory(ordering, factorization);
  }
  liekit::detail::require(ordering == SparseOrdering::Amd, "optim::lm_sparse",
                          "the Eigen backend orders by AMD only");
  return std::make_unique<EigenLdlt>();
}

}  // namespace detail

}  // namespace liekit::optim

// The build's choice (see the top of the file): with LIEKIT_HAS_CHOLMOD the CHOLMOD backend is
// part of every program that uses the sparse solvers.
#if defined(LIEKIT_HAS_CHOLMOD) && LIEKIT_HAS_CHOLMOD
#include "cholmod.hpp"
#endif

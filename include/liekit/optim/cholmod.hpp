// The SuiteSparse CHOLMOD backend of the sparse Cholesky (optim/sparse_cholesky.hpp):
// supernodal or simplicial, AMD or METIS ordering.  Including this header registers it, so that
// SparseLinearSolver::Auto and ::Cholmod run on it in the whole program; the program must link
// CHOLMOD.  optim/sparse_cholesky.hpp includes it when built with LIEKIT_HAS_CHOLMOD (the CMake
// target liekit::optim does both when SuiteSparse is found).
#pragma once

#include <cholmod.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "options.hpp"
#include "sparse_cholesky.hpp"

namespace liekit::optim::detail {

class CholmodCholesky final : public Cholesky {
 public:
  CholmodCholesky(SparseOrdering ordering, CholmodFactorization factorization)
      : ordering_(ordering) {
    cholmod_start(&common_);
    common_.print = 0;  // failures are reported through the return values, not stdout
    common_.supernodal = factorization == CholmodFactorization::Supernodal   ? CHOLMOD_SUPERNODAL
                         : factorization == CholmodFactorization::Simplicial ? CHOLMOD_SIMPLICIAL
                                                                             : CHOLMOD_AUTO;
    common_.nmethods = 1;
    common_.method[0].ordering = ordering == SparseOrdering::Metis ? CHOLMOD_METIS : CHOLMOD_AMD;
    common_.postorder = 1;
  }
  CholmodCholesky(const CholmodCholesky&) = delete;
  CholmodCholesky& operator=(const CholmodCholesky&) = delete;
  ~CholmodCholesky() override {
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }

  bool analyze(int n, const int* col_ptr, const int* row_idx) override {
    A_ = cholmod_sparse{};
    A_.nrow = A_.ncol = static_cast<std::size_t>(n);
    A_.nzmax = static_cast<std::size_t>(col_ptr[n]);
    A_.p = const_cast<int*>(col_ptr);  // CHOLMOD reads, never writes, an input matrix
    A_.i = const_cast<int*>(row_idx);
    A_.stype = 1;  // upper triangle
    A_.itype = CHOLMOD_INT;
    A_.xtype = CHOLMOD_REAL;
    A_.dtype = CHOLMOD_DOUBLE;
    A_.sorted = 1;
    A_.packed = 1;
    std::vector<double> ones(A_.nzmax, 1.0);
    A_.x = ones.data();
    factor_ = cholmod_analyze(&A_, &common_);
    if (factor_ == nullptr && ordering_ == SparseOrdering::Metis) {
      // CHOLMOD built without METIS: AMD instead (name() says which)
      ordering_ = SparseOrdering::Amd;
      common_.method[0].ordering = CHOLMOD_AMD;
      factor_ = cholmod_analyze(&A_, &common_);
    }
    A_.x = nullptr;
    return factor_ != nullptr && common_.status == CHOLMOD_OK;
  }
  bool factorize(const double* values) override {
    A_.x = const_cast<double*>(values);
    const int ok = cholmod_factorize(&A_, factor_, &common_);
    A_.x = nullptr;
    if (ok == 0 || common_.status != CHOLMOD_OK || factor_->minor != factor_->n) return false;
    if (factor_->is_super || factor_->is_ll) return true;  // LL^T stops at a non-positive pivot
    // Simplicial LDL^T also succeeds on some indefinite matrices: D (the first entry of each
    // column of the factor) must be positive.
    const auto* p = static_cast<const int*>(factor_->p);
    const auto* x = static_cast<const double*>(factor_->x);
    for (std::size_t j = 0; j < factor_->n; ++j) {
      if (!(x[p[j]] > 0.0)) return false;
    }
    return true;
  }
  bool solve(Eigen::MatrixXd& B) override {
    cholmod_dense b{};
    b.nrow = static_cast<std::size_t>(B.rows());
    b.ncol = static_cast<std::size_t>(B.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = B.data();
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, factor_, &b, &common_);
    if (x == nullptr) return false;
    B = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), B.rows(), B.cols());
    cholmod_free_dense(&x, &common_);
    return B.allFinite();
  }
  double rcond() const override { return cholmod_rcond(factor_, &common_); }
  std::string name() const override {
    return std::string("CHOLMOD ") +
           (factor_ == nullptr  ? "(not analyzed)"
            : factor_->is_super ? "supernodal"
                                : "simplicial") +
           " (" + (ordering_ == SparseOrdering::Metis ? "METIS" : "AMD") + ")";
  }

 private:
  SparseOrdering ordering_;
  mutable cholmod_common common_{};  // CHOLMOD updates its statistics even in queries
  cholmod_sparse A_{};
  cholmod_factor* factor_ = nullptr;
};

inline std::unique_ptr<Cholesky> make_cholmod(SparseOrdering ordering,
                                              CholmodFactorization factorization) {
  return std::make_unique<CholmodCholesky>(ordering, factorization);
}

// Dynamic initialization of an inline variable: it runs once per program, before any static
// object defined after this header in a translation unit that includes it.
inline const bool cholmod_registered = (cholmod_factory = &make_cholmod, true);

}  // namespace liekit::optim::detail

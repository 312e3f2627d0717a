// The covariance of a least-squares solution (reference notes 17.1, (17.10)): with residuals of
// unit covariance, the tangent-space covariance of x* is (J^T J)^+ with J = dr/d(delta) the
// right Jacobian at x*, i.e. x = x* (+) e with e ~ N(0, (J^T J)^+).  (For residuals with
// covariance Sigma_i, whiten them by Sigma_i^(-1/2) first, (17.8).)
//
//   liekit::optim::Covariance cov;
//   if (cov.compute(problem, {{a.index, a.index}, {a.index, b.index}})) {
//     Eigen::Matrix<double, 6, 6> P = cov.block(a, a);
//   }
//
// Two methods.  Dense: the eigendecomposition of J^T J over every free variable; directions with
// eigenvalue below min_reciprocal_condition_number * the largest are a null space, which makes
// compute() fail unless pseudo_inverse is set (then they get zero variance: the Moore-Penrose
// inverse of (17.10)).  Sparse: J^T J as in the sparse solver, factorized once by sparse Cholesky,
// and for each variable b that a requested block (a, b) names, the dof_b columns of the inverse
// from as many solves; only the requested blocks are kept and the inverse is never formed.  A
// rank-deficient J^T J (a free gauge: fix a variable with set_constant) fails the factorization
// or the condition estimate; the sparse method has no pseudo-inverse.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "../detail/checks.hpp"
#include "evaluator.hpp"
#include "normal_equations.hpp"
#include "options.hpp"
#include "problem.hpp"
#include "sparse_cholesky.hpp"

namespace liekit::optim {

struct CovarianceOptions {
  enum class Method { Dense, Sparse };
  Method method = Method::Sparse;
  double min_reciprocal_condition_number = 1e-14;
  bool pseudo_inverse = false;                                  // Dense only
  SparseLinearSolver linear_solver = SparseLinearSolver::Auto;  // as SparseOptions
  SparseOrdering ordering = SparseOrdering::Amd;
};

class Covariance {
 public:
  explicit Covariance(CovarianceOptions options = CovarianceOptions()) : options_(options) {}

  // The blocks Cov(x_a, x_b) for the given pairs of variable indices, at the callers' current
  // values.  False (with message()) when the residuals cannot be evaluated or are not finite,
  // or J^T J is rank-deficient; throws std::invalid_argument for a constant or unknown variable.
  bool compute(const Problem& problem, const std::vector<std::pair<int, int>>& pairs) {
    blocks_.clear();
    message_.clear();
    Evaluator evaluator(problem);
    for (const auto& [a, b] : pairs) {
      for (const int v : {a, b}) {
        liekit::detail::require(v >= 0 && v < problem.num_variables(), "optim::Covariance",
                                "variable ", v, " is not in the problem");
        liekit::detail::require(evaluator.tangent_offset(v) >= 0, "optim::Covariance", "variable ",
                                v, " is constant: it has no covariance");
      }
    }
    if (evaluator.tangent_dim() == 0 || evaluator.num_residuals() == 0) {
      return fail("the problem has no residuals or no free variables");
    }
    return options_.method == CovarianceOptions::Method::Dense ? compute_dense(evaluator, pairs)
                                                               : compute_sparse(evaluator, pairs);
  }

  // Cov(x_a, x_b), dof_a x dof_b; requires that compute() returned true with (a, b) or (b, a).
  Eigen::MatrixXd block(int a, int b) const {
    if (const auto it = blocks_.find({a, b}); it != blocks_.end()) return it->second;
    const auto it = blocks_.find({b, a});
    liekit::detail::require(it != blocks_.end(), "optim::Covariance", "block (", a, ", ", b,
                            ") was not computed");
    return it->second.transpose();
  }
  template <class A, class B>
  Eigen::Matrix<double, A::Dof, B::Dof> block(Var<A> a, Var<B> b) const {
    return block(a.index, b.index);
  }

  const std::string& message() const { return message_; }

 private:
  bool fail(std::string why) {
    message_ = std::move(why);
    blocks_.clear();
    return false;
  }

  // Diagonal blocks are symmetric up to rounding (separate solves, V diag V^T): made exact.
  void store(int a, int b, Eigen::MatrixXd block) {
    if (a == b) block = (0.5 * (block + block.transpose())).eval();
    blocks_[{a, b}] = std::move(block);
  }

  bool compute_dense(Evaluator& e, const std::vector<std::pair<int, int>>& pairs) {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    if (!e.evaluate_dense(e.gather(), r, &J)) return fail("a residual failed");
    if (!r.allFinite() || !J.allFinite()) return fail("non-finite residual or Jacobian");
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    if (eig.info() != Eigen::Success) return fail("eigendecomposition failed");
    const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
    const double threshold = options_.min_reciprocal_condition_number * lambda(lambda.size() - 1);
    Eigen::VectorXd inv(lambda.size());
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      if (lambda(i) > threshold) {
        inv(i) = 1.0 / lambda(i);
      } else if (options_.pseudo_inverse) {
        inv(i) = 0.0;
      } else {
        return fail("J^T J is rank-deficient (eigenvalue ratio " +
                    std::to_string(lambda(0) / lambda(lambda.size() - 1)) +
                    "): fix the gauge with set_constant or use pseudo_inverse");
      }
    }
    const Eigen::MatrixXd C =
        eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    const Problem& p = e.problem();
    for (const auto& [a, b] : pairs) {
      store(a, b,
            C.block(e.tangent_offset(a), e.tangent_offset(b), p.variable(a).tangent_size,
                    p.variable(b).tangent_size));
    }
    return true;
  }

  bool compute_sparse(Evaluator& e, const std::vector<std::pair<int, int>>& pairs) {
    detail::NormalEquations normal(e);
    Eigen::VectorXd r;
    if (!normal.assemble(e, e.gather(), r)) return fail("a residual failed");
    if (!r.allFinite() || !normal.gradient().allFinite()) {
      return fail("non-finite residual or Jacobian");
    }
    const auto cholesky = detail::make_cholesky(options_.linear_solver, options_.ordering,
                                                CholmodFactorization::Auto);
    if (!cholesky->analyze(normal.size(), normal.col_ptr().data(), normal.row_idx().data())) {
      return fail("symbolic factorization failed");
    }
    if (!cholesky->factorize(normal.values().data())) {
      return fail("J^T J is not positive definite: fix the gauge with set_constant");
    }
    if (cholesky->rcond() < options_.min_reciprocal_condition_number) {
      return fail("J^T J is numerically rank-deficient (rcond estimate " +
                  std::to_string(cholesky->rcond()) + ")");
    }
    const Problem& p = e.problem();
    std::map<int, Eigen::MatrixXd> columns;  // variable b -> the dof_b columns of the inverse
    for (const auto& [a, b] : pairs) {
      (void)a;
      if (columns.count(b) != 0) continue;
      const int db = p.variable(b).tangent_size;
      Eigen::MatrixXd X = Eigen::MatrixXd::Zero(normal.size(), db);
      X.block(e.tangent_offset(b), 0, db, db).setIdentity();
      if (!cholesky->solve(X)) return fail("solve failed");
      columns.emplace(b, std::move(X));
    }
    for (const auto& [a, b] : pairs) {
      store(a, b, columns.at(b).middleRows(e.tangent_offset(a), p.variable(a).tangent_size));
    }
    return true;
  }

  CovarianceOptions options_;
  std::map<std::pair<int, int>, Eigen::MatrixXd> blocks_;
  std::string message_;
};

}  // namespace liekit::optim

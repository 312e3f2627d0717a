// A Problem as the solvers see it (optim/problem.hpp holds the types): a flat state, the tangent
// layout of the free variables, and every residual block evaluated on a state, with its loss
// applied (optim/loss.hpp).  `evaluate(problem, r, J)` gives r and the dense Jacobian at the
// callers' values.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "loss.hpp"
#include "problem.hpp"

namespace liekit::optim {

// The problem as the solvers see it: a flat state (every variable's coefficients, in order of
// addition), the tangent layout of the free variables, and the residual blocks evaluated on a
// state.  Built per solve; the Problem must outlive it.
class Evaluator {
 public:
  explicit Evaluator(const Problem& problem) : problem_(problem) {
    const int nv = problem.num_variables();
    state_offset_.resize(static_cast<std::size_t>(nv));
    tangent_offset_.resize(static_cast<std::size_t>(nv));
    int s = 0, t = 0;
    for (int i = 0; i < nv; ++i) {
      const Problem::Variable& v = problem.variable(i);
      state_offset_[static_cast<std::size_t>(i)] = s;
      tangent_offset_[static_cast<std::size_t>(i)] = v.constant ? -1 : t;
      s += v.ambient_size;
      t += v.constant ? 0 : v.tangent_size;
    }
    state_size_ = s;
    tangent_dim_ = t;
    int row = 0;
    std::size_t scratch = 0;
    for (int k = 0; k < problem.num_residual_blocks(); ++k) {
      const Problem::Block& b = problem.block(k);
      row_offset_.push_back(row);
      row += b.function->num_residuals();
      std::size_t size = 0;
      for (const int dof : b.function->tangent_sizes()) {
        size += static_cast<std::size_t>(b.function->num_residuals() * dof);
      }
      scratch = std::max(scratch, size);
      max_arity_ = std::max(max_arity_, b.variables.size());
    }
    jacobian_scratch_.resize(scratch);
  }

  int state_size() const { return state_size_; }
  int tangent_dim() const { return tangent_dim_; }
  int num_residuals() const { return problem_.num_residuals(); }
  const Problem& problem() const { return problem_; }
  int tangent_offset(int variable) const {
    return tangent_offset_[static_cast<std::size_t>(variable)];
  }
  int row_offset(int block) const { return row_offset_[static_cast<std::size_t>(block)]; }

  // The callers' current values.
  Eigen::VectorXd gather() const {
    Eigen::VectorXd x(state_size_);
    for (int i = 0; i < problem_.num_variables(); ++i) {
      const Problem::Variable& v = problem_.variable(i);
      x.segment(state_offset_[static_cast<std::size_t>(i)], v.ambient_size) =
          Eigen::Map<const Eigen::VectorXd>(v.data, v.ambient_size);
    }
    return x;
  }
  void scatter(const Eigen::VectorXd& x) const {
    for (int i = 0; i < problem_.num_variables(); ++i) {
      const Problem::Variable& v = problem_.variable(i);
      Eigen::Map<Eigen::VectorXd>(v.data, v.ambient_size) =
          x.segment(state_offset_[static_cast<std::size_t>(i)], v.ambient_size);
    }
  }

  // x (+) delta, variable by variable (delta has tangent_dim() entries; constants are kept).
  Eigen::VectorXd plus(const Eigen::VectorXd& x, const Eigen::VectorXd& delta) const {
    Eigen::VectorXd y = x;
    for (int i = 0; i < problem_.num_variables(); ++i) {
      const Problem::Variable& v = problem_.variable(i);
      const int t = tangent_offset(i);
      if (t < 0) continue;
      const int s = state_offset_[static_cast<std::size_t>(i)];
      v.plus(x.data() + s, delta.data() + t, y.data() + s);
    }
    return y;
  }

  // log of every free variable: the chart the dense solver's xtol test measures x in.
  Eigen::VectorXd coordinates(const Eigen::VectorXd& x) const {
    Eigen::VectorXd c(tangent_dim_);
    for (int i = 0; i < problem_.num_variables(); ++i) {
      const int t = tangent_offset(i);
      if (t >= 0) {
        problem_.variable(i).coordinates(x.data() + state_offset_[static_cast<std::size_t>(i)],
                                         c.data() + t);
      }
    }
    return c;
  }

  // Evaluates every block at x into r (num_residuals()).  With a sink, each block is then
  // passed as sink(k, J) with J[i] its row-major m x dof Jacobian in its i-th variable, null for
  // constants (valid during the call only).  False when a block fails; non-finite values are
  // left for the caller to test.
  template <class Sink>
  bool evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, Sink&& sink) {
    constexpr bool with_jacobians = !std::is_same_v<std::decay_t<Sink>, std::nullptr_t>;
    r.resize(num_residuals());
    xs_.resize(max_arity_);
    js_.resize(max_arity_);
    for (int k = 0; k < problem_.num_residual_blocks(); ++k) {
      const Problem::Block& b = problem_.block(k);
      const int m = b.function->num_residuals();
      std::size_t used = 0;
      for (std::size_t i = 0; i < b.variables.size(); ++i) {
        const int v = b.variables[i];
        xs_[i] = x.data() + state_offset_[static_cast<std::size_t>(v)];
        js_[i] = nullptr;
        if (with_jacobians && tangent_offset(v) >= 0) {
          js_[i] = jacobian_scratch_.data() + used;
          used += static_cast<std::size_t>(m * problem_.variable(v).tangent_size);
        }
      }
      double* rk = r.data() + row_offset(k);
      if (!b.function->evaluate(xs_.data(), rk, js_.data())) return false;
      if (b.loss) robustify(*b.loss, b, rk, js_.data());
      if constexpr (with_jacobians) sink(k, static_cast<const double* const*>(js_.data()));
    }
    return true;
  }

  // r and the dense m x n Jacobian at x.
  bool evaluate_dense(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    if (J == nullptr) return evaluate(x, r, nullptr);
    J->setZero(num_residuals(), tangent_dim_);
    return evaluate(x, r, [&](int k, const double* const* blocks) {
      const Problem::Block& b = problem_.block(k);
      const int m = b.function->num_residuals();
      for (std::size_t i = 0; i < b.variables.size(); ++i) {
        if (blocks[i] == nullptr) continue;
        const int v = b.variables[i], dof = problem_.variable(v).tangent_size;
        J->block(row_offset(k), tangent_offset(v), m, dof) =
            Eigen::Map<const JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>(blocks[i], m, dof);
      }
    });
  }

 private:
  // r~ = w r, J~ = w J + 2 w' r (r^T J) in place (optim/loss.hpp).
  void robustify(const Loss& loss, const Problem::Block& b, double* r, double* const* J) const {
    const int m = b.function->num_residuals();
    Eigen::Map<Eigen::VectorXd> rv(r, m);
    double w, dw;
    detail::weight(loss, rv.squaredNorm(), w, dw);
    for (std::size_t i = 0; i < b.variables.size(); ++i) {
      if (J[i] == nullptr) continue;
      const int dof = problem_.variable(b.variables[i]).tangent_size;
      Eigen::Map<JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>> Ji(J[i], m, dof);
      const Eigen::RowVectorXd rJ = rv.transpose() * Ji;
      Ji = w * Ji + (2 * dw) * rv * rJ;
    }
    rv *= w;
  }

  const Problem& problem_;
  std::vector<int> state_offset_, tangent_offset_, row_offset_;
  int state_size_ = 0, tangent_dim_ = 0;
  std::size_t max_arity_ = 0;
  std::vector<double> jacobian_scratch_;
  std::vector<const double*> xs_;
  std::vector<double*> js_;
};

// r and the dense Jacobian (free variables, in order of addition) at the callers' values.
inline bool evaluate(const Problem& problem, Eigen::VectorXd& r, Eigen::MatrixXd* J = nullptr) {
  Evaluator e(problem);
  return e.evaluate_dense(e.gather(), r, J);
}

}  // namespace liekit::optim

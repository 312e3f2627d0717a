// A Problem as the solvers see it (optim/problem.hpp holds the types): a flat state, the tangent
// layout of the free variables, and every residual block evaluated on a state, with its loss
// applied (optim/loss.hpp), on one thread or on several (contiguous ranges of blocks, one
// std::thread each).  `evaluate(problem, r, J)` gives r and the dense Jacobian at the callers'
// values.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <exception>
#include <system_error>
#include <thread>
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
    for (int k = 0; k < problem.num_residual_blocks(); ++k) {
      const Problem::Block& b = problem.block(k);
      row_offset_.push_back(row);
      row += b.function->num_residuals();
      std::size_t size = 0;
      for (const int dof : b.function->tangent_sizes()) {
        size += static_cast<std::size_t>(b.function->num_residuals() * dof);
      }
      jacobian_size_ = std::max(jacobian_size_, size);
      max_arity_ = std::max(max_arity_, b.variables.size());
    }
    scratch_.resize(1);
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

  // y = x (+) delta, variable by variable (delta has tangent_dim() entries; constants are
  // kept).  y is the caller's, so that a solver's loop reuses its storage; y and x may not alias.
  void plus(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& delta,
            Eigen::VectorXd& y) const {
    y = x;
    for (int i = 0; i < problem_.num_variables(); ++i) {
      const Problem::Variable& v = problem_.variable(i);
      const int t = tangent_offset(i);
      if (t < 0) continue;
      const int s = state_offset_[static_cast<std::size_t>(i)];
      v.plus(x.data() + s, delta.data() + t, y.data() + s);
    }
  }
  Eigen::VectorXd plus(const Eigen::VectorXd& x, const Eigen::VectorXd& delta) const {
    Eigen::VectorXd y;
    plus(x, delta, y);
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
    r.resize(num_residuals());
    return evaluate_blocks(x, r, 0, problem_.num_residual_blocks(), scratch_[0], sink);
  }

  // The same on `threads` threads (the calling one and threads - 1 std::threads), thread t
  // evaluating the t-th of that many contiguous ranges of blocks and passing each block as
  // sink(t, k, J); null sink: residuals only.  Blocks must be safe to evaluate concurrently
  // (ResidualFunction::evaluate is const; liekit's are).  An exception of a block is rethrown
  // here once every thread has stopped.
  template <class Sink>
  bool evaluate_parallel(const Eigen::VectorXd& x, Eigen::VectorXd& r, int threads, Sink&& sink) {
    constexpr bool with_jacobians = !std::is_same_v<std::decay_t<Sink>, std::nullptr_t>;
    const int blocks = problem_.num_residual_blocks();
    threads = std::clamp(threads, 1, std::max(blocks, 1));
    r.resize(num_residuals());
    if (scratch_.size() < static_cast<std::size_t>(threads)) {
      scratch_.resize(static_cast<std::size_t>(threads));
    }
    std::vector<char> ok(static_cast<std::size_t>(threads), 0);
    std::vector<std::exception_ptr> error(static_cast<std::size_t>(threads));
    const auto range = [&](int t) {
      const std::size_t u = static_cast<std::size_t>(t);
      const int begin = static_cast<int>(static_cast<long long>(blocks) * t / threads);
      const int end = static_cast<int>(static_cast<long long>(blocks) * (t + 1) / threads);
      try {
        if constexpr (with_jacobians) {
          ok[u] = evaluate_blocks(x, r, begin, end, scratch_[u],
                                  [&](int k, const double* const* J) { sink(t, k, J); });
        } else {
          ok[u] = evaluate_blocks(x, r, begin, end, scratch_[u], nullptr);
        }
      } catch (...) {
        error[u] = std::current_exception();
      }
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    int started = 1;
    try {
      for (; started < threads; ++started) pool.emplace_back(range, started);
    } catch (const std::system_error&) {
      // no thread to be had (a process limit): the ranges left run on this one
    }
    for (int t = started; t < threads; ++t) range(t);
    range(0);
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : error) {
      if (e) std::rethrow_exception(e);
    }
    return std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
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
  // What one thread needs to evaluate blocks: their inputs and Jacobians.
  struct Scratch {
    std::vector<double> jacobians;
    std::vector<const double*> xs;
    std::vector<double*> js;
  };

  // Blocks [begin, end) at x into their rows of r (already sized), each then passed to sink.
  template <class Sink>
  bool evaluate_blocks(const Eigen::VectorXd& x, Eigen::VectorXd& r, int begin, int end, Scratch& s,
                       Sink&& sink) const {
    constexpr bool with_jacobians = !std::is_same_v<std::decay_t<Sink>, std::nullptr_t>;
    s.xs.resize(max_arity_);
    s.js.resize(max_arity_);
    if constexpr (with_jacobians) s.jacobians.resize(jacobian_size_);
    for (int k = begin; k < end; ++k) {
      const Problem::Block& b = problem_.block(k);
      const int m = b.function->num_residuals();
      std::size_t used = 0;
      for (std::size_t i = 0; i < b.variables.size(); ++i) {
        const int v = b.variables[i];
        s.xs[i] = x.data() + state_offset_[static_cast<std::size_t>(v)];
        s.js[i] = nullptr;
        if (with_jacobians && tangent_offset(v) >= 0) {
          s.js[i] = s.jacobians.data() + used;
          used += static_cast<std::size_t>(m * problem_.variable(v).tangent_size);
        }
      }
      double* rk = r.data() + row_offset(k);
      if (!b.function->evaluate(s.xs.data(), rk, s.js.data())) return false;
      if (b.loss) robustify(*b.loss, b, rk, s.js.data());
      if constexpr (with_jacobians) sink(k, static_cast<const double* const*>(s.js.data()));
    }
    return true;
  }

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
  std::size_t max_arity_ = 0, jacobian_size_ = 0;
  std::vector<Scratch> scratch_;  // one per thread, grown on demand
};

// r and the dense Jacobian (free variables, in order of addition) at the callers' values.
inline bool evaluate(const Problem& problem, Eigen::VectorXd& r, Eigen::MatrixXd* J = nullptr) {
  Evaluator e(problem);
  return e.evaluate_dense(e.gather(), r, J);
}

}  // namespace liekit::optim

// Sparse Levenberg-Marquardt for large Problems (pose graphs, bundle adjustment): the normal
// equations (J^T J + mu D) delta = -J^T r assembled block by block from the residual blocks,
// mu = 1 / Delta as Ceres' LEVENBERG_MARQUARDT strategy does (reference notes 17.2), factorized
// by sparse Cholesky.  Up to SparseOptions::num_threads threads evaluate the blocks and assemble.
//
//   Step.  D = diag(J^T J) clamped to [min_diagonal, max_diagonal]; the step solves
//          (H + D / Delta) delta = -g with H = J^T J, g = J^T r, and is taken as x (+) delta.
//   Test.  rho = (cost(x) - cost(x (+) delta)) / (model decrease -g.delta - 0.5 delta^T H delta).
//          rho > min_relative_decrease accepts, and Delta <- Delta / max(1/3, 1 - (2 rho - 1)^3);
//          otherwise Delta <- Delta / nu, nu <- 2 nu (nu = 2 after each accepted step).
//   Stop.  Ftol: |cost decrease| <= ftol cost on an accepted step; Gtol: |g|_inf <= gtol (with
//          right Jacobians g is the tangent gradient, Ceres' |x [-] (x [+] -g)|_inf); Xtol:
//          |delta| <= xtol (|x| + xtol) with |x| the norm of the coefficients; XtolTooSmall:
//          Delta fell below min_radius (nothing can be improved); MaxIterations.
//
// Cholesky.  H has the block pattern of the variable graph, fixed over the solve
// (optim/normal_equations.hpp): the symbolic factorization (fill-reducing ordering, elimination
// tree, supernodes) is done once, each iteration only refactorizes.  Backends
// (optim/sparse_cholesky.hpp): SuiteSparse CHOLMOD (supernodal or simplicial, AMD or METIS
// ordering) when the program has it (built with LIEKIT_HAS_CHOLMOD: the CMake target
// liekit::optim defines it when SuiteSparse is found), otherwise Eigen's SimplicialLDLT with AMD;
// SparseOptions::linear_solver = Auto (the default) picks the first.  A matrix that is not
// numerically positive definite (rank-deficient J with a tiny mu, a gauge left free) makes the
// factorization fail; the step is then rejected like a bad one, which raises mu, so the solver
// never takes a NaN step and never crashes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "../detail/checks.hpp"
#include "evaluator.hpp"
#include "normal_equations.hpp"
#include "options.hpp"
#include "problem.hpp"
#include "sparse_cholesky.hpp"
#include "summary.hpp"

namespace liekit::optim {

inline void validate(const SparseOptions& o) {
  using liekit::detail::require;
  require(o.ftol >= 0 && o.gtol >= 0 && o.xtol >= 0, "optim::lm_sparse",
          "ftol, gtol and xtol must be >= 0, got ftol = ", o.ftol, ", gtol = ", o.gtol,
          ", xtol = ", o.xtol);
  require(o.max_iterations >= 0, "optim::lm_sparse", "max_iterations must be >= 0");
  require(o.num_threads >= 1 && o.min_blocks_per_thread >= 1, "optim::lm_sparse",
          "num_threads and min_blocks_per_thread must be >= 1, got ", o.num_threads, " and ",
          o.min_blocks_per_thread);
  require(o.min_radius > 0 && o.min_radius <= o.initial_radius &&
              o.initial_radius <= o.max_radius && std::isfinite(o.max_radius),
          "optim::lm_sparse",
          "need 0 < min_radius <= initial_radius <= max_radius < inf, got min_radius = ",
          o.min_radius, ", initial_radius = ", o.initial_radius, ", max_radius = ", o.max_radius);
  require(o.min_diagonal > 0 && o.min_diagonal <= o.max_diagonal, "optim::lm_sparse",
          "need 0 < min_diagonal <= max_diagonal");
  require(o.min_relative_decrease >= 0 && o.min_relative_decrease < 1, "optim::lm_sparse",
          "min_relative_decrease must be in [0, 1)");
}

namespace detail {

// One run of the sparse LM on a Problem, from the callers' values (written back at each
// accepted step).
class SparseLm {
 public:
  SparseLm(Problem& problem, const SparseOptions& options)
      : options_(options),
        clock_start_(std::chrono::steady_clock::now()),
        evaluator_(problem),
        normal_(evaluator_),
        cholesky_(make_cholesky(options.linear_solver, options.ordering, options.factorization)),
        threads_(std::clamp(problem.num_residual_blocks() / options.min_blocks_per_thread, 1,
                            options.num_threads)),
        radius_(options.initial_radius),
        h_saved_(normal_.values().size()),
        g_saved_(normal_.size()),
        step_(normal_.size(), 1) {}

  SparseSummary run() {
    if (const std::optional<Stop> stop = start()) return finish(*stop);
    for (int iteration = 0;; ++iteration) {
      if (iteration >= options_.max_iterations) {
        return finish({TerminationReason::MaxIterations, "max_iterations reached"});
      }
      if (const std::optional<Stop> stop = iterate()) return finish(*stop);
    }
  }

 private:
  SparseSummary finish(const Stop& stop) {
    summary_.termination = stop.reason;
    summary_.message = stop.message;
    summary_.final_cost = cost_;
    summary_.linear_solver = cholesky_->name();
    summary_.num_threads = threads_;
    summary_.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start_).count();
    return std::move(summary_);
  }

  // H, g and r at the start, the symbolic factorization, and the gradient test there.
  std::optional<Stop> start() {
    x_ = evaluator_.gather();
    summary_.num_residual_evaluations = summary_.num_jacobian_evaluations = 1;
    if (!normal_.assemble(evaluator_, x_, r_, threads_)) {
      return Stop{TerminationReason::UserFailure, "a residual failed at the initial point"};
    }
    if (!r_.allFinite()) {
      return Stop{TerminationReason::NonFiniteAtStart, "non-finite residual at the initial point"};
    }
    if (!finite_system()) {
      return Stop{TerminationReason::NonFiniteAtStart, "non-finite Jacobian at the initial point"};
    }
    if (!cholesky_->analyze(normal_.size(), normal_.col_ptr().data(), normal_.row_idx().data())) {
      return Stop{TerminationReason::NumericalFailure, "symbolic factorization failed"};
    }
    cost_ = 0.5 * r_.squaredNorm();
    summary_.initial_cost = cost_;
    summary_.cost_history.push_back(cost_);
    if (normal_.gradient().lpNorm<Eigen::Infinity>() <= options_.gtol) {
      return Stop{TerminationReason::Gtol, "gradient below gtol at the initial point"};
    }
    return std::nullopt;
  }

  bool finite_system() const {
    return normal_.gradient().allFinite() &&
           std::all_of(normal_.values().begin(), normal_.values().end(),
                       [](double v) { return std::isfinite(v); });
  }

  // One iteration: the damped step, then its acceptance or rejection.  nullopt: go on.
  std::optional<Stop> iterate() {
    if (!solve_damped()) return reject();
    const auto delta = step_.col(0);
    const double model_decrease =
        -(normal_.gradient().dot(delta) + 0.5 * normal_.quadratic_form(delta));
    if (delta.norm() <= options_.xtol * (x_.norm() + options_.xtol)) {
      return Stop{TerminationReason::Xtol, "step below xtol"};
    }
    if (!(model_decrease > 0.0 && std::isfinite(model_decrease))) return reject();
    evaluator_.plus(x_, delta, x_trial_);
    const double new_cost = trial_cost(x_trial_);
    const double rho = (cost_ - new_cost) / model_decrease;
    if (!(std::isfinite(new_cost) && rho > options_.min_relative_decrease)) return reject();
    if (!relinearize(x_trial_)) return reject();
    return accept(new_cost, rho);
  }

  // (H + D / Delta) delta = -g into step_, D = diag(H) clamped; false when H + D / Delta is
  // not positive definite or the solve fails.
  bool solve_damped() {
    damped_ = normal_.values();
    const double mu = 1.0 / radius_;
    for (const int position : normal_.diagonal_positions()) {
      const std::size_t q = static_cast<std::size_t>(position);
      damped_[q] +=
          mu * std::clamp(normal_.values()[q], options_.min_diagonal, options_.max_diagonal);
    }
    ++summary_.num_factorizations;
    if (!cholesky_->factorize(damped_.data())) {
      ++summary_.num_failed_factorizations;
      return false;
    }
    step_.col(0) = -normal_.gradient();
    return cholesky_->solve(step_);
  }

  // The cost at a trial point; +inf where r cannot be evaluated or is not finite.
  double trial_cost(const Eigen::VectorXd& x_trial) {
    ++summary_.num_residual_evaluations;
    if (evaluator_.evaluate_parallel(x_trial, r_trial_, threads_, nullptr) &&
        r_trial_.allFinite()) {
      return 0.5 * r_trial_.squaredNorm();
    }
    return std::numeric_limits<double>::infinity();
  }

  // H, g and r at the trial point; when the Jacobian there is not finite, false with the
  // system at x restored.
  bool relinearize(const Eigen::VectorXd& x_trial) {
    ++summary_.num_jacobian_evaluations;
    normal_.swap(h_saved_, g_saved_);
    r_.swap(r_saved_);
    if (normal_.assemble(evaluator_, x_trial, r_, threads_) && r_.allFinite() && finite_system()) {
      return true;
    }
    normal_.swap(h_saved_, g_saved_);
    r_.swap(r_saved_);
    return false;
  }

  // Takes the step to x_trial_ (the system is already there), grows the region, and tests ftol
  // and gtol.
  std::optional<Stop> accept(double new_cost, double rho) {
    x_.swap(x_trial_);
    const double decrease = cost_ - new_cost;
    const double old_cost = cost_;
    cost_ = 0.5 * r_.squaredNorm();
    summary_.cost_history.push_back(cost_);
    ++summary_.iterations;
    evaluator_.scatter(x_);
    const double t = 2.0 * rho - 1.0;
    radius_ = std::min(options_.max_radius, radius_ / std::max(1.0 / 3.0, 1.0 - t * t * t));
    nu_ = 2.0;
    if (std::abs(decrease) <= options_.ftol * old_cost) {
      return Stop{TerminationReason::Ftol, "relative cost decrease below ftol"};
    }
    if (normal_.gradient().lpNorm<Eigen::Infinity>() <= options_.gtol) {
      return Stop{TerminationReason::Gtol, "gradient below gtol"};
    }
    return std::nullopt;
  }

  // A rejected step (bad rho, failed evaluation or factorization) shrinks the region.
  std::optional<Stop> reject() {
    ++summary_.num_rejected_steps;
    radius_ /= nu_;
    nu_ *= 2.0;
    if (radius_ < options_.min_radius) {
      return Stop{TerminationReason::XtolTooSmall,
                  "trust region radius below min_radius: no further decrease possible"};
    }
    return std::nullopt;
  }

  const SparseOptions& options_;
  const std::chrono::steady_clock::time_point clock_start_;
  SparseSummary summary_;
  Evaluator evaluator_;
  NormalEquations normal_;
  const std::unique_ptr<Cholesky> cholesky_;
  const int threads_;
  double cost_ = std::numeric_limits<double>::quiet_NaN();
  double radius_, nu_ = 2.0;
  // Storage kept over the iterations (H alone is nonzeros() doubles: tens of megabytes for
  // 100 000 poses): the trial point and residuals, the system at x while another is assembled.
  Eigen::VectorXd x_, x_trial_, r_, r_trial_, r_saved_;
  std::vector<double> damped_, h_saved_;
  Eigen::VectorXd g_saved_;
  Eigen::MatrixXd step_;
};

}  // namespace detail

// Minimises the Problem from the callers' values and writes the result back (always a point
// with a finite residual and Jacobian; the start itself when the start is bad).  Throws only for
// invalid options, or an empty problem.
inline SparseSummary solve_sparse(Problem& problem,
                                  const SparseOptions& options = SparseOptions()) {
  validate(options);
  liekit::detail::require(problem.num_residuals() > 0 && problem.tangent_dim() > 0,
                          "optim::lm_sparse", "the problem has no residuals or no free variables");
  return detail::SparseLm(problem, options).run();
}

}  // namespace liekit::optim

// What a solve reports: why it stopped and what it did, for the dense solver (Summary,
// optim/lm_dense.hpp) and the sparse one (SparseSummary, optim/lm_sparse.hpp).  A types-only
// header: it carries no solver code, so options structs and applications that store a summary
// include it, not a solver.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace liekit::optim {

// Why the solver stopped.  The first seven are lmder's info = 1..4, 6..8 and mean converged
// (6..8: the tolerance asked for is below what double precision can resolve, so the iterate is
// as good as it gets); MaxEvaluations is info = 5.
enum class TerminationReason {
  Ftol,              // actual and predicted relative reductions of |r|^2 both <= ftol
  Xtol,              // Delta <= xtol |D x|
  FtolAndXtol,       // both of the above
  Gtol,              // max_j |cos(r, column j of J)| <= gtol
  FtolTooSmall,      // as Ftol with eps for ftol
  XtolTooSmall,      // as Xtol with eps for xtol
  GtolTooSmall,      // as Gtol with eps for gtol
  MaxIterations,     // max_iterations accepted steps
  MaxEvaluations,    // max_evaluations residual evaluations
  UserFailure,       // evaluate() returned false at the initial point, or returned wrong sizes
  NonFiniteAtStart,  // NaN or Inf in r or J at the initial point
  NumericalFailure,  // the step came out non-finite (overflow in the linear algebra)
};

constexpr bool converged(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::Ftol:
    case TerminationReason::Xtol:
    case TerminationReason::FtolAndXtol:
    case TerminationReason::Gtol:
    case TerminationReason::FtolTooSmall:
    case TerminationReason::XtolTooSmall:
    case TerminationReason::GtolTooSmall:
      return true;
    default:
      return false;
  }
}

constexpr const char* to_string(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::Ftol:
      return "Ftol";
    case TerminationReason::Xtol:
      return "Xtol";
    case TerminationReason::FtolAndXtol:
      return "FtolAndXtol";
    case TerminationReason::Gtol:
      return "Gtol";
    case TerminationReason::FtolTooSmall:
      return "FtolTooSmall";
    case TerminationReason::XtolTooSmall:
      return "XtolTooSmall";
    case TerminationReason::GtolTooSmall:
      return "GtolTooSmall";
    case TerminationReason::MaxIterations:
      return "MaxIterations";
    case TerminationReason::MaxEvaluations:
      return "MaxEvaluations";
    case TerminationReason::UserFailure:
      return "UserFailure";
    case TerminationReason::NonFiniteAtStart:
      return "NonFiniteAtStart";
    case TerminationReason::NumericalFailure:
      return "NumericalFailure";
  }
  return "?";
}

struct Summary {
  TerminationReason termination = TerminationReason::UserFailure;
  std::string message;
  int iterations = 0;                // accepted steps
  int num_residual_evaluations = 0;  // lmder's nfev: x0 and every trial point
  int num_jacobian_evaluations = 0;  // lmder's njev: x0 and every point about to be accepted
  double initial_cost = std::numeric_limits<double>::quiet_NaN();  // 0.5 |r(x0)|^2
  double final_cost = std::numeric_limits<double>::quiet_NaN();    // 0.5 |r(x)|^2 at the result
  std::vector<double> cost_history;  // cost at x0 and after each accepted step
  double elapsed_seconds = 0.0;

  bool converged() const { return optim::converged(termination); }
};

struct SparseSummary : Summary {
  int num_rejected_steps = 0;         // steps with rho too small or a failed evaluation
  int num_failed_factorizations = 0;  // H + mu D not positive definite
  int num_factorizations = 0;
  int num_threads = 1;        // that evaluated and assembled (SparseOptions::min_blocks_per_thread)
  std::string linear_solver;  // the backend and ordering that ran (never "Auto")
};

namespace detail {

// Why a run stops, with the summary's message: what the solvers' steps return to end a run.
struct Stop {
  TerminationReason reason;
  const char* message;
};

}  // namespace detail

}  // namespace liekit::optim

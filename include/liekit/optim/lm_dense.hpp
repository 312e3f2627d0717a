// Dense Levenberg-Marquardt on a manifold: the trust-region algorithm of Moré (1978), "The
// Levenberg-Marquardt algorithm: implementation and theory", as implemented in MINPACK's lmder,
// lmpar and qrsolv (reference notes 17.2, (17.11)-(17.33) and Algorithm 2).
//
// Problem.  min_x 0.5 |r(x)|^2 with r : M -> R^m and x on a manifold with an n-dimensional
// tangent space.  The caller supplies r and J = dr/d(delta) at delta = 0 for x (+) delta (the
// right Jacobian of (17.12) for a Lie group, plain dr/dx for R^n), and the retraction (+).
// Each iteration linearises r(x (+) p) ~ r + J p and solves the trust-region problem (17.14)
//
//     min_p |r + J p|   subject to   |D p| <= Delta,
//
// exactly as lmder does: J P = Q R by Householder QR with column pivoting, the Levenberg-
// Marquardt parameter lambda from Moré's safeguarded Newton iteration on
// phi(lambda) = |D p(lambda)| - Delta (lmpar), each p(lambda) from the augmented system
// [R; sqrt(lambda) P^T D P] reduced by Givens rotations (qrsolv, (17.23)-(17.25)).  The step is
// taken as x (+) p.  Delta and lambda are updated from rho = actual / predicted reduction,
// (17.13), by lmder's rules; the tests ftol, xtol and gtol are lmder's.
//
// Scaling D (lmder mode 1): d_j = max over the Jacobians seen so far of |column j of J|; a column
// that is zero in the first Jacobian starts at d_j = 1.
//
// xtol on a manifold.  lmder stops when Delta <= xtol |D x|: the next step is then at most a
// relative xtol of the iterate.  A point of a manifold has no |D x|, so the problem may give
// `coordinates(x)`, a vector of n chart coordinates of x (x itself for R^n, log(x) for a Lie
// group); then |D x| := |D coordinates(x)| and the solver matches lmder on R^n.  Without it every
// tangent direction is taken to be of unit size, |D x| := |D 1| = sqrt(sum_j d_j^2), so xtol is
// a bound on the step relative to one unit (radian, metre) of each coordinate.  The same |D x|
// gives the initial radius Delta_0 = factor |D x| (factor itself when it is 0).
//
// Deviations from MINPACK, each for a reason given where it is coded:
//  - Eigen's ColPivHouseholderQR instead of qrfac (same pivoting rule: largest remaining column
//    norm), so the iterates agree with MINPACK's to rounding, not bit for bit;
//  - lmpar also applies Moré's safeguard when lambda rises above its upper bound (see lmpar);
//  - a residual that cannot be evaluated or is not finite at a trial point (and a Jacobian that
//    cannot be evaluated at a point about to be accepted) is a failed step with
//    |r(x (+) p)| = +inf, which lmder's update turns into Delta <- 0.1 min(Delta, 10 |D p|);
//  - evaluate() is asked for J at a trial point once the step passes rho >= 1e-4, before the
//    step is taken (r is computed again by that call); nfev counts as lmder's, njev exceeds
//    lmder's by one when the last accepted step also ends the run;
//  - J^T r for the gtol test is formed from J directly (same value as lmder's R^T Q^T r);
//  - max_iterations (accepted steps) in addition to lmder's maxfev; m < n is allowed (R padded).
// The trust-region update is lmder's, not the halving / doubling of the notes' Algorithm 1.
// Nothing in the iteration throws: validate() (called by solve()) throws std::invalid_argument
// for a malformed problem or options, and every failure inside the loop ends in a Summary.
// Exceptions thrown by the callbacks themselves are not caught.
//
// Code.  solve() runs detail::Lmder, whose member functions are lmder's steps (start, iterate,
// try_step, predict, check_jacobian, update_radius, accept, convergence); the kernels qrsolv and
// lmpar are free functions.  solve_dense() at the end runs the same on an optim::Problem.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>

#include "../detail/checks.hpp"
#include "evaluator.hpp"
#include "options.hpp"
#include "problem.hpp"
#include "summary.hpp"

namespace liekit::optim {

// The problem as callbacks, so that any State (a Lie group, a bundle of them, Eigen::VectorXd)
// can be solved without the solver knowing its type.
//
//   evaluate(x, r, J)  fills r (size num_residuals) and, when J is not null, the m x n
//                      Jacobian dr/d(delta) of r(x (+) delta) at delta = 0.  r arrives sized m
//                      and J sized m x n.  Returns false when r cannot be evaluated at x (a
//                      domain error): at a trial point that only rejects the step.
//   plus(x, delta)     x (+) delta for delta in the tangent space (size tangent_dim).
//   coordinates(x)     optional, n chart coordinates of x, used only for the scale |D x| of the
//                      xtol test and of Delta_0 (see the top of this file).
template <class State>
struct DenseProblem {
  int num_residuals = 0;
  int tangent_dim = 0;
  std::function<bool(const State& x, Eigen::VectorXd& r, Eigen::MatrixXd* J)> evaluate;
  std::function<State(const State& x, const Eigen::VectorXd& delta)> plus;
  std::function<Eigen::VectorXd(const State& x)> coordinates;
};

template <class State>
struct SolveResult {
  State x;
  Summary summary;
};

// Throws std::invalid_argument for sizes or options the solver cannot run with.
template <class State>
void validate(const DenseProblem<State>& problem, const std::type_identity_t<State>& x0,
              const Options& options) {
  using liekit::detail::require;
  require(problem.num_residuals > 0, "optim::lm_dense", "num_residuals must be positive");
  require(problem.tangent_dim > 0, "optim::lm_dense", "tangent_dim must be positive");
  require(static_cast<bool>(problem.evaluate), "optim::lm_dense", "evaluate is not set");
  require(static_cast<bool>(problem.plus), "optim::lm_dense", "plus is not set");
  require(options.ftol >= 0 && options.xtol >= 0 && options.gtol >= 0, "optim::lm_dense",
          "ftol, xtol and gtol must be >= 0, got ftol = ", options.ftol, ", xtol = ", options.xtol,
          ", gtol = ", options.gtol);
  require(options.initial_factor > 0 && std::isfinite(options.initial_factor), "optim::lm_dense",
          "initial_factor must be positive and finite");
  require(options.max_iterations >= 0, "optim::lm_dense", "max_iterations must be >= 0");
  if (problem.coordinates) {
    const Eigen::Index size = problem.coordinates(x0).size();
    require(size == problem.tangent_dim, "optim::lm_dense", "coordinates(x0) has size ", size,
            ", expected ", problem.tangent_dim);
  }
}

namespace detail {

// J P = Q R, with R padded to n x n (zero rows) when m < n, and the first n components of Q^T r.
struct QrFactors {
  Eigen::MatrixXd R;     // n x n upper triangular, |R_jj| non-increasing (pivoting)
  Eigen::VectorXi perm;  // column j of J P is column perm(j) of J (MINPACK's ipvt)
  Eigen::VectorXd qtr;   // (Q^T r)(0:n)
  Eigen::Index rank = 0;
};

inline QrFactors factorize(const Eigen::MatrixXd& J, const Eigen::VectorXd& r) {
  const Eigen::Index m = J.rows(), n = J.cols(), k = std::min(m, n);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J);
  QrFactors f;
  f.R = Eigen::MatrixXd::Zero(n, n);
  f.R.topRows(k) = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  f.perm = qr.colsPermutation().indices();
  Eigen::VectorXd qtr = r;
  qtr.applyOnTheLeft(qr.householderQ().transpose());
  f.qtr = Eigen::VectorXd::Zero(n);
  f.qtr.head(k) = qtr.head(k);
  // lmpar's Gauss-Newton step uses the leading block of R with nonzero pivots (MINPACK's test
  // R_jj == 0), with no tolerance: a rank-deficient J usually leaves rounding-size pivots, the
  // Gauss-Newton step is then huge, phi(0) > 0, and lmpar's lambda > 0 iterations, which use all
  // of R through qrsolv, give the step.  A tolerance would cut the rank of badly scaled or nearly
  // rank-deficient Jacobians that lmder solves (docs/optim.md, "Rank of R").
  f.rank = 0;
  while (f.rank < k && f.R(f.rank, f.rank) != 0) ++f.rank;
  return f;
}

// Givens rotation [c s; -s c] with -s a + c b = 0 (it rotates b into a), computed as in
// MINPACK's qrsolv to avoid overflow: the larger of |a|, |b| divides.
inline void givens(double a, double b, double& c, double& s) {
  if (std::abs(a) >= std::abs(b)) {
    const double t = b / a;
    c = 0.5 / std::sqrt(0.25 + 0.25 * t * t);
    s = c * t;
  } else {
    const double ct = a / b;
    s = 0.5 / std::sqrt(0.25 + 0.25 * ct * ct);
    c = s * ct;
  }
}

// qrsolv: the least-squares solution x of  J x = r,  diag(d) x = 0  (notes (17.22)-(17.25) with
// d = sqrt(lambda) D), given J P = Q R and qtr = (Q^T r)(0:n).  With z = P^T x the system is
// [R; P^T diag(d) P] z = [Q^T r; 0]; the n rows of the diagonal block are rotated into R one at
// a time (n (n + 1) / 2 Givens rotations at most), giving S upper triangular with
// P^T (J^T J + diag(d)^2) P = S^T S, then S z = (rotated Q^T r).  If S is singular (d has zeros
// where R is rank-deficient) the trailing components of z are set to zero, as in MINPACK.
inline void qrsolv(const QrFactors& f, const Eigen::VectorXd& d, Eigen::VectorXd& x,
                   Eigen::MatrixXd& S) {
  const Eigen::Index n = f.R.cols();
  S = f.R.triangularView<Eigen::Upper>();
  Eigen::VectorXd w = f.qtr;
  Eigen::VectorXd row(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    // Row j of P^T diag(d) P has its only nonzero, d(perm(j)), in column j.
    const double dj = d(f.perm(j));
    if (dj == 0) continue;
    row.tail(n - j).setZero();
    row(j) = dj;
    // The right-hand side of the new row is 0; the rotations mix it with w(k), and its final
    // value is the (discarded) residual of that row.
    double qtbpj = 0.0;
    for (Eigen::Index k = j; k < n; ++k) {
      if (row(k) == 0) continue;
      double c = 0.0, s = 0.0;
      givens(S(k, k), row(k), c, s);
      S(k, k) = c * S(k, k) + s * row(k);
      const double wk = c * w(k) + s * qtbpj;
      qtbpj = -s * w(k) + c * qtbpj;
      w(k) = wk;
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const double ski = c * S(k, i) + s * row(i);
        row(i) = -s * S(k, i) + c * row(i);
        S(k, i) = ski;
      }
    }
  }
  Eigen::Index nsing = 0;
  while (nsing < n && S(nsing, nsing) != 0) ++nsing;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  if (nsing > 0) {
    z.head(nsing) =
        S.topLeftCorner(nsing, nsing).triangularView<Eigen::Upper>().solve(w.head(nsing));
  }
  x.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) x(f.perm(j)) = z(j);
}

// a = P^T D (D x) / |D x|, the vector whose S^-T image gives phi'(lambda), notes (17.33).
inline Eigen::VectorXd phi_derivative_rhs(const QrFactors& f, const Eigen::VectorXd& diag,
                                          const Eigen::VectorXd& dx, double dxnorm) {
  const Eigen::Index n = diag.size();
  Eigen::VectorXd a(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index l = f.perm(j);
    a(j) = diag(l) * (dx(l) / dxnorm);
  }
  return a;
}

// lmpar: the Levenberg-Marquardt parameter lambda >= 0 for radius Delta (notes 17.2.3 and
// Algorithm 2; Moré 1978).  On return x solves J x = r, sqrt(lambda) D x = 0 in the least-squares
// sense (the step is p = -x) and either lambda = 0 and |D x| <= 1.1 Delta, or lambda > 0 and
// | |D x| - Delta | <= 0.1 Delta (or the 10 iterations MINPACK allows are used up).
//
// phi(lambda) = |D x(lambda)| - Delta is convex and strictly decreasing.  Each iterate is Moré's
// Newton step on the rational model a / (b + lambda) - Delta of phi, the notes' (17.28) and
// Algorithm 2 line 13: lambda_{k+1} = lambda_k - ((phi + Delta) / Delta) (phi / phi'), kept in
// the bracket [l, u] of the root.  The bracket is updated as in MINPACK: u <- lambda when
// phi < 0, l <- lambda when phi > 0, not by the sharper Newton bound l <- max(l, lambda -
// phi / phi') of Moré's paper and the notes' line 11, so that the iterates are lmder's (the
// bound buys nothing on the MGH problems: docs/optim.md).  lambda_0 is the previous call's
// lambda clamped to [l_0, u_0], or
// |(J D^-1)^T r| / |D x_GN| when that is 0 (MINPACK).  Moré's safeguard max(0.001 u, sqrt(l u))
// (printed sqrt(l) u in the notes' Algorithm 2 lines 4 and 6: a typo) replaces a lambda that is
// 0 or above u.  MINPACK only has the first case (as max(dwarf, 0.001 u)); the second is a guard
// that never fires on the MGH problems.  The stopping test is lmpar's, with its exit when l = 0
// (rank-deficient J) and a negative phi stops decreasing: the step is then strictly inside the
// region and cannot be brought to its boundary.  The notes' "Result: phi(lambda) <= 0.1" means
// |phi| <= 0.1 Delta.
inline double lmpar(const QrFactors& f, const Eigen::VectorXd& diag, double delta, double par,
                    Eigen::VectorXd& x) {
  const Eigen::Index n = f.R.cols();
  const double dwarf = std::numeric_limits<double>::min();
  const auto R = f.R.triangularView<Eigen::Upper>();

  // Gauss-Newton direction (lambda = 0): x = P R^-1 Q^T r on the numerical range of J.
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  if (f.rank > 0) {
    z.head(f.rank) =
        f.R.topLeftCorner(f.rank, f.rank).triangularView<Eigen::Upper>().solve(f.qtr.head(f.rank));
  }
  x.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) x(f.perm(j)) = z(j);
  Eigen::VectorXd dx = diag.cwiseProduct(x);
  double dxnorm = dx.stableNorm();
  double fp = dxnorm - delta;
  // phi(0) <= 0.1 Delta: the Gauss-Newton step is (nearly) inside the region; lambda = 0.
  if (fp <= 0.1 * delta) return 0.0;

  // Lower bound l_0 = -phi(0) / phi'(0) when J has full rank, else 0 (Algorithm 2, line 2).
  // With J^T J = P R^T R P^T, phi'(0) = -|D x| |R^-T a|^2 (notes (17.33) at lambda = 0).
  double parl = 0.0;
  if (f.rank == n) {
    const Eigen::VectorXd w = R.transpose().solve(phi_derivative_rhs(f, diag, dx, dxnorm));
    parl = fp / delta / w.squaredNorm();
  }
  // Upper bound u_0 = |(J D^-1)^T r| / Delta (line 3), with J^T r = P R^T Q^T r.
  Eigen::VectorXd g = R.transpose() * f.qtr;
  for (Eigen::Index j = 0; j < n; ++j) g(j) /= diag(f.perm(j));
  const double gnorm = g.stableNorm();
  double paru = gnorm / delta;
  if (paru == 0) paru = dwarf / std::min(delta, 0.1);

  par = std::min(std::max(par, parl), paru);  // not std::clamp: rounding may give l > u
  if (par == 0) par = gnorm / dxnorm;

  Eigen::MatrixXd S;
  for (int iter = 1;; ++iter) {
    if (par == 0 || par > paru) par = std::max(0.001 * paru, std::sqrt(parl * paru));
    par = std::max(par, dwarf);
    qrsolv(f, std::sqrt(par) * diag, x, S);
    dx = diag.cwiseProduct(x);
    dxnorm = dx.stableNorm();
    const double fp_previous = fp;
    fp = dxnorm - delta;
    if (std::abs(fp) <= 0.1 * delta || (parl == 0 && fp <= fp_previous && fp_previous < 0) ||
        iter == 10) {
      break;
    }
    // phi'(lambda) = -|D x| |S^-T a|^2 with S from qrsolv (notes (17.32)-(17.33)), so the
    // correction of (17.28) is phi / (Delta |S^-T a|^2).
    const double wnorm2 = S.triangularView<Eigen::Upper>()
                              .transpose()
                              .solve(phi_derivative_rhs(f, diag, dx, dxnorm))
                              .squaredNorm();
    const double parc = fp / (delta * wnorm2);
    if (fp > 0) parl = std::max(parl, par);
    if (fp < 0) paru = std::min(paru, par);
    par = std::max(parl, par + parc);
  }
  return par;
}

enum class EvalStatus { Ok, Failed, NonFinite, WrongSize };

// r (and J when not null) at x, with the sizes and the finiteness checked.
template <class State>
EvalStatus evaluate_checked(const DenseProblem<State>& problem, const State& x, Eigen::VectorXd& r,
                            Eigen::MatrixXd* J) {
  const Eigen::Index m = problem.num_residuals, n = problem.tangent_dim;
  r.resize(m);
  if (J != nullptr) J->resize(m, n);
  if (!problem.evaluate(x, r, J)) return EvalStatus::Failed;
  if (r.size() != m || (J != nullptr && (J->rows() != m || J->cols() != n))) {
    return EvalStatus::WrongSize;
  }
  if (!r.allFinite() || (J != nullptr && !J->allFinite())) return EvalStatus::NonFinite;
  return EvalStatus::Ok;
}

// A trial step p from x as lmder measures it.  The reductions are those of (17.13) divided by
// |r|^2, so that nothing of size |r|^2 is subtracted.
struct TrialStep {
  double pnorm = 0.0;   // |D p|
  double fnorm1 = 0.0;  // |r(x (+) p)|; +inf where r (or J, for a step about to be accepted) fails
  double actred = 0.0;  // 1 - |r(x (+) p)|^2 / |r|^2, or -1 when |r| grew tenfold or more
  double prered = 0.0;  // (|J p|^2 + 2 lambda |D p|^2) / |r|^2, what the linear model predicts
  double dirder = 0.0;  // r^T J p / |r|^2, the slope of 0.5 |r + t J p|^2 / |r|^2 at t = 0
  double ratio = 0.0;   // rho = actred / prered
};

// One run of lmder from x0: the outer iteration takes one accepted step per pass, the inner
// one tries steps from the current x, shrinking Delta, until one is accepted.
template <class State>
class Lmder {
 public:
  Lmder(const DenseProblem<State>& problem, const Options& options, const State& x0)
      : problem_(problem),
        options_(options),
        clock_start_(std::chrono::steady_clock::now()),
        max_evaluations_(options.max_evaluations > 0
                             ? options.max_evaluations
                             : 100 * (static_cast<int>(problem.tangent_dim) + 1)),
        result_{x0, Summary()},
        diag_(problem.tangent_dim) {}

  SolveResult<State> run() {
    if (const std::optional<Stop> stop = start()) return finish(*stop);
    for (;;) {
      if (const std::optional<Stop> stop = iterate()) return finish(*stop);
    }
  }

 private:
  static constexpr double kAcceptRatio = 1e-4;  // lmder accepts a step with rho >= 1e-4

  State& x() { return result_.x; }
  Summary& summary() { return result_.summary; }

  SolveResult<State> finish(const Stop& stop) {
    summary().termination = stop.reason;
    summary().message = stop.message;
    summary().final_cost = 0.5 * fnorm_ * fnorm_;
    summary().elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start_).count();
    return std::move(result_);
  }

  // r and J at x0; a failure there ends the run with x = x0.
  std::optional<Stop> start() {
    const EvalStatus status = evaluate_checked(problem_, x(), r_, &J_);
    summary().num_residual_evaluations = 1;
    summary().num_jacobian_evaluations = 1;
    switch (status) {
      case EvalStatus::Failed:
        return Stop{TerminationReason::UserFailure, "evaluate() failed at the initial point"};
      case EvalStatus::WrongSize:
        return Stop{TerminationReason::UserFailure,
                    "evaluate() returned r or J of the wrong size at the initial point"};
      case EvalStatus::NonFinite:
        return Stop{TerminationReason::NonFiniteAtStart,
                    r_.allFinite() ? "non-finite Jacobian at the initial point"
                                   : "non-finite residual at the initial point"};
      case EvalStatus::Ok:
        break;
    }
    fnorm_ = r_.stableNorm();
    summary().initial_cost = 0.5 * fnorm_ * fnorm_;
    summary().cost_history.push_back(summary().initial_cost);
    return std::nullopt;
  }

  // One outer iteration: the tests at x, then trial steps until one is accepted (nullopt) or
  // the run stops.  r and J are valid at x.
  std::optional<Stop> iterate() {
    const Eigen::VectorXd acnorm = column_norms();
    if (first_step_) initial_scaling(acnorm);
    const QrFactors qr = factorize(J_, r_);
    gnorm_ = gradient_cosine(acnorm);
    if (gnorm_ <= options_.gtol) {
      return Stop{TerminationReason::Gtol, "r is orthogonal to the columns of J within gtol"};
    }
    if (summary().iterations >= options_.max_iterations) {
      return Stop{TerminationReason::MaxIterations, "max_iterations accepted steps"};
    }
    diag_ = diag_.cwiseMax(acnorm);  // lmder mode 1
    for (;;) {
      std::optional<State> x_trial;
      TrialStep step;
      if (const std::optional<Stop> stop = try_step(qr, x_trial, step)) return stop;
      update_radius(step);
      const bool accepted = step.ratio >= kAcceptRatio;
      if (accepted) accept(std::move(*x_trial), step);
      if (const std::optional<Stop> stop = convergence(step)) return stop;
      if (accepted) return std::nullopt;
    }
  }

  Eigen::VectorXd column_norms() const {
    Eigen::VectorXd acnorm(J_.cols());
    for (Eigen::Index j = 0; j < J_.cols(); ++j) acnorm(j) = J_.col(j).stableNorm();
    return acnorm;
  }

  // lmder's first iteration: D from the column norms of J (1 for a zero column) and
  // Delta_0 = factor |D x0|, or factor when that is 0.
  void initial_scaling(const Eigen::VectorXd& acnorm) {
    for (Eigen::Index j = 0; j < acnorm.size(); ++j) diag_(j) = acnorm(j) == 0 ? 1.0 : acnorm(j);
    xnorm_ = scaled_state_norm(x());
    delta_ = options_.initial_factor * xnorm_;
    if (delta_ == 0) delta_ = options_.initial_factor;
  }

  // |D x| for the xtol test and Delta_0 (see the top of the file).
  double scaled_state_norm(const State& xs) const {
    if (problem_.coordinates) return diag_.cwiseProduct(problem_.coordinates(xs)).stableNorm();
    return diag_.stableNorm();
  }

  // For gtol: the largest |cos| between r and a column of J.
  double gradient_cosine(const Eigen::VectorXd& acnorm) const {
    double gnorm = 0.0;
    if (fnorm_ == 0) return gnorm;
    const Eigen::VectorXd g = J_.transpose() * r_;
    for (Eigen::Index j = 0; j < g.size(); ++j) {
      if (acnorm(j) != 0) gnorm = std::max(gnorm, std::abs(g(j)) / (acnorm(j) * fnorm_));
    }
    return gnorm;
  }

  // lmpar's step for the current Delta, its trial point and how it measures up.
  std::optional<Stop> try_step(const QrFactors& qr, std::optional<State>& x_trial,
                               TrialStep& step) {
    par_ = lmpar(qr, diag_, delta_, par_, x_solve_);
    p_ = -x_solve_;
    if (!p_.allFinite()) {
      return Stop{TerminationReason::NumericalFailure, "non-finite step from lmpar"};
    }
    step.pnorm = diag_.cwiseProduct(p_).stableNorm();
    // The first radius factor |D x0| is only a guess of the problem's scale; shrink it to the
    // first step (lmder).
    if (first_step_) delta_ = std::min(delta_, step.pnorm);

    x_trial.emplace(problem_.plus(x(), p_));
    ++summary().num_residual_evaluations;
    const EvalStatus status = evaluate_checked(problem_, *x_trial, r_trial_, nullptr);
    if (status == EvalStatus::WrongSize) {
      return Stop{TerminationReason::UserFailure, "evaluate() returned r of the wrong size"};
    }
    // A point where r cannot be evaluated is infinitely bad: lmder's update then shrinks
    // Delta by 10 (notes, Algorithm 1: the step is rejected).
    step.fnorm1 =
        status == EvalStatus::Ok ? r_trial_.stableNorm() : std::numeric_limits<double>::infinity();
    predict(qr, step);
    if (step.ratio >= kAcceptRatio) return check_jacobian(*x_trial, step);
    return std::nullopt;
  }

  // The reductions of the step, actual and predicted, and their ratio rho.
  void predict(const QrFactors& qr, TrialStep& step) const {
    const Eigen::Index n = p_.size();
    step.actred = actual_reduction(step.fnorm1);
    Eigen::VectorXd ptp(n);  // P^T p
    for (Eigen::Index j = 0; j < n; ++j) ptp(j) = p_(qr.perm(j));
    const double temp1 = (qr.R.triangularView<Eigen::Upper>() * ptp).stableNorm() / fnorm_;
    const double temp2 = std::sqrt(par_) * step.pnorm / fnorm_;
    step.prered = temp1 * temp1 + 2.0 * temp2 * temp2;
    step.dirder = -(temp1 * temp1 + temp2 * temp2);  // from the normal equations
    step.ratio = step.prered != 0 ? step.actred / step.prered : 0.0;
  }

  double actual_reduction(double fnorm1) const {
    if (0.1 * fnorm1 < fnorm_) return 1.0 - (fnorm1 / fnorm_) * (fnorm1 / fnorm_);
    return -1.0;
  }

  // A step about to be accepted needs a usable Jacobian at x (+) p; without one the point is
  // treated like one where r fails.
  std::optional<Stop> check_jacobian(const State& x_trial, TrialStep& step) {
    ++summary().num_jacobian_evaluations;
    const EvalStatus status = evaluate_checked(problem_, x_trial, r_check_, &J_trial_);
    if (status == EvalStatus::WrongSize) {
      return Stop{TerminationReason::UserFailure, "evaluate() returned r or J of the wrong size"};
    }
    if (status != EvalStatus::Ok) {
      step.fnorm1 = std::numeric_limits<double>::infinity();
      step.actred = actual_reduction(step.fnorm1);
      step.ratio = step.prered != 0 ? step.actred / step.prered : 0.0;
    }
    return std::nullopt;
  }

  // lmder's trust-region update of Delta and lambda.
  void update_radius(const TrialStep& step) {
    if (step.ratio > 0.25) {
      if (par_ == 0 || step.ratio >= 0.75) {
        delta_ = step.pnorm / 0.5;
        par_ = 0.5 * par_;
      }
      return;
    }
    // Shrink by 0.5 if r decreased, else by the minimiser of the quadratic through |r|^2, its
    // slope dirder along p and |r(x (+) p)|^2; never by less than 0.1.  A failed point
    // (fnorm1 = inf) gets 0.1.
    double temp = step.actred >= 0 ? 0.5 : 0.5 * step.dirder / (step.dirder + 0.5 * step.actred);
    if (0.1 * step.fnorm1 >= fnorm_ || temp < 0.1) temp = 0.1;
    delta_ = temp * std::min(delta_, step.pnorm / 0.1);
    par_ = par_ / temp;
  }

  void accept(State&& x_trial, const TrialStep& step) {
    x() = std::move(x_trial);
    r_.swap(r_trial_);
    J_.swap(J_trial_);
    fnorm_ = step.fnorm1;
    xnorm_ = scaled_state_norm(x());
    first_step_ = false;
    ++summary().iterations;
    summary().cost_history.push_back(0.5 * fnorm_ * fnorm_);
  }

  // lmder's tests after a trial step: relative reduction of |r|^2 actually and as predicted
  // (0.5 rho <= 1 rejects a reduction much larger than predicted), the radius relative to
  // |D x|, then the stringent ones (info 5..8; the later take precedence, as there).
  std::optional<Stop> convergence(const TrialStep& step) {
    const double eps = std::numeric_limits<double>::epsilon();
    const bool ftol_met = std::abs(step.actred) <= options_.ftol && step.prered <= options_.ftol &&
                          0.5 * step.ratio <= 1.0;
    const bool xtol_met = delta_ <= options_.xtol * xnorm_;
    if (ftol_met && xtol_met) {
      return Stop{TerminationReason::FtolAndXtol, "relative reduction and step within tol"};
    }
    if (ftol_met) return Stop{TerminationReason::Ftol, "relative reduction within ftol"};
    if (xtol_met) return Stop{TerminationReason::Xtol, "relative step within xtol"};
    if (gnorm_ <= eps) {
      return Stop{TerminationReason::GtolTooSmall, "gtol below machine precision"};
    }
    if (delta_ <= eps * xnorm_) {
      return Stop{TerminationReason::XtolTooSmall, "xtol below machine precision"};
    }
    if (std::abs(step.actred) <= eps && step.prered <= eps && 0.5 * step.ratio <= 1.0) {
      return Stop{TerminationReason::FtolTooSmall, "ftol below machine precision"};
    }
    if (summary().num_residual_evaluations >= max_evaluations_) {
      return Stop{TerminationReason::MaxEvaluations, "max_evaluations residual evaluations"};
    }
    return std::nullopt;
  }

  const DenseProblem<State>& problem_;
  const Options& options_;
  const std::chrono::steady_clock::time_point clock_start_;
  const int max_evaluations_;
  SolveResult<State> result_;
  Eigen::VectorXd r_, r_trial_, r_check_;
  Eigen::MatrixXd J_, J_trial_;
  Eigen::VectorXd diag_, x_solve_, p_;
  double fnorm_ = std::numeric_limits<double>::quiet_NaN();  // |r(x)|
  double gnorm_ = 0.0;                                       // gradient_cosine at x
  double par_ = 0.0, delta_ = 0.0, xnorm_ = 0.0;             // lambda, Delta, |D x|
  bool first_step_ = true;  // lmder's iter == 1: no step accepted yet
};

}  // namespace detail

// Minimises 0.5 |r(x)|^2 from x0 (lmder, Moré 1978).  Throws only from validate(); every other
// outcome, including a failure at x0 (then x = x0), is reported in the Summary.  The returned
// state is x0 or a point that was accepted with a finite residual and Jacobian.
template <class State>
SolveResult<State> solve(const DenseProblem<State>& problem, const std::type_identity_t<State>& x0,
                         const Options& options = Options()) {
  validate(problem, x0, options);
  return detail::Lmder<State>(problem, options, x0).run();
}

// The dense solver on a Problem (optim/problem.hpp): the xtol test measures x in the chart
// log(x) of each variable.  The solution is written to the callers' storage unless the solve
// failed at the start.
inline Summary solve_dense(Problem& problem, const Options& options = Options()) {
  Evaluator evaluator(problem);
  DenseProblem<Eigen::VectorXd> dense;
  dense.num_residuals = evaluator.num_residuals();
  dense.tangent_dim = evaluator.tangent_dim();
  dense.evaluate = [&evaluator](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    return evaluator.evaluate_dense(x, r, J);
  };
  dense.plus = [&evaluator](const Eigen::VectorXd& x, const Eigen::VectorXd& d) {
    return evaluator.plus(x, d);
  };
  dense.coordinates = [&evaluator](const Eigen::VectorXd& x) { return evaluator.coordinates(x); };
  SolveResult<Eigen::VectorXd> result = solve(dense, evaluator.gather(), options);
  evaluator.scatter(result.x);
  return std::move(result.summary);
}

}  // namespace liekit::optim

// Sparse convex quadratic programming by ADMM, after OSQP (Stellato, Banjac, Goulart, Bemporad,
// Boyd, "OSQP: an operator splitting solver for quadratic programs", Math. Prog. Comp. 2020;
// "[S] sec. N" below):
//
//   minimize 1/2 x'Px + q'x   subject to  l <= Ax <= u
//
// P (n x n) symmetric positive semidefinite, passed as the full symmetric matrix of which only
// the upper triangle (row <= col) is read (an upper-triangular P works the same); A is m x n;
// bounds may be +-infinity (|bound| >= 1e20 counts as infinite); rows with l == u exactly are
// equalities, rows with both bounds infinite are free.
//
// Each iteration solves the quasi-definite KKT system [S] (24)
//   [P + sigma I   A'           ] [x~]   [sigma x^k - q      ]
//   [A             -diag(1/rho) ] [nu] = [z^k - diag(1/rho) y^k]
// by one SimplicialLDLT factorization, reused until rho changes, then relaxes and projects:
//   z~ = z^k + (nu - y^k)/rho,  x^{k+1} = alpha x~ + (1 - alpha) x^k,
//   z^{k+1} = Proj_[l,u](alpha z~ + (1 - alpha) z^k + y^k/rho),
//   y^{k+1} = y^k + rho (alpha z~ + (1 - alpha) z^k - z^{k+1}).
// Sign convention: the Lagrangian is f + y'(Ax - z), so y_i > 0 where the upper bound is active
// and y_i < 0 where the lower one is; stationarity reads Px + q + A'y = 0.
//
// Allocation: setup() allocates; the updates, solve(), a change of rho and polishing do not.
// (Eigen's SimplicialLDLT::factorize() builds the permuted matrix anew each time; here it is kept
// and refilled in place. Its work space is on the stack for KKT systems up to 16384 rows,
// Eigen's stack allocation limit.)
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace liekit::optim {

enum class QpStatus {
  Solved,
  MaxIterations,
  TimeLimit,
  PrimalInfeasible,
  DualInfeasible,
  InvalidInput
};

inline const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::Solved:
      return "solved";
    case QpStatus::MaxIterations:
      return "maximum iterations reached";
    case QpStatus::TimeLimit:
      return "time limit reached";
    case QpStatus::PrimalInfeasible:
      return "primal infeasible";
    case QpStatus::DualInfeasible:
      return "dual infeasible";
    case QpStatus::InvalidInput:
      return "invalid input";
  }
  return "unknown";
}

struct QpSettings {
  double rho = 0.1, sigma = 1e-6, alpha = 1.6;
  double eps_abs = 1e-4, eps_rel = 1e-4, eps_prim_inf = 1e-5, eps_dual_inf = 1e-5;
  int max_iter = 4000;
  int check_termination = 10;   // check residuals every this many iterations (0: at max_iter only)
  bool adaptive_rho = true;     // OSQP's rule, refactorizes when rho changes by > 5x
  int scaling_iterations = 10;  // modified Ruiz equilibration; 0 = none
  bool polish = true;     // active set from y, reduced KKT solve + refinement; kept if it improves
  double time_limit = 0;  // seconds of solve() (not setup), 0 = none (std::chrono::steady_clock)
  int adaptive_rho_interval = 50;  // iterations between rho estimates; best a multiple of the above
  double polish_delta = 1e-6;      // regularization of the reduced KKT matrix
  int polish_refine_iter = 25;  // at most this many refinement steps (stops once they stop helping)
  bool check_convexity = true;  // one more factorization (of P + sigma I) to reject a non-PSD P
  // update_matrices() keeps the scaling of setup(), as OSQP does (Ruiz costs about as much as a
  // factorization); true recomputes it for the new values.
  bool rescale_on_update = false;
};

struct QpInfo {
  QpStatus status = QpStatus::InvalidInput;
  int iterations = 0;
  int factorizations = 0;  // of the ADMM KKT matrix since setup() (polishing's are not counted)
  double primal_residual = 0, dual_residual = 0;  // unscaled, infinity norms
  double objective = 0;  // +inf if primal infeasible, -inf if dual infeasible
  double rho = 0;
  bool polished = false;
};

// Usage: setup() once, then per control step update_vectors()/update_matrices() and solve();
// the previous solution is the next start. setup() and the updates return Solved for "accepted"
// (the enum has no plain OK). Nothing throws; bad input returns InvalidInput with a
// message in last_error(), and solve() keeps returning InvalidInput until the offending call is
// repeated with good data (or setup() succeeds).
//
// Results (x, y, z) are always finite: the solution when Solved; the last iterate for
// MaxIterations, TimeLimit and the infeasible statuses (after which the next solve starts cold);
// zeros for InvalidInput.
class QpSolver {
 public:
  using SpMat = Eigen::SparseMatrix<double>;  // column-major

  // Validates (sizes, finite P/q/A entries, l <= u, no NaN bounds, no l = +inf or u = -inf, the
  // settings), scales, analyzes the KKT pattern once and factors. P is checked positive
  // semidefinite (up to sigma, on the scaled P) by the inertia of an LDL' factorization.
  QpStatus setup(const SpMat& P, const Eigen::VectorXd& q, const SpMat& A, const Eigen::VectorXd& l,
                 const Eigen::VectorXd& u, const QpSettings& settings = {});

  // New vectors, same sizes: no refactorization, unless a row changes type (inequality, equality,
  // free), which changes its rho.
  QpStatus update_vectors(const Eigen::VectorXd& q, const Eigen::VectorXd& l,
                          const Eigen::VectorXd& u);

  // New values for P (upper triangle read) and A whose structural entries are a subset of the
  // patterns given to setup(); missing entries count as zero. Recomputes the scaling and refactors
  // numerically, reusing the symbolic analysis. InvalidInput if an entry lies outside the pattern.
  QpStatus update_matrices(const SpMat& P, const SpMat& A);

  // Settings for the next solves, e.g. a new time_limit per control step. rho, sigma and
  // scaling_iterations keep their setup() values (they need a new factorization or scaling).
  // Invalid settings: InvalidInput, the previous settings stay in force.
  QpStatus update_settings(const QpSettings& settings);

  // Start of the next solve (unscaled x and y); z starts at Proj(Ax). Wrong sizes or non-finite
  // entries are ignored (with a note in last_error()).
  void warm_start(const Eigen::VectorXd& x, const Eigen::VectorXd& y);

  const QpInfo& solve();

  const QpInfo& info() const { return info_; }
  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::VectorXd& y() const { return y_; }
  const Eigen::VectorXd& z() const { return z_; }
  // Primal infeasible: delta_y with ||delta_y||inf = 1, A'dy ~ 0, u'max(dy,0) + l'min(dy,0) < 0.
  // Dual infeasible: delta_x with ||delta_x||inf = 1, P dx ~ 0, q'dx < 0, A dx in the recession
  // cone of [l, u]. Empty otherwise.
  const Eigen::VectorXd& certificate() const { return cert_; }
  const std::string& last_error() const { return error_; }

 private:
  using Clock = std::chrono::steady_clock;
  // SimplicialLDLT with the numeric factorization of a matrix already permuted by its ordering,
  // so that the permuted copy factorize() would build can be kept and refilled, and D by
  // reference (vectorD() returns a copy).
  class Ldlt : public Eigen::SimplicialLDLT<SpMat, Eigen::Upper, Eigen::AMDOrdering<int>> {
   public:
    void factorize_permuted(const SpMat& permuted) {
      this->template factorize_preordered<true>(permuted);
    }
    const Eigen::VectorXd& diagonal() const { return this->m_diag; }
  };
  using Vec = Eigen::VectorXd;
  enum class KktKind { Admm, PsdCheck, Polish };
  enum RowType { Inequality = 0, Equality = 1, Free = 2 };

  // Residuals of a scaled iterate: unscaled (for termination) and scaled (for rho), inf norms.
  struct Residuals {
    double prim = 0, dual = 0, prim_norm = 0, dual_norm = 0;
    double prim_s = 0, dual_s = 0, prim_norm_s = 0, dual_norm_s = 0;
  };

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kBigBound = 1e20;
  static constexpr double kRhoMin = 1e-6, kRhoMax = 1e6, kEqualityRhoFactor = 1e3;
  static constexpr double kMinScaling = 1e-4, kMaxScaling = 1e4;
  static constexpr double kDivisionTol = 1e-30;

  static double inf_norm(const Vec& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
  static double limit_scaling(double v) {
    return v < kMinScaling ? 1.0 : (v > kMaxScaling ? kMaxScaling : v);
  }
  static double normalize_bound(double b) {
    return b >= kBigBound ? kInf : (b <= -kBigBound ? -kInf : b);
  }

  QpStatus fail(std::string message);
  bool check_settings(const QpSettings& s);
  bool check_vectors(const Vec& q, const Vec& l, const Vec& u);
  bool check_matrices(const SpMat& P, const SpMat& A, bool against_pattern);
  void store_vectors(const Vec& q, const Vec& l, const Vec& u);
  void build_kkt_pattern();
  bool build_permuted_kkt();  // false if kkt_ and aux_ are not ordered alike
  void scale_data();
  void apply_scaling();  // the current D, E, c on p0_, a0_ and the vectors
  void scale_vectors();
  bool update_rho_vector();  // returns whether a row changed type
  void write_kkt(KktKind kind);
  bool factor(Ldlt& f, Vec& d_inv);
  bool factor_matrices();  // PSD check + ADMM factorization, with messages
  void kkt_solve(const Ldlt& f, const Vec& d_inv, const Vec& b, Vec& out);
  void compute_residuals(const Vec& x, const Vec& z, const Vec& y, Residuals& r);
  bool converged(const Residuals& r) const;
  bool primal_infeasible();
  bool dual_infeasible();
  bool adapt_rho(const Residuals& r);  // false if the refactorization failed
  bool polish(Residuals& r);
  void to_unscaled();
  void reset_iterates();
  // The steps of solve().
  struct Checks {
    bool termination = false, rho_update = false, timeout = false;
  };
  Checks checks_at(int k, Clock::time_point start) const;
  void admm_step();
  std::optional<QpStatus> termination(const Residuals& r);
  const QpInfo& fail_run(const std::string& message, int iterations);
  const QpInfo& finish(QpStatus status, int iterations, Residuals& r);

  int n_ = 0, m_ = 0;
  QpSettings set_;
  bool setup_ok_ = false, vectors_ok_ = false, matrices_ok_ = false;
  int factorizations_ = 0;

  // Data: patterns fixed at setup; *0_ unscaled, the rest scaled.
  SpMat P_, A_;  // P_ holds the upper triangle only
  Vec p0_, a0_, q0_, l0_, u0_;
  Vec q_, l_, u_;
  Vec D_, D_inv_, E_, E_inv_, d_tmp_, e_tmp_;
  double c_ = 1, c_inv_ = 1;
  double rho_ = 0.1;
  Vec rho_vec_, rho_inv_;
  std::vector<int> row_type_;

  // KKT (upper triangle) and where each data entry sits in its values.
  SpMat K_;
  std::vector<int> k_p_, k_a_, k_diag_x_, k_diag_y_;
  Ldlt kkt_, aux_;  // aux_: the PSD check and polishing, same pattern and ordering
  Vec kkt_d_inv_, aux_d_inv_;
  SpMat K_perm_;                // P K P' (upper triangle), as SimplicialLDLT::factorize() builds it
  std::vector<int> perm_from_;  // the position in K_'s values of each of its entries

  // Scaled iterates and work vectors, all sized at setup.
  Vec xs_, zs_, ys_, x_prev_, y_prev_, rhs_, sol_, work_, Ax_, Px_, Aty_, wn_, wm_;
  Vec rhs_pol_, sol_pol_, res_pol_, x_pol_, z_pol_, y_pol_;
  std::vector<int> active_;  // polishing: -1 lower, +1 upper, 0 inactive

  Vec x_, y_, z_, cert_;
  QpInfo info_;
  std::string error_;
};

// ---------------------------------------------------------------------------------------------
// Validation

inline QpStatus QpSolver::fail(std::string message) {
  error_ = std::move(message);
  x_ = Vec::Zero(n_);
  y_ = Vec::Zero(m_);
  z_ = Vec::Zero(m_);
  cert_.resize(0);
  info_ = QpInfo{};
  info_.status = QpStatus::InvalidInput;
  info_.factorizations = factorizations_;
  info_.rho = rho_;
  return QpStatus::InvalidInput;
}

inline bool QpSolver::check_settings(const QpSettings& s) {
  const auto bad = [&](const char* what) {
    fail(std::string("invalid settings: ") + what);
    return false;
  };
  if (!(s.rho > 0 && std::isfinite(s.rho))) return bad("rho must be positive and finite");
  if (!(s.sigma > 0 && std::isfinite(s.sigma))) return bad("sigma must be positive and finite");
  if (!(s.alpha > 0 && s.alpha < 2)) return bad("alpha must lie in (0, 2)");
  if (!(s.eps_abs >= 0 && s.eps_rel >= 0 && s.eps_prim_inf >= 0 && s.eps_dual_inf >= 0))
    return bad("tolerances must be non-negative");
  if (s.max_iter < 1 || s.check_termination < 0 || s.scaling_iterations < 0)
    return bad("max_iter must be >= 1, check_termination and scaling_iterations >= 0");
  if (!(s.time_limit >= 0)) return bad("time_limit must be >= 0");
  if (!(s.polish_delta > 0) || s.polish_refine_iter < 0)
    return bad("polish_delta must be positive, polish_refine_iter >= 0");
  return true;
}

inline bool QpSolver::check_vectors(const Vec& q, const Vec& l, const Vec& u) {
  if (q.size() != n_ || l.size() != m_ || u.size() != m_) {
    fail("size mismatch: q must have n = " + std::to_string(n_) +
         " entries, l and u m = " + std::to_string(m_) + " (got " + std::to_string(q.size()) +
         ", " + std::to_string(l.size()) + ", " + std::to_string(u.size()) + ")");
    return false;
  }
  if (!q.allFinite()) {
    fail("q has a non-finite entry");
    return false;
  }
  for (int i = 0; i < m_; ++i) {
    const double li = normalize_bound(l(i)), ui = normalize_bound(u(i));
    const char* problem = std::isnan(li) || std::isnan(ui) ? "NaN bound"
                          : li == kInf || ui == -kInf      ? "l = +inf or u = -inf"
                          : li > ui                        ? "l > u"
                                                           : nullptr;
    if (problem) {
      fail(std::string(problem) + " in row " + std::to_string(i));
      return false;
    }
  }
  return true;
}

// Finite entries; with against_pattern, every upper-triangle entry of P and every entry of A must
// be structurally present in the setup patterns.
inline bool QpSolver::check_matrices(const SpMat& P, const SpMat& A, bool against_pattern) {
  if (P.rows() != n_ || P.cols() != n_ || A.rows() != m_ || A.cols() != n_) {
    const auto dims = [](const SpMat& S) {
      return std::to_string(S.rows()) + " x " + std::to_string(S.cols());
    };
    fail("size mismatch: P is " + dims(P) + ", A " + dims(A) +
         "; expected n x n and m x n with n = " + std::to_string(n_) +
         ", m = " + std::to_string(m_));
    return false;
  }
  const auto in_pattern = [](const SpMat& S, int row, int col) {
    const int* begin = S.innerIndexPtr() + S.outerIndexPtr()[col];
    const int* end = S.innerIndexPtr() + S.outerIndexPtr()[col + 1];
    const int* it = std::lower_bound(begin, end, row);
    return it != end && *it == row;
  };
  int lower = 0, upper = 0;  // strictly triangular non-zeros, to catch a lower-triangular P
  for (int j = 0; j < n_; ++j) {
    for (SpMat::InnerIterator it(P, j); it; ++it) {
      if (!std::isfinite(it.value())) {
        fail("P has a non-finite entry");
        return false;
      }
      lower += it.row() > j && it.value() != 0;
      upper += it.row() < j && it.value() != 0;
      if (it.row() > j) continue;
      if (against_pattern && !in_pattern(P_, static_cast<int>(it.row()), j)) {
        fail("P has an entry outside the sparsity pattern given to setup()");
        return false;
      }
    }
    for (SpMat::InnerIterator it(A, j); it; ++it) {
      if (!std::isfinite(it.value())) {
        fail("A has a non-finite entry");
        return false;
      }
      if (against_pattern && !in_pattern(A_, static_cast<int>(it.row()), j)) {
        fail("A has an entry outside the sparsity pattern given to setup()");
        return false;
      }
    }
  }
  if (lower > 0 && upper == 0) {
    fail("P is lower triangular: pass the full symmetric P (only its upper triangle is read)");
    return false;
  }
  return true;
}

inline void QpSolver::store_vectors(const Vec& q, const Vec& l, const Vec& u) {
  q0_ = q;
  for (int i = 0; i < m_; ++i) {
    l0_(i) = normalize_bound(l(i));
    u0_(i) = normalize_bound(u(i));
  }
}

// ---------------------------------------------------------------------------------------------
// Setup and updates

inline QpStatus QpSolver::setup(const SpMat& P, const Eigen::VectorXd& q, const SpMat& A,
                                const Eigen::VectorXd& l, const Eigen::VectorXd& u,
                                const QpSettings& settings) {
  setup_ok_ = vectors_ok_ = matrices_ok_ = false;
  factorizations_ = 0;
  error_.clear();
  n_ = static_cast<int>(std::max<Eigen::Index>(P.cols(), 0));
  m_ = static_cast<int>(std::max<Eigen::Index>(A.rows(), 0));
  rho_ = settings.rho;
  if (!check_settings(settings)) return QpStatus::InvalidInput;
  if (n_ == 0) return fail("P has no columns (n = 0)");
  if (!check_matrices(P, A, false) || !check_vectors(q, l, u)) return QpStatus::InvalidInput;
  set_ = settings;

  // Upper triangle of P, its diagonal need not be present (the KKT matrix adds it).
  std::vector<Eigen::Triplet<double>> triplets;
  for (int j = 0; j < n_; ++j)
    for (SpMat::InnerIterator it(P, j); it; ++it)
      if (it.row() <= j) triplets.emplace_back(static_cast<int>(it.row()), j, it.value());
  P_.resize(n_, n_);
  P_.setFromTriplets(triplets.begin(), triplets.end());
  P_.makeCompressed();
  A_ = A;
  A_.makeCompressed();
  p0_ = Eigen::Map<const Vec>(P_.valuePtr(), P_.nonZeros());
  a0_ = Eigen::Map<const Vec>(A_.valuePtr(), A_.nonZeros());

  for (Vec* v : {&q0_, &q_, &D_, &D_inv_, &d_tmp_, &xs_, &x_prev_, &Px_, &Aty_, &wn_, &x_pol_})
    v->setZero(n_);
  for (Vec* v : {&l0_, &u0_, &l_, &u_, &E_, &E_inv_, &e_tmp_, &rho_vec_, &rho_inv_, &zs_, &ys_,
                 &y_prev_, &Ax_, &wm_, &z_pol_, &y_pol_})
    v->setZero(m_);
  for (Vec* v : {&rhs_, &sol_, &work_, &rhs_pol_, &sol_pol_, &res_pol_}) v->setZero(n_ + m_);
  row_type_.assign(m_, -1);
  active_.assign(m_, 0);
  store_vectors(q, l, u);

  build_kkt_pattern();
  scale_data();
  update_rho_vector();
  kkt_.analyzePattern(K_);
  aux_.analyzePattern(K_);
  if (!build_permuted_kkt()) return fail("the two KKT analyses ordered the pattern differently");
  if (!factor_matrices()) return QpStatus::InvalidInput;
  reset_iterates();
  to_unscaled();
  setup_ok_ = vectors_ok_ = matrices_ok_ = true;
  info_ = QpInfo{};
  info_.status = QpStatus::Solved;
  info_.factorizations = factorizations_;
  info_.rho = rho_;
  return QpStatus::Solved;
}

inline QpStatus QpSolver::update_vectors(const Eigen::VectorXd& q, const Eigen::VectorXd& l,
                                         const Eigen::VectorXd& u) {
  if (!setup_ok_) return fail("update_vectors() needs a successful setup()");
  if (!check_vectors(q, l, u)) {
    vectors_ok_ = false;
    return QpStatus::InvalidInput;
  }
  store_vectors(q, l, u);
  scale_vectors();
  if (update_rho_vector() && matrices_ok_) {
    write_kkt(KktKind::Admm);
    if (!factor(kkt_, kkt_d_inv_)) {
      vectors_ok_ = false;
      return fail("KKT factorization failed after a change of constraint types");
    }
    ++factorizations_;
  }
  vectors_ok_ = true;
  error_.clear();
  info_.factorizations = factorizations_;
  return QpStatus::Solved;
}

inline QpStatus QpSolver::update_matrices(const SpMat& P, const SpMat& A) {
  if (!setup_ok_) return fail("update_matrices() needs a successful setup()");
  if (!check_matrices(P, A, true)) {
    matrices_ok_ = false;
    return QpStatus::InvalidInput;
  }
  // The iterates survive as unscaled values across the change of scaling.
  x_pol_ = D_.cwiseProduct(xs_);
  y_pol_ = c_inv_ * E_.cwiseProduct(ys_);
  z_pol_ = E_inv_.cwiseProduct(zs_);
  const auto fill = [](const SpMat& pattern, const SpMat& S, bool upper_only, Vec& values) {
    values.setZero();
    for (int j = 0; j < pattern.outerSize(); ++j) {
      const int* begin = pattern.innerIndexPtr() + pattern.outerIndexPtr()[j];
      const int* end = pattern.innerIndexPtr() + pattern.outerIndexPtr()[j + 1];
      for (SpMat::InnerIterator it(S, j); it; ++it) {
        if (upper_only && it.row() > j) continue;
        const int* pos = std::lower_bound(begin, end, static_cast<int>(it.row()));
        values(pos - pattern.innerIndexPtr()) += it.value();
      }
    }
  };
  fill(P_, P, true, p0_);
  fill(A_, A, false, a0_);
  if (set_.rescale_on_update) {
    scale_data();
  } else {
    apply_scaling();
  }
  xs_ = D_inv_.cwiseProduct(x_pol_);
  ys_ = c_ * E_inv_.cwiseProduct(y_pol_);
  zs_ = E_.cwiseProduct(z_pol_);
  if (!factor_matrices()) {
    matrices_ok_ = false;
    return QpStatus::InvalidInput;
  }
  matrices_ok_ = true;
  error_.clear();
  info_.factorizations = factorizations_;
  return QpStatus::Solved;
}

inline QpStatus QpSolver::update_settings(const QpSettings& settings) {
  if (!setup_ok_) return fail("update_settings() needs a successful setup()");
  QpSettings s = settings;
  s.rho = set_.rho;
  s.sigma = set_.sigma;
  s.scaling_iterations = set_.scaling_iterations;
  if (!check_settings(s)) return QpStatus::InvalidInput;
  set_ = s;
  error_.clear();
  return QpStatus::Solved;
}

inline void QpSolver::warm_start(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  if (!setup_ok_ || x.size() != n_ || y.size() != m_ || !x.allFinite() || !y.allFinite()) {
    error_ = "warm_start(): needs setup() and finite x, y of sizes n and m; ignored";
    return;
  }
  xs_ = D_inv_.cwiseProduct(x);
  ys_ = c_ * E_inv_.cwiseProduct(y);
  Ax_.noalias() = A_ * xs_;
  zs_ = Ax_.cwiseMax(l_).cwiseMin(u_);
}

// Upper-triangular KKT pattern, column by column: P's upper entries then the diagonal, and for
// row i of A a column n + i holding A(i, :)' then -1/rho_i on the diagonal.
inline void QpSolver::build_kkt_pattern() {
  const int N = n_ + m_;
  std::vector<int> count(N, 0);
  for (int j = 0; j < n_; ++j) {
    const int begin = P_.outerIndexPtr()[j], end = P_.outerIndexPtr()[j + 1];
    const bool has_diag = end > begin && P_.innerIndexPtr()[end - 1] == j;
    count[j] = end - begin + (has_diag ? 0 : 1);
  }
  for (int e = 0; e < A_.nonZeros(); ++e) ++count[n_ + A_.innerIndexPtr()[e]];
  for (int i = 0; i < m_; ++i) ++count[n_ + i];

  K_.resize(N, N);
  std::vector<int> next(N + 1, 0);
  for (int c = 0; c < N; ++c) next[c + 1] = next[c] + count[c];
  K_.resizeNonZeros(next[N]);
  std::copy(next.begin(), next.end(), K_.outerIndexPtr());
  k_p_.assign(P_.nonZeros(), -1);
  k_a_.assign(A_.nonZeros(), -1);
  k_diag_x_.assign(n_, -1);
  k_diag_y_.assign(m_, -1);
  for (int j = 0; j < n_; ++j) {
    for (int e = P_.outerIndexPtr()[j]; e < P_.outerIndexPtr()[j + 1]; ++e) {
      const int pos = next[j]++;
      K_.innerIndexPtr()[pos] = P_.innerIndexPtr()[e];
      k_p_[e] = pos;
      if (P_.innerIndexPtr()[e] == j) k_diag_x_[j] = pos;
    }
    if (k_diag_x_[j] < 0) {
      k_diag_x_[j] = next[j]++;
      K_.innerIndexPtr()[k_diag_x_[j]] = j;
    }
    // A's entries of column j go to rows j of the columns n + i, so in increasing row order.
    for (int e = A_.outerIndexPtr()[j]; e < A_.outerIndexPtr()[j + 1]; ++e) {
      const int pos = next[n_ + A_.innerIndexPtr()[e]]++;
      K_.innerIndexPtr()[pos] = j;
      k_a_[e] = pos;
    }
  }
  for (int i = 0; i < m_; ++i) {
    k_diag_y_[i] = next[n_ + i]++;
    K_.innerIndexPtr()[k_diag_y_[i]] = n_ + i;
  }
}

// K_perm_ = P K P' by the expression SimplicialLDLT::factorize() evaluates (so the same entries
// in the same order), once with K's value positions as values: where each entry comes from.
// One permuted matrix serves both factorizations: they order the same pattern alike (AMD is
// deterministic), which is checked.
inline bool QpSolver::build_permuted_kkt() {
  const auto& p = kkt_.permutationP().indices();
  const auto& p_aux = aux_.permutationP().indices();
  if (p.size() != p_aux.size() || !(p.array() == p_aux.array()).all()) return false;
  SpMat positions = K_;
  for (Eigen::Index e = 0; e < positions.nonZeros(); ++e)
    positions.valuePtr()[e] = static_cast<double>(e);
  K_perm_.resize(K_.rows(), K_.cols());
  K_perm_.selfadjointView<Eigen::Upper>() =
      positions.selfadjointView<Eigen::Upper>().twistedBy(kkt_.permutationP());
  perm_from_.resize(static_cast<std::size_t>(K_perm_.nonZeros()));
  for (Eigen::Index e = 0; e < K_perm_.nonZeros(); ++e)
    perm_from_[static_cast<std::size_t>(e)] = static_cast<int>(K_perm_.valuePtr()[e]);
  return true;
}

// Modified Ruiz equilibration of the KKT blocks plus cost scaling, [S] sec. 5.1 (Algorithm 2):
// P~ = c D P D, q~ = c D q, A~ = E A D, l~ = E l, u~ = E u.
inline void QpSolver::scale_data() {
  double* pv = P_.valuePtr();
  double* av = A_.valuePtr();
  const int* pi = P_.innerIndexPtr();
  const int* ai = A_.innerIndexPtr();
  Eigen::Map<Vec>(pv, P_.nonZeros()) = p0_;
  Eigen::Map<Vec>(av, A_.nonZeros()) = a0_;
  D_.setOnes();
  E_.setOnes();
  c_ = 1;
  Vec q = q0_;
  // Column inf norms of the symmetric P from its upper triangle, into d.
  const auto p_col_norms = [&](Vec& d) {
    for (int j = 0; j < n_; ++j)
      for (int e = P_.outerIndexPtr()[j]; e < P_.outerIndexPtr()[j + 1]; ++e) {
        const double v = std::abs(pv[e]);
        d(j) = std::max(d(j), v);
        d(pi[e]) = std::max(d(pi[e]), v);
      }
  };
  for (int iter = 0; iter < set_.scaling_iterations; ++iter) {
    d_tmp_.setZero();
    e_tmp_.setZero();
    p_col_norms(d_tmp_);
    for (int j = 0; j < n_; ++j)
      for (int e = A_.outerIndexPtr()[j]; e < A_.outerIndexPtr()[j + 1]; ++e) {
        const double v = std::abs(av[e]);
        d_tmp_(j) = std::max(d_tmp_(j), v);
        e_tmp_(ai[e]) = std::max(e_tmp_(ai[e]), v);
      }
    for (int j = 0; j < n_; ++j) d_tmp_(j) = 1 / std::sqrt(limit_scaling(d_tmp_(j)));
    for (int i = 0; i < m_; ++i) e_tmp_(i) = 1 / std::sqrt(limit_scaling(e_tmp_(i)));
    for (int j = 0; j < n_; ++j) {
      for (int e = P_.outerIndexPtr()[j]; e < P_.outerIndexPtr()[j + 1]; ++e)
        pv[e] *= d_tmp_(pi[e]) * d_tmp_(j);
      for (int e = A_.outerIndexPtr()[j]; e < A_.outerIndexPtr()[j + 1]; ++e)
        av[e] *= e_tmp_(ai[e]) * d_tmp_(j);
    }
    q.array() *= d_tmp_.array();
    D_.array() *= d_tmp_.array();
    E_.array() *= e_tmp_.array();

    // Cost scaling: the mean column norm of P or the size of q brought to one.
    d_tmp_.setZero();
    p_col_norms(d_tmp_);
    const double cost = std::max(d_tmp_.mean(), inf_norm(q));
    const double gamma = 1 / limit_scaling(cost);
    Eigen::Map<Vec>(pv, P_.nonZeros()) *= gamma;
    q *= gamma;
    c_ *= gamma;
  }
  D_inv_ = D_.cwiseInverse();
  E_inv_ = E_.cwiseInverse();
  c_inv_ = 1 / c_;
  scale_vectors();
}

inline void QpSolver::apply_scaling() {
  double* pv = P_.valuePtr();
  double* av = A_.valuePtr();
  for (int j = 0; j < n_; ++j) {
    for (int e = P_.outerIndexPtr()[j]; e < P_.outerIndexPtr()[j + 1]; ++e)
      pv[e] = c_ * D_(P_.innerIndexPtr()[e]) * p0_(e) * D_(j);
    for (int e = A_.outerIndexPtr()[j]; e < A_.outerIndexPtr()[j + 1]; ++e)
      av[e] = E_(A_.innerIndexPtr()[e]) * a0_(e) * D_(j);
  }
  scale_vectors();
}

inline void QpSolver::scale_vectors() {
  q_ = c_ * D_.cwiseProduct(q0_);
  l_ = E_.cwiseProduct(l0_);  // infinite bounds stay infinite, E > 0
  u_ = E_.cwiseProduct(u0_);
}

// Per-row rho ([S] sec. 5.2): stiff on equalities, nearly zero on free rows.
inline bool QpSolver::update_rho_vector() {
  bool changed = false;
  for (int i = 0; i < m_; ++i) {
    const int type = (l0_(i) == -kInf && u0_(i) == kInf) ? Free
                     : (l0_(i) == u0_(i))                ? Equality
                                                         : Inequality;
    changed = changed || type != row_type_[i];
    row_type_[i] = type;
    rho_vec_(i) = type == Free ? kRhoMin : (type == Equality ? kEqualityRhoFactor * rho_ : rho_);
    rho_inv_(i) = 1 / rho_vec_(i);
  }
  return changed;
}

// Writes the KKT values for the ADMM step, for the PSD check diag(P + sigma I, -I) and for
// polishing [P + delta I, A_act'; A_act, -delta I] with the inactive rows decoupled as -nu_i = 0.
inline void QpSolver::write_kkt(KktKind kind) {
  double* kv = K_.valuePtr();
  std::fill(kv, kv + K_.nonZeros(), 0.0);
  const double shift = kind == KktKind::Polish ? set_.polish_delta : set_.sigma;
  for (int e = 0; e < P_.nonZeros(); ++e) kv[k_p_[e]] = P_.valuePtr()[e];
  for (int j = 0; j < n_; ++j) kv[k_diag_x_[j]] += shift;
  for (int i = 0; i < m_; ++i) {
    kv[k_diag_y_[i]] = kind == KktKind::Admm     ? -rho_inv_(i)
                       : kind == KktKind::Polish ? (active_[i] ? -set_.polish_delta : -1.0)
                                                 : -1.0;
  }
  if (kind == KktKind::PsdCheck) return;
  for (int e = 0; e < A_.nonZeros(); ++e)
    if (kind == KktKind::Admm || active_[A_.innerIndexPtr()[e]]) kv[k_a_[e]] = A_.valuePtr()[e];
}

// Numeric factorization; succeeds only with the inertia of a quasi-definite matrix (n positive
// pivots, m negative), which fails when the (1,1) block P + shift I is not positive definite.
inline bool QpSolver::factor(Ldlt& f, Vec& d_inv) {
  const double* k = K_.valuePtr();
  double* kp = K_perm_.valuePtr();
  for (std::size_t e = 0; e < perm_from_.size(); ++e) kp[e] = k[perm_from_[e]];
  f.factorize_permuted(K_perm_);
  if (f.info() != Eigen::Success) return false;
  d_inv = f.diagonal();
  int positive = 0;
  for (Eigen::Index k = 0; k < d_inv.size(); ++k) {
    if (!std::isfinite(d_inv(k)) || d_inv(k) == 0) return false;
    positive += d_inv(k) > 0;
    d_inv(k) = 1 / d_inv(k);
  }
  return positive == n_;
}

inline bool QpSolver::factor_matrices() {
  // The KKT inertia alone can miss negative curvature that A' diag(rho) A covers (stiff equality
  // rows), hence the separate check.
  write_kkt(KktKind::PsdCheck);
  if (set_.check_convexity && !factor(aux_, aux_d_inv_)) {
    fail("P is not positive semidefinite (P + sigma I, scaled, has a non-positive pivot)");
    return false;
  }
  write_kkt(KktKind::Admm);
  if (!factor(kkt_, kkt_d_inv_)) {
    fail("KKT factorization failed (data too badly conditioned?)");
    return false;
  }
  ++factorizations_;
  return true;
}

// out = K^-1 b from K = P' L D L' P, without the temporaries of Ldlt::solve().
inline void QpSolver::kkt_solve(const Ldlt& f, const Vec& d_inv, const Vec& b, Vec& out) {
  const auto& perm = f.permutationP().indices();
  const Eigen::Index N = b.size();
  if (perm.size() > 0) {
    for (Eigen::Index i = 0; i < N; ++i) work_(perm(i)) = b(i);
  } else {
    work_ = b;
  }
  f.matrixL().solveInPlace(work_);
  work_.array() *= d_inv.array();
  f.matrixU().solveInPlace(work_);
  if (perm.size() > 0) {
    for (Eigen::Index i = 0; i < N; ++i) out(i) = work_(perm(i));
  } else {
    out = work_;
  }
}

// ---------------------------------------------------------------------------------------------
// Iteration

inline void QpSolver::reset_iterates() {
  xs_.setZero();
  zs_.setZero();
  ys_.setZero();
  zs_ = zs_.cwiseMax(l_).cwiseMin(u_);
}

inline void QpSolver::to_unscaled() {
  x_ = D_.cwiseProduct(xs_);
  y_ = c_inv_ * E_.cwiseProduct(ys_);
  z_ = E_inv_.cwiseProduct(zs_);
}

// Primal Ax - z and dual Px + q + A'y residuals; unscaled ones via D^-1, E^-1 and 1/c ([S] 5.1).
inline void QpSolver::compute_residuals(const Vec& x, const Vec& z, const Vec& y, Residuals& r) {
  Ax_.noalias() = A_ * x;
  Px_.noalias() = P_.selfadjointView<Eigen::Upper>() * x;
  Aty_.noalias() = A_.transpose() * y;
  r = Residuals{};
  for (int i = 0; i < m_; ++i) {
    const double d = Ax_(i) - z(i);
    r.prim = std::max(r.prim, std::abs(E_inv_(i) * d));
    r.prim_norm = std::max({r.prim_norm, std::abs(E_inv_(i) * Ax_(i)), std::abs(E_inv_(i) * z(i))});
    r.prim_s = std::max(r.prim_s, std::abs(d));
    r.prim_norm_s = std::max({r.prim_norm_s, std::abs(Ax_(i)), std::abs(z(i))});
  }
  for (int j = 0; j < n_; ++j) {
    const double d = Px_(j) + q_(j) + Aty_(j);
    r.dual = std::max(r.dual, std::abs(D_inv_(j) * d));
    r.dual_norm = std::max({r.dual_norm, std::abs(D_inv_(j) * Px_(j)),
                            std::abs(D_inv_(j) * Aty_(j)), std::abs(D_inv_(j) * q_(j))});
    r.dual_s = std::max(r.dual_s, std::abs(d));
    r.dual_norm_s = std::max({r.dual_norm_s, std::abs(Px_(j)), std::abs(Aty_(j)), std::abs(q_(j))});
  }
  r.dual *= c_inv_;
  r.dual_norm *= c_inv_;
}

inline bool QpSolver::converged(const Residuals& r) const {
  return r.prim <= set_.eps_abs + set_.eps_rel * r.prim_norm &&
         r.dual <= set_.eps_abs + set_.eps_rel * r.dual_norm;
}

// [S] sec. 3.4 on dy = y^{k+1} - y^k, first projected on the polar of the recession cone of
// [l, u] (dy_i <= 0 where u_i = inf, >= 0 where l_i = -inf) so that infinite bounds never meet a
// multiplier: ||A'dy|| <= eps ||dy|| and u'max(dy,0) + l'min(dy,0) <= -eps ||dy|| (unscaled).
inline bool QpSolver::primal_infeasible() {
  if (m_ == 0) return false;
  double norm = 0;
  for (int i = 0; i < m_; ++i) {
    double d = ys_(i) - y_prev_(i);
    if (u_(i) == kInf) d = std::min(d, 0.0);
    if (l_(i) == -kInf) d = std::max(d, 0.0);
    wm_(i) = d;
    norm = std::max(norm, std::abs(E_(i) * d));
  }
  if (norm <= kDivisionTol) return false;
  // Scaled bounds times scaled dy give c u'dy (unscaled), and norm is c ||dy||: c cancels.
  double support = 0;
  for (int i = 0; i < m_; ++i) {
    if (wm_(i) > 0) support += u_(i) * wm_(i);
    if (wm_(i) < 0) support += l_(i) * wm_(i);
  }
  const double eps = set_.eps_prim_inf * norm;
  if (!(support <= -eps)) return false;
  wn_.noalias() = A_.transpose() * wm_;
  for (int j = 0; j < n_; ++j)
    if (std::abs(D_inv_(j) * wn_(j)) > eps) return false;
  cert_ = E_.cwiseProduct(wm_) / norm;  // the unscaled E dy / c, normalized
  return true;
}

// [S] sec. 3.4 on dx = x^{k+1} - x^k: ||P dx|| <= eps ||dx||, q'dx <= -eps ||dx||, and A dx in the
// recession cone of [l, u] to eps ||dx|| (unscaled).
inline bool QpSolver::dual_infeasible() {
  wn_ = xs_ - x_prev_;
  double norm = 0;
  for (int j = 0; j < n_; ++j) norm = std::max(norm, std::abs(D_(j) * wn_(j)));
  if (norm <= kDivisionTol) return false;
  const double eps = set_.eps_dual_inf * norm;
  if (!(c_inv_ * q_.dot(wn_) <= -eps)) return false;
  // Ax_ and Px_ hold the current iterate's products (for rho); use the polishing buffers.
  x_pol_.noalias() = P_.selfadjointView<Eigen::Upper>() * wn_;
  for (int j = 0; j < n_; ++j)
    if (c_inv_ * std::abs(D_inv_(j) * x_pol_(j)) > eps) return false;
  wm_.noalias() = A_ * wn_;
  for (int i = 0; i < m_; ++i) {
    const double a = E_inv_(i) * wm_(i);
    if ((u_(i) < kInf && a > eps) || (l_(i) > -kInf && a < -eps)) return false;
  }
  cert_ = D_.cwiseProduct(wn_) / norm;
  return true;
}

// [S] sec. 5.2: rho * sqrt(normalized primal / normalized dual residual), scaled quantities.
inline bool QpSolver::adapt_rho(const Residuals& r) {
  const double prim = r.prim_s / (r.prim_norm_s + kDivisionTol);
  const double dual = r.dual_s / (r.dual_norm_s + kDivisionTol);
  double estimate = rho_ * std::sqrt(prim / (dual + kDivisionTol));
  estimate = std::min(std::max(estimate, kRhoMin), kRhoMax);
  if (!(estimate > 5 * rho_ || estimate < rho_ / 5)) return true;
  rho_ = estimate;
  update_rho_vector();
  write_kkt(KktKind::Admm);
  if (!factor(kkt_, kkt_d_inv_)) return false;
  ++factorizations_;
  return true;
}

// [S] sec. 5.3 (solution polishing): guess the active set from the ADMM iterate, solve the
// equality-constrained QP on it, refine, and keep the result only if both residuals do not get
// worse and the multipliers have the signs of their active bounds.
inline bool QpSolver::polish(Residuals& r) {
  for (int i = 0; i < m_; ++i) {
    if (row_type_[i] == Equality || zs_(i) - l_(i) < -ys_(i)) {
      active_[i] = -1;
    } else if (u_(i) - zs_(i) < ys_(i)) {
      active_[i] = 1;
    } else {
      active_[i] = 0;
    }
  }
  write_kkt(KktKind::Polish);
  if (!factor(aux_, aux_d_inv_)) return false;
  rhs_pol_.head(n_) = -q_;
  for (int i = 0; i < m_; ++i)
    rhs_pol_(n_ + i) = active_[i] < 0 ? l_(i) : (active_[i] > 0 ? u_(i) : 0.0);
  kkt_solve(aux_, aux_d_inv_, rhs_pol_, sol_pol_);
  // Refinement against [P, A_act'; A_act, 0] (inactive rows: -nu_i = 0). It contracts by about
  // delta ||K^-1|| per step, slowly on poorly scaled data: stop at rounding level or when a step
  // stops helping (and undo that step).
  const double floor = 1e-15 * (1 + inf_norm(rhs_pol_));
  double last = kInf;
  for (int it = 0; it <= set_.polish_refine_iter; ++it) {
    x_pol_ = sol_pol_.head(n_);
    for (int i = 0; i < m_; ++i) y_pol_(i) = active_[i] ? sol_pol_(n_ + i) : 0.0;
    wn_.noalias() = P_.selfadjointView<Eigen::Upper>() * x_pol_;
    wn_.noalias() += A_.transpose() * y_pol_;
    wm_.noalias() = A_ * x_pol_;
    res_pol_.head(n_) = rhs_pol_.head(n_) - wn_;
    for (int i = 0; i < m_; ++i)
      res_pol_(n_ + i) = active_[i] ? rhs_pol_(n_ + i) - wm_(i) : sol_pol_(n_ + i);
    const double size = inf_norm(res_pol_);
    if (!(size < last)) {
      if (it > 0) sol_pol_ -= rhs_;
      break;
    }
    if (size <= floor || it == set_.polish_refine_iter) break;
    last = size;
    kkt_solve(aux_, aux_d_inv_, res_pol_, rhs_);  // rhs_ is free here
    sol_pol_ += rhs_;
  }
  x_pol_ = sol_pol_.head(n_);
  for (int i = 0; i < m_; ++i) y_pol_(i) = active_[i] ? sol_pol_(n_ + i) : 0.0;
  if (!x_pol_.allFinite() || !y_pol_.allFinite()) return false;
  for (int i = 0; i < m_; ++i) {
    // A wrong-sign multiplier larger than the tolerance means a wrong active set.
    const double y_unscaled = c_inv_ * E_(i) * y_pol_(i);
    if (row_type_[i] != Equality && active_[i] * y_unscaled < -set_.eps_abs) return false;
  }
  Ax_.noalias() = A_ * x_pol_;
  z_pol_ = Ax_.cwiseMax(l_).cwiseMin(u_);
  Residuals rp;
  compute_residuals(x_pol_, z_pol_, y_pol_, rp);
  const bool prim_ok = rp.prim <= std::max(r.prim, 1e-10 * (1 + rp.prim_norm));
  const bool dual_ok = rp.dual <= std::max(r.dual, 1e-10 * (1 + rp.dual_norm));
  if (!prim_ok || !dual_ok) return false;
  xs_ = x_pol_;
  zs_ = z_pol_;
  ys_ = y_pol_;
  r = rp;
  return true;
}

// Which of the periodic tests iteration k runs.
inline QpSolver::Checks QpSolver::checks_at(int k, Clock::time_point start) const {
  Checks c;
  c.termination =
      (set_.check_termination > 0 && k % set_.check_termination == 0) || k == set_.max_iter;
  c.rho_update = set_.adaptive_rho && set_.adaptive_rho_interval > 0 &&
                 k % set_.adaptive_rho_interval == 0 && k < set_.max_iter;
  c.timeout = set_.time_limit > 0 &&
              std::chrono::duration<double>(Clock::now() - start).count() > set_.time_limit;
  return c;
}

// One ADMM iteration on the scaled iterates: the KKT solve, the relaxed z and y updates with the
// projection on [l, u], the relaxed x (see the top of the file).
inline void QpSolver::admm_step() {
  const double alpha = set_.alpha;
  x_prev_ = xs_;
  y_prev_ = ys_;
  rhs_.head(n_) = set_.sigma * xs_ - q_;
  rhs_.tail(m_) = zs_ - rho_inv_.cwiseProduct(ys_);
  kkt_solve(kkt_, kkt_d_inv_, rhs_, sol_);
  for (int i = 0; i < m_; ++i) {
    const double z_tilde = zs_(i) + rho_inv_(i) * (sol_(n_ + i) - ys_(i));
    const double z_relaxed = alpha * z_tilde + (1 - alpha) * zs_(i);
    const double z_next = std::min(std::max(z_relaxed + rho_inv_(i) * ys_(i), l_(i)), u_(i));
    ys_(i) += rho_vec_(i) * (z_relaxed - z_next);
    zs_(i) = z_next;
  }
  xs_ = alpha * sol_.head(n_) + (1 - alpha) * xs_;
}

// The termination tests in OSQP's order: optimality, then primal and dual infeasibility.
inline std::optional<QpStatus> QpSolver::termination(const Residuals& r) {
  if (converged(r)) return QpStatus::Solved;
  if (primal_infeasible()) return QpStatus::PrimalInfeasible;
  if (dual_infeasible()) return QpStatus::DualInfeasible;
  return std::nullopt;
}

// A run that cannot go on: a cold start for the next solve, InvalidInput with the message.
inline const QpInfo& QpSolver::fail_run(const std::string& message, int iterations) {
  reset_iterates();
  fail(message);
  info_.iterations = iterations;
  return info_;
}

// The info and the unscaled results of a finished run, polished when it solved.
inline const QpInfo& QpSolver::finish(QpStatus status, int iterations, Residuals& r) {
  info_ = QpInfo{};
  info_.status = status;
  info_.iterations = iterations;
  if (status == QpStatus::Solved && set_.polish) info_.polished = polish(r);
  info_.primal_residual = r.prim;
  info_.dual_residual = r.dual;
  info_.factorizations = factorizations_;
  info_.rho = rho_;
  to_unscaled();
  if (status == QpStatus::PrimalInfeasible) {
    info_.objective = kInf;
  } else if (status == QpStatus::DualInfeasible) {
    info_.objective = -kInf;
  } else {
    wn_.noalias() = P_.selfadjointView<Eigen::Upper>() * xs_;
    info_.objective = c_inv_ * (0.5 * xs_.dot(wn_) + q_.dot(xs_));
  }
  // Diverging iterates are a poor start for the next problem.
  if (status == QpStatus::PrimalInfeasible || status == QpStatus::DualInfeasible) reset_iterates();
  return info_;
}

// ADMM iterations until a periodic test ends the run: the residuals are computed only at the
// iterations that check termination, adapt rho or hit the time limit.
inline const QpInfo& QpSolver::solve() {
  const Clock::time_point start = Clock::now();
  if (!setup_ok_ || !vectors_ok_ || !matrices_ok_) {
    const std::string reason = error_;
    fail("solve(): no valid problem (" + (reason.empty() ? std::string("call setup()") : reason) +
         ")");
    return info_;
  }
  cert_.resize(0);
  QpStatus status = QpStatus::MaxIterations;
  Residuals r;
  int k = 1;
  for (; k <= set_.max_iter; ++k) {
    admm_step();
    const Checks checks = checks_at(k, start);
    if (!checks.termination && !checks.rho_update && !checks.timeout) continue;
    compute_residuals(xs_, zs_, ys_, r);
    if (!std::isfinite(r.prim + r.dual + r.prim_norm + r.dual_norm)) {
      return fail_run("solve(): numerical failure, non-finite iterate (data out of range?)", k);
    }
    if (checks.termination || checks.timeout) {
      if (const std::optional<QpStatus> done = termination(r)) {
        status = *done;
        break;
      }
    }
    if (checks.timeout) {
      status = QpStatus::TimeLimit;
      break;
    }
    if (checks.rho_update && !adapt_rho(r)) {
      return fail_run("solve(): KKT refactorization failed after a change of rho", k);
    }
  }
  return finish(status, std::min(k, set_.max_iter), r);
}

}  // namespace liekit::optim

// Model-predictive control on a group (reference notes 15.8), solved as a sparse QP by SQP.
//
//   system      d^r X = f(t, X, u)                                  (15.42; control/models.hpp)
//   problem     min  sum_{k=1..N} |X_k (-) X_d,k|^2_{Q_k} + sum_{k=0..N-1} |u_k - u_d,k|^2_R
//               s.t. X_{k+1} = step(X_k, u_k),  X_0 = x0,                               (15.43)
//                    u_min <= u_k <= u_max,  lo_u <= C u_k <= hi_u,
//                    lo_x <= H (X_k (-) X_d,k) <= hi_x          (k = 1..N; Q_N = Q_f, the terminal)
//   step        one RK4 (RKMK4) step of length dt with u held (zero-order hold)
//
// One SQP iteration (15.44)-(15.51):
//  1. roll out the nominal X_l,k from x0 under the nominal inputs u_l,k (so a_0 = 0 and, at every
//     stage start, the defect E of (15.49) is zero);
//  2. linearize:  A_k, B_k from dynamics.hpp's linearize() (15.47), (15.48) at (X_l,k, u_l,k), and
//     discretize for the hold:  [A_d B_d] = the top rows of exp([A_k B_k; 0 0] dt);
//  3. the error a_k = X_k (-) X_l,k then follows a_{k+1} = A_d a_k + B_d du_k, and the cost term
//     (X_l,k (+) a_k) (-) X_d,k = e_k + dr_expinv(e_k) a_k + O(|a|^2) with e_k = X_l,k (-) X_d,k.
//     (15.51) takes dr_expinv(e_k) = I, the BCH approximation for small e_k; the Jacobian keeps the
//     model exact to first order when the nominal is far from the reference;
//  4. solve the QP in (du_0..du_{N-1}, a_1..a_N): equality rows for the dynamics, the bounds and
//     the rows above (optim/qp.hpp, an ADMM solver whose factorization is refactored in place:
//     the sparsity pattern never changes);
//  5. u_l += du, until max|du| <= sqp_tolerance, max_sqp_iterations, or the time budget.
// Warm start: the next call shifts the previous plan by the number of steps elapsed (repeating its
// last input) and starts the QP from the previous duals.
//
// Allocation.  The first solve() sizes every buffer and sets up the QP; later ones do not touch
// the heap: the QP's matrices are refilled in place (their pattern is the same at every SQP
// iteration), and the QP refactors in place (optim/qp.hpp).  tests/test_mpc.cpp counts.
//
// Failure.  solve() never returns a non-finite input.  On invalid input (sizes, NaN in x0 or the
// references) or an infeasible or failed QP, it reports the status and keeps the current plan
// (the shifted previous one, clamped to the input box; u_d on the first call), whose first input
// is the one returned.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "../dynamics.hpp"
#include "../ode.hpp"
#include "../optim/qp.hpp"

namespace liekit::control {

namespace detail {

// A sparse matrix assembled from the same sequence of entries (row, column) each time, values
// aside: the first assembly goes through triplets and records where each entry landed, later ones
// write the values there (duplicates summed in the order added, as setFromTriplets sums them).
// A sequence of another shape is assembled from triplets again.
class SparseAssembly {
 public:
  using SpMat = Eigen::SparseMatrix<double>;

  void clear() {
    count_ = 0;
    same_ = true;
  }

  void add(int row, int col, double value) {
    if (count_ < rows_.size()) {
      same_ = same_ && rows_[count_] == row && cols_[count_] == col;
      rows_[count_] = row;
      cols_[count_] = col;
      values_[count_] = value;
    } else {
      rows_.push_back(row);
      cols_.push_back(col);
      values_.push_back(value);
      same_ = false;
    }
    ++count_;
  }

  // M (rows x cols) from the entries added since clear().
  void assemble(SpMat& M, int rows, int cols) {
    if (!same_ || count_ != position_.size() || M.rows() != rows || M.cols() != cols) {
      rebuild(M, rows, cols);
      return;
    }
    double* values = M.valuePtr();
    std::fill(values, values + M.nonZeros(), 0.0);
    for (std::size_t e = 0; e < count_; ++e) values[position_[e]] += values_[e];
  }

 private:
  void rebuild(SpMat& M, int rows, int cols) {
    rows_.resize(count_);
    cols_.resize(count_);
    values_.resize(count_);
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(count_);
    for (std::size_t e = 0; e < count_; ++e) triplets.emplace_back(rows_[e], cols_[e], values_[e]);
    M.resize(rows, cols);
    M.setFromTriplets(triplets.begin(), triplets.end());
    position_.resize(count_);
    for (std::size_t e = 0; e < count_; ++e) {
      const int* begin = M.innerIndexPtr() + M.outerIndexPtr()[cols_[e]];
      const int* end = M.innerIndexPtr() + M.outerIndexPtr()[cols_[e] + 1];
      position_[e] = static_cast<int>(std::lower_bound(begin, end, rows_[e]) - M.innerIndexPtr());
    }
  }

  std::vector<int> rows_, cols_, position_;  // position_: of each entry in M's values
  std::vector<double> values_;
  std::size_t count_ = 0;
  bool same_ = false;
};

}  // namespace detail

enum class MpcStatus {
  Solved,        // the SQP converged (max |du| <= sqp_tolerance)
  NotConverged,  // SQP iterations or time budget spent; the last QP's plan is used
  Infeasible,    // the QP is primal infeasible: the plan is unchanged
  QpFailed,      // the QP stopped without a usable solution (dual infeasible, iterations)
  InvalidInput,  // sizes or non-finite data: the plan is unchanged
};

inline const char* to_string(MpcStatus s) {
  switch (s) {
    case MpcStatus::Solved:
      return "solved";
    case MpcStatus::NotConverged:
      return "not converged";
    case MpcStatus::Infeasible:
      return "infeasible";
    case MpcStatus::QpFailed:
      return "QP failed";
    case MpcStatus::InvalidInput:
      return "invalid input";
  }
  return "unknown";
}

template <class Model>
struct MpcSettings {
  using G = typename Model::Group;
  static constexpr int NX = G::Dof, NU = Model::NU;
  using Input = Eigen::Matrix<double, NU, 1>;

  int horizon = 20;
  double dt = 0.05;
  typename G::Jacobian Q = G::Jacobian::Identity(), Qf = G::Jacobian::Identity();
  Eigen::Matrix<double, NU, NU> R = Eigen::Matrix<double, NU, NU>::Identity();
  Input u_min = Input::Constant(-std::numeric_limits<double>::infinity());
  Input u_max = Input::Constant(std::numeric_limits<double>::infinity());
  // Optional rows lo_u <= C u_k <= hi_u and lo_x <= H (X_k (-) X_d,k) <= hi_x.
  Eigen::Matrix<double, Eigen::Dynamic, NU> input_rows;
  Eigen::VectorXd input_lo, input_hi;
  Eigen::Matrix<double, Eigen::Dynamic, NX> state_rows;
  Eigen::VectorXd state_lo, state_hi;

  int max_sqp_iterations = 5;
  double sqp_tolerance = 1e-6;  // on max |du|
  double time_budget = 0;       // seconds per solve(), 0 = none
  optim::QpSettings qp;
};

struct MpcInfo {
  MpcStatus status = MpcStatus::InvalidInput;
  optim::QpStatus qp_status = optim::QpStatus::InvalidInput;  // of the last QP solved
  int sqp_iterations = 0;
  int qp_iterations = 0;  // ADMM iterations, summed over the SQP iterations
  double step_norm = 0;   // max |du| of the last SQP iteration
};

template <class Model>
class Mpc {
 public:
  using G = typename Model::Group;
  static constexpr int NX = G::Dof, NU = Model::NU;
  using Input = Eigen::Matrix<double, NU, 1>;
  using Settings = MpcSettings<Model>;

  // Q, Qf and R must be symmetric positive semidefinite (else every solve() is InvalidInput):
  // then the QP's P is, and the QP solver's own convexity check is skipped.
  Mpc(Model model, Settings settings) : model_(std::move(model)), s_(std::move(settings)) {
    weights_ok_ = psd(s_.Q) && psd(s_.Qf) && psd(s_.R);
    s_.qp.check_convexity = false;
  }

  const Settings& settings() const { return s_; }

  // Plans from x0 at time t for the references X_d,k = x_ref[k] at t + k dt (k = 0..N; entry 0
  // is not used) and u_d,k = u_ref[k] (k = 0..N-1).  Returns the input to apply now; plan(),
  // predicted() and info() describe the solve.
  Input solve(double t, const G& x0, std::span<const G> x_ref, std::span<const Input> u_ref);

  const std::vector<Input>& plan() const { return u_; }
  const std::vector<G>& predicted() const { return x_; }
  const MpcInfo& info() const { return info_; }

  // The problem's cost for the inputs u (the rollout from x0), for tests and diagnostics.
  double cost(double t, const G& x0, std::span<const G> x_ref, std::span<const Input> u_ref,
              std::span<const Input> u) const;

  // One zero-order-hold step of the model, as the MPC predicts it.
  G step(double t, const G& x, const Input& u) const {
    return ode::step<ode::RKMK4>([&](double s, const auto& y) { return model_(s, y, u); }, t, x,
                                 s_.dt);
  }

 private:
  using SpMat = Eigen::SparseMatrix<double>;
  int N() const { return s_.horizon; }
  int nc() const { return static_cast<int>(s_.input_rows.rows()); }
  int nh() const { return static_cast<int>(s_.state_rows.rows()); }
  int n_var() const { return N() * (NU + NX); }
  int n_con() const { return N() * (NX + NU + nc() + nh()); }
  int du(int k) const { return k * NU; }                   // column of du_k
  int ax(int k) const { return N() * NU + (k - 1) * NX; }  // column of a_k, k = 1..N
  // First rows of stage k's dynamics, input box, input rows C and state rows H, in this order.
  int dynamics_row(int k) const { return k * NX; }
  int box_row(int k) const { return N() * NX + k * NU; }
  int input_row(int k) const { return N() * (NX + NU) + k * nc(); }
  int state_row(int k) const { return N() * (NX + NU + nc()) + k * nh(); }

  bool valid(const G& x0, std::span<const G> x_ref, std::span<const Input> u_ref) const;
  template <class Mat>
  static bool psd(const Mat& W) {
    if (!W.allFinite() || !W.isApprox(W.transpose(), 1e-12)) return false;
    const Eigen::LDLT<Mat> ldlt(W);  // pivoted: D >= 0 iff W is PSD
    return ldlt.info() == Eigen::Success && ldlt.isPositive();
  }
  Input clamp(const Input& u) const { return u.cwiseMax(s_.u_min).cwiseMin(s_.u_max); }
  void start_plan(double t, std::span<const Input> u_ref);
  void rollout(double t, const G& x0);

  // The QP of one SQP iteration, term by term.
  void build_qp(double t, std::span<const G> x_ref, std::span<const Input> u_ref);
  void add_input_cost(std::span<const Input> u_ref);
  Eigen::Matrix<double, NX + NU, NX + NU> hold_discretization(
      const Linearization<G, NU>& lin) const;
  void add_dynamics(int k, double tk);
  void add_state_terms(int k, const G& x_ref);
  void add_input_box(int k);
  void add_input_rows(int k);
  void assemble_qp();

  // The SQP.
  using Clock = std::chrono::steady_clock;
  enum class SqpNext { Iterate, Finish, Abort };  // Abort: a failed QP, the plan stays as it was
  bool qp_settings(Clock::time_point start, int it, optim::QpSettings& qs) const;
  optim::QpStatus load_qp(const optim::QpSettings& qs);
  double apply_step();
  SqpNext sqp_iteration(double t, const G& x0, std::span<const G> x_ref,
                        std::span<const Input> u_ref, Clock::time_point start, int it);

  Model model_;
  Settings s_;
  std::vector<Input> u_;  // the plan u_l,0..N-1
  std::vector<G> x_;      // its rollout X_l,0..N
  double t_plan_ = std::numeric_limits<double>::quiet_NaN();
  bool weights_ok_ = false;
  optim::QpSolver qp_;
  bool qp_ready_ = false;
  SpMat P_, A_;
  Eigen::VectorXd q_, l_, u_bound_;
  detail::SparseAssembly a_entries_, p_entries_;
  // Work space of the state rows (H J, H e) and input rows (C u), the QP's primal warm start.
  Eigen::Matrix<double, Eigen::Dynamic, NX> hj_;
  Eigen::VectorXd he_, cu_, zero_x_;
  MpcInfo info_;
};

// ---- implementation ------------------------------------------------------------------------

template <class Model>
bool Mpc<Model>::valid(const G& x0, std::span<const G> x_ref, std::span<const Input> u_ref) const {
  if (!weights_ok_ || N() < 1 || !(s_.dt > 0)) return false;
  if (static_cast<int>(x_ref.size()) != N() + 1 || static_cast<int>(u_ref.size()) != N())
    return false;
  if (s_.input_lo.size() != nc() || s_.input_hi.size() != nc() || s_.state_lo.size() != nh() ||
      s_.state_hi.size() != nh())
    return false;
  if (!x0.coeffs().allFinite()) return false;
  for (const G& x : x_ref)
    if (!x.coeffs().allFinite()) return false;
  for (const Input& u : u_ref)
    if (!u.allFinite()) return false;
  return true;
}

template <class Model>
void Mpc<Model>::start_plan(double t, std::span<const Input> u_ref) {
  const bool have_plan = static_cast<int>(u_.size()) == N() && std::isfinite(t_plan_);
  if (have_plan) {
    // Shift by the steps elapsed, repeating the last input kept.
    const int shift = std::clamp(static_cast<int>(std::lround((t - t_plan_) / s_.dt)), 0, N());
    std::rotate(u_.begin(), u_.begin() + shift, u_.end());
    for (int k = N() - shift; k < N(); ++k) u_[k] = u_[std::max(N() - shift - 1, 0)];
  } else {
    u_.assign(N(), Input::Zero());
    for (int k = 0; k < std::min<int>(N(), static_cast<int>(u_ref.size())); ++k)
      if (u_ref[k].allFinite()) u_[k] = u_ref[k];
  }
  for (Input& u : u_) u = clamp(u.allFinite() ? u : Input::Zero());
  t_plan_ = t;
}

template <class Model>
void Mpc<Model>::rollout(double t, const G& x0) {
  x_.resize(N() + 1);
  x_[0] = x0;
  for (int k = 0; k < N(); ++k) x_[k + 1] = step(t + k * s_.dt, x_[k], u_[k]);
}

// ---- the QP of one SQP iteration -----------------------------------------------------------
//
// Variables z = (du_0..du_{N-1}, a_1..a_N); constraint rows in the order of the *_row helpers:
// dynamics (NX per stage), input box (NU), input rows C (nc), state rows H (nh).

template <class Model>
void Mpc<Model>::build_qp(double t, std::span<const G> x_ref, std::span<const Input> u_ref) {
  a_entries_.clear();
  p_entries_.clear();
  q_.setZero(n_var());
  l_.resize(n_con());
  u_bound_.resize(n_con());
  add_input_cost(u_ref);
  for (int k = 0; k < N(); ++k) {
    add_dynamics(k, t + k * s_.dt);
    add_state_terms(k, x_ref[k + 1]);
  }
  for (int k = 0; k < N(); ++k) add_input_box(k);
  for (int k = 0; k < N(); ++k) add_input_rows(k);
  assemble_qp();
}

// Cost 1/2 z'Pz + q'z, half the problem's cost up to a constant: the input terms.
template <class Model>
void Mpc<Model>::add_input_cost(std::span<const Input> u_ref) {
  for (int k = 0; k < N(); ++k) {
    for (int i = 0; i < NU; ++i)
      for (int j = 0; j < NU; ++j) p_entries_.add(du(k) + i, du(k) + j, s_.R(i, j));
    q_.template segment<NU>(du(k)) = s_.R * (u_[k] - u_ref[k]);
  }
}

// [A_d B_d] for the zero-order hold: the top rows of exp([A B; 0 0] dt).
template <class Model>
auto Mpc<Model>::hold_discretization(const Linearization<G, NU>& lin) const
    -> Eigen::Matrix<double, NX + NU, NX + NU> {
  constexpr int M = NX + NU;
  Eigen::Matrix<double, M, M> Mc = Eigen::Matrix<double, M, M>::Zero();
  Mc.template topLeftCorner<NX, NX>() = lin.A * s_.dt;
  Mc.template topRightCorner<NX, NU>() = lin.B * s_.dt;
  return Mc.exp();
}

// Stage k's dynamics rows: a_{k+1} - A_d a_k - B_d du_k = 0 (a_0 = 0: no a_0 columns).
template <class Model>
void Mpc<Model>::add_dynamics(int k, double tk) {
  const int row = dynamics_row(k);
  const auto Md = hold_discretization(linearize(model_, tk, x_[k], u_[k]));
  for (int i = 0; i < NX; ++i) {
    a_entries_.add(row + i, ax(k + 1) + i, 1.0);
    for (int j = 0; j < NU; ++j) a_entries_.add(row + i, du(k) + j, -Md(i, NX + j));
    if (k > 0)
      for (int j = 0; j < NX; ++j) a_entries_.add(row + i, ax(k) + j, -Md(i, j));
  }
  l_.template segment<NX>(row).setZero();
  u_bound_.template segment<NX>(row).setZero();
}

// The state cost and the state rows at X_{k+1} (the terminal weight at N), through
// e_{k+1} + dr_expinv(e_{k+1}) a_{k+1} (step 3 of the header).
template <class Model>
void Mpc<Model>::add_state_terms(int k, const G& x_ref) {
  const typename G::Tangent e = x_[k + 1].rminus(x_ref);
  const typename G::Jacobian J = G::dr_expinv(e);
  const typename G::Jacobian& Qk = (k + 1 == N()) ? s_.Qf : s_.Q;
  const typename G::Jacobian JQJ = J.transpose() * Qk * J;
  for (int i = 0; i < NX; ++i)
    for (int j = 0; j < NX; ++j) p_entries_.add(ax(k + 1) + i, ax(k + 1) + j, JQJ(i, j));
  q_.template segment<NX>(ax(k + 1)) = J.transpose() * (Qk * e);
  if (nh() == 0) return;
  hj_.resize(nh(), NX);
  hj_.noalias() = s_.state_rows * J;
  const int row = state_row(k);
  for (int i = 0; i < nh(); ++i)
    for (int j = 0; j < NX; ++j) a_entries_.add(row + i, ax(k + 1) + j, hj_(i, j));
  he_.resize(nh());
  he_.noalias() = s_.state_rows * e;
  l_.segment(row, nh()) = s_.state_lo - he_;
  u_bound_.segment(row, nh()) = s_.state_hi - he_;
}

// u_min - u_k <= du_k <= u_max - u_k.
template <class Model>
void Mpc<Model>::add_input_box(int k) {
  const int row = box_row(k);
  for (int i = 0; i < NU; ++i) a_entries_.add(row + i, du(k) + i, 1.0);
  l_.template segment<NU>(row) = s_.u_min - u_[k];
  u_bound_.template segment<NU>(row) = s_.u_max - u_[k];
}

// lo_u - C u_k <= C du_k <= hi_u - C u_k.
template <class Model>
void Mpc<Model>::add_input_rows(int k) {
  if (nc() == 0) return;
  const int row = input_row(k);
  for (int i = 0; i < nc(); ++i)
    for (int j = 0; j < NU; ++j) a_entries_.add(row + i, du(k) + j, s_.input_rows(i, j));
  cu_.resize(nc());
  cu_.noalias() = s_.input_rows * u_[k];
  l_.segment(row, nc()) = s_.input_lo - cu_;
  u_bound_.segment(row, nc()) = s_.input_hi - cu_;
}

template <class Model>
void Mpc<Model>::assemble_qp() {
  // Infinite bounds minus a finite nominal stay infinite; keep them exactly so.
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_con(); ++i) {
    if (std::isinf(l_(i))) l_(i) = -inf;
    if (std::isinf(u_bound_(i))) u_bound_(i) = inf;
  }
  p_entries_.assemble(P_, n_var(), n_var());
  a_entries_.assemble(A_, n_con(), n_var());
}

// ---- the SQP -------------------------------------------------------------------------------

// The QP settings of iteration it with what is left of the time budget; false when the budget
// is spent (never before the first iteration, so every solve() takes one SQP step).
template <class Model>
bool Mpc<Model>::qp_settings(Clock::time_point start, int it, optim::QpSettings& qs) const {
  qs = s_.qp;
  if (s_.time_budget <= 0) return true;
  const double left = s_.time_budget - std::chrono::duration<double>(Clock::now() - start).count();
  if (left <= 0 && it > 0) return false;
  qs.time_limit = std::max(left, 1e-6);
  return true;
}

// Hands the QP just built to the solver: set up once, later updated in place (the sparsity
// pattern never changes) and warm-started from the previous duals.
template <class Model>
optim::QpStatus Mpc<Model>::load_qp(const optim::QpSettings& qs) {
  if (!qp_ready_) {
    const optim::QpStatus st = qp_.setup(P_, q_, A_, l_, u_bound_, qs);
    qp_ready_ = st != optim::QpStatus::InvalidInput;
    return st;
  }
  optim::QpStatus st = qp_.update_settings(qs);
  if (st != optim::QpStatus::InvalidInput) st = qp_.update_matrices(P_, A_);
  if (st != optim::QpStatus::InvalidInput) st = qp_.update_vectors(q_, l_, u_bound_);
  zero_x_.setZero(n_var());
  qp_.warm_start(zero_x_, qp_.y());
  return st;
}

// u_k <- clamp(u_k + du_k); returns max |du|.
template <class Model>
double Mpc<Model>::apply_step() {
  double step = 0;
  for (int k = 0; k < N(); ++k) {
    const Input d = qp_.x().template segment<NU>(du(k));
    step = std::max(step, d.cwiseAbs().maxCoeff());
    u_[k] = clamp(u_[k] + d);
  }
  return step;
}

// One SQP iteration (steps 1-5 of the header) and what the SQP does next.
template <class Model>
auto Mpc<Model>::sqp_iteration(double t, const G& x0, std::span<const G> x_ref,
                               std::span<const Input> u_ref, Clock::time_point start, int it)
    -> SqpNext {
  rollout(t, x0);
  build_qp(t, x_ref, u_ref);
  optim::QpSettings qs;
  if (!qp_settings(start, it, qs)) return SqpNext::Finish;
  if (const optim::QpStatus st = load_qp(qs); st == optim::QpStatus::InvalidInput) {
    info_.status = MpcStatus::QpFailed;
    info_.qp_status = st;
    return SqpNext::Abort;
  }
  const optim::QpInfo& qi = qp_.solve();
  info_.qp_status = qi.status;
  info_.qp_iterations += qi.iterations;
  info_.sqp_iterations = it + 1;
  if (qi.status == optim::QpStatus::PrimalInfeasible) {
    info_.status = MpcStatus::Infeasible;
    return SqpNext::Abort;
  }
  const bool usable =
      qi.status == optim::QpStatus::Solved ||
      ((qi.status == optim::QpStatus::MaxIterations || qi.status == optim::QpStatus::TimeLimit) &&
       qp_.x().allFinite());
  if (!usable) {
    info_.status = MpcStatus::QpFailed;
    return SqpNext::Abort;
  }
  info_.step_norm = apply_step();
  if (qi.status == optim::QpStatus::Solved && info_.step_norm <= s_.sqp_tolerance) {
    info_.status = MpcStatus::Solved;
    return SqpNext::Finish;
  }
  info_.status = MpcStatus::NotConverged;
  return SqpNext::Iterate;
}

template <class Model>
typename Mpc<Model>::Input Mpc<Model>::solve(double t, const G& x0, std::span<const G> x_ref,
                                             std::span<const Input> u_ref) {
  const auto start = Clock::now();
  info_ = MpcInfo{};
  start_plan(t, u_ref);
  if (!valid(x0, x_ref, u_ref)) {
    info_.status = MpcStatus::InvalidInput;
    return u_[0];
  }
  for (int it = 0; it < s_.max_sqp_iterations; ++it) {
    const SqpNext next = sqp_iteration(t, x0, x_ref, u_ref, start, it);
    if (next == SqpNext::Abort) return u_[0];  // the plan as it was (see Failure above)
    if (next == SqpNext::Finish) break;
  }
  rollout(t, x0);
  return u_[0];
}

template <class Model>
double Mpc<Model>::cost(double t, const G& x0, std::span<const G> x_ref,
                        std::span<const Input> u_ref, std::span<const Input> u) const {
  double c = 0;
  G x = x0;
  for (int k = 0; k < N(); ++k) {
    const Input du = u[k] - u_ref[k];
    c += du.dot(s_.R * du);
    x = step(t + k * s_.dt, x, u[k]);
    const typename G::Tangent e = x.rminus(x_ref[k + 1]);
    c += e.dot((k + 1 == N() ? s_.Qf : s_.Q) * e);
  }
  return c;
}

}  // namespace liekit::control

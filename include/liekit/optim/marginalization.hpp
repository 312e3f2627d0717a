// Marginalization (reference notes 18.3-18.8): remove variables from a Problem and replace the
// factors that touched them by one linear(ized) prior on their Markov blanket.
//
//   auto m = liekit::optim::marginalize(problem, {v_old.index});            // global frame
//   auto m = liekit::optim::marginalize_local<SE3d>(problem, {v_old.index});  // local frame
//   // build the next problem without v_old and the blocks m.removed_blocks, then
//   next.add_residual(m.prior, {indices of m.blanket's variables in `next`});
//
// With the blocks F that read a removed variable, evaluated at the current values mu (losses
// applied), the quadratic model 0.5 |r + J e|^2 of their cost in e = x (-) mu has the
// information form eta^T e + 0.5 e^T Lambda e, Lambda = J^T J, eta = J^T r (18.4).  Split e into
// the blanket a and the removed b: the Schur complement
//     Lambda~ = Lambda_aa - Lambda_ab Lambda_bb^+ Lambda_ba,   eta~ = eta_a - Lambda_ab Lambda_bb^+
//     eta_b
// is the information of a once b is minimized out (18.5).  With Lambda~ = U D U^T over its
// eigenvalues above `rank_tolerance` lambda_max (18.7: Lambda~ is singular whenever the blanket
// keeps a gauge freedom), the prior is
//     r = sqrt(D) U^T (e - gamma),   gamma = -U D^-1 U^T eta~,
// whose 0.5 |r|^2 equals eta~^T e + 0.5 e^T Lambda~ e up to a constant, so the reduced problem
// has the same minimizer, and the same gradient at mu, as the full one to first order.
//
// Frames.  Global (18.6): e_i = log(mu_i^-1 x_i), the right choice when the removed factors
// carry absolute information (a prior, a GPS fix).  Local (18.8): for blankets of one group type
// whose factors are invariant to a rigid motion of the whole graph (relative poses, landmark
// observations), e_i = log(mu_0i^-1 x_0^-1 x_i) with mu_0i = mu_0^-1 mu_i, relative to an anchor
// x_0 of the blanket: the prior then moves with the graph instead of pinning it where it was
// linearized.  Lambda~ of such factors has the whole-graph motion in its null space, so it is
// determined by its slice e_0 = 0, where e_i = e_local_i to first order: the local prior uses
// Lambda~ and eta~ without the anchor's rows and columns.
//
// Constant variables in a blanket are left out (they do not move); removed variables must not be
// constant.  The prior's Jacobians are sqrt(D) U^T times dr_expinv(e_i) (global) or the
// RelativePose Jacobians (local), so it is exact for the solver as any other block.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "../detail/checks.hpp"
#include "evaluator.hpp"
#include "problem.hpp"

namespace liekit::optim {

struct MarginalizationOptions {
  double rank_tolerance = 1e-9;  // eigenvalues of Lambda~ (and Lambda_bb) below this * max drop
};

namespace detail {

// The prior r = S (e(x) - gamma) on n variables, e_i = x_i (-) mu_i; S = sqrt(D) U^T.
class GlobalPrior final : public ResidualFunction {
 public:
  GlobalPrior(std::vector<int> tangent_sizes, std::vector<Eigen::VectorXd> mu,
              std::vector<Problem::Minus> minus, Eigen::MatrixXd S, Eigen::VectorXd gamma)
      : ResidualFunction(static_cast<int>(S.rows()), std::move(tangent_sizes)),
        mu_(std::move(mu)),
        minus_(std::move(minus)),
        S_(std::move(S)),
        gamma_(std::move(gamma)) {}

  bool evaluate(const double* const* x, double* r, double* const* J) const override {
    const auto& sizes = tangent_sizes();
    Eigen::VectorXd e(gamma_.size());
    Eigen::MatrixXd Jm;
    int off = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const int d = sizes[i];
      Jm.resize(d, d);
      minus_[i](x[i], mu_[i].data(), e.data() + off, J && J[i] ? Jm.data() : nullptr);
      if (J && J[i]) {
        Eigen::Map<JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>(J[i], S_.rows(), d) =
            S_.middleCols(off, d) * Jm;
      }
      off += d;
    }
    Eigen::Map<Eigen::VectorXd>(r, S_.rows()) = S_ * (e - gamma_);
    return e.allFinite();
  }

 private:
  std::vector<Eigen::VectorXd> mu_;
  std::vector<Problem::Minus> minus_;
  Eigen::MatrixXd S_;
  Eigen::VectorXd gamma_;
};

// The local-frame prior on (x_0, x_1, ..., x_n) of one group G: e_i = log(mu_0i^-1 x_0^-1 x_i).
template <class G>
class LocalPrior final : public ResidualFunction {
 public:
  LocalPrior(int n, std::vector<G> mu_0i, Eigen::MatrixXd S, Eigen::VectorXd gamma)
      : ResidualFunction(static_cast<int>(S.rows()), std::vector<int>(n + 1, G::Dof)),
        mu_0i_inv_(std::move(mu_0i)),
        S_(std::move(S)),
        gamma_(std::move(gamma)) {
    for (G& m : mu_0i_inv_) m = m.inverse();
  }

  bool evaluate(const double* const* x, double* r, double* const* J) const override {
    using Jacobian = typename G::Jacobian;
    const Eigen::Map<const G> x0(x[0]);
    const int n = static_cast<int>(mu_0i_inv_.size()), m = static_cast<int>(S_.rows());
    Eigen::VectorXd e(n * G::Dof);
    Eigen::MatrixXd J0 = Eigen::MatrixXd::Zero(n * G::Dof, G::Dof);
    for (int i = 0; i < n; ++i) {
      const G ab = x0.between(Eigen::Map<const G>(x[i + 1]));
      Jacobian J_log;
      const bool want = J && (J[0] || J[i + 1]);
      e.segment<G::Dof>(i * G::Dof) =
          (mu_0i_inv_[static_cast<std::size_t>(i)] * ab).log(want ? &J_log : nullptr);
      if (!want) continue;
      if (J[i + 1]) {
        Eigen::Map<JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>(J[i + 1], m, G::Dof) =
            S_.middleCols(i * G::Dof, G::Dof) * J_log;
      }
      if (J[0]) J0.middleRows<G::Dof>(i * G::Dof) = -J_log * ab.inverse().Ad();
    }
    if (J && J[0])
      Eigen::Map<JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>(J[0], m, G::Dof) = S_ * J0;
    Eigen::Map<Eigen::VectorXd>(r, m) = S_ * (e - gamma_);
    return e.allFinite();
  }

 private:
  std::vector<G> mu_0i_inv_;
  Eigen::MatrixXd S_;
  Eigen::VectorXd gamma_;
};

// A symmetric matrix's eigenvectors and eigenvalues above tolerance * lambda_max.
inline void range(const Eigen::MatrixXd& A, double tolerance, Eigen::MatrixXd& U,
                  Eigen::VectorXd& d) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& l = eig.eigenvalues();
  const double cut = tolerance * std::max(l.size() ? l(l.size() - 1) : 0.0, 0.0);
  int k = 0;
  while (k < l.size() && !(l(k) > cut)) ++k;
  const int r = static_cast<int>(l.size()) - k;
  U = eig.eigenvectors().rightCols(r);
  d = l.tail(r);
}

}  // namespace detail

struct Marginalization {
  std::shared_ptr<const ResidualFunction> prior;  // on `blanket`, in that order (null: empty)
  std::vector<int> blanket;                       // variables of the problem the prior reads
  std::vector<int> removed_blocks;  // the blocks it replaces (all that read a removed variable)
  Eigen::MatrixXd information;      // Lambda~ over the blanket's tangents (Local: no anchor)
  Eigen::VectorXd eta;              // eta~
  int rank = 0;                     // rows of the prior
};

namespace detail {

// The removed variables as flags over the problem's; throws for an unknown or constant one.
inline std::vector<char> removed_flags(const Problem& problem, const std::vector<int>& removed) {
  using liekit::detail::require;
  require(!removed.empty(), "optim::marginalize", "no variable to remove");
  const int nv = problem.num_variables();
  std::vector<char> is_removed(static_cast<std::size_t>(nv), 0);
  for (const int v : removed) {
    require(v >= 0 && v < nv, "optim::marginalize", "variable ", v, " is not in the problem");
    require(!problem.variable(v).constant, "optim::marginalize", "variable ", v,
            " is constant: nothing to marginalize");
    is_removed[static_cast<std::size_t>(v)] = 1;
  }
  return is_removed;
}

// The blocks F that read a removed variable (out.removed_blocks) and the free variables they
// read besides, the Markov blanket (out.blanket, sorted).
inline void find_blanket(const Problem& problem, const std::vector<char>& is_removed,
                         Marginalization& out) {
  for (int k = 0; k < problem.num_residual_blocks(); ++k) {
    const auto& vars = problem.block(k).variables;
    if (std::none_of(vars.begin(), vars.end(),
                     [&](int v) { return is_removed[static_cast<std::size_t>(v)] != 0; })) {
      continue;
    }
    out.removed_blocks.push_back(k);
    for (const int v : vars) {
      if (!is_removed[static_cast<std::size_t>(v)] && !problem.variable(v).constant &&
          std::find(out.blanket.begin(), out.blanket.end(), v) == out.blanket.end()) {
        out.blanket.push_back(v);
      }
    }
  }
  std::sort(out.blanket.begin(), out.blanket.end());
}

// Where each variable's tangent sits in the stack e = (a, b): the blanket a, then the removed b.
struct Stack {
  std::vector<int> position;  // by problem variable; -1: not in the stack
  int na = 0, n = 0;          // size of a, of the whole stack
};

inline Stack stack_layout(const Problem& problem, const std::vector<int>& blanket,
                          const std::vector<int>& removed) {
  Stack s;
  s.position.assign(static_cast<std::size_t>(problem.num_variables()), -1);
  for (const int v : blanket) {
    s.position[static_cast<std::size_t>(v)] = s.na;
    s.na += problem.variable(v).tangent_size;
  }
  s.n = s.na;
  for (const int v : removed) {
    s.position[static_cast<std::size_t>(v)] = s.n;
    s.n += problem.variable(v).tangent_size;
  }
  return s;
}

// The given blocks alone, over copies of their variables' values in `values` (one slot per
// problem variable), so that evaluating them leaves the callers' storage untouched.
inline Problem copy_blocks(const Problem& problem, const std::vector<int>& blocks,
                           std::vector<std::vector<double>>& values) {
  Problem sub;
  values.assign(static_cast<std::size_t>(problem.num_variables()), {});
  std::vector<int> sub_index(static_cast<std::size_t>(problem.num_variables()), -1);
  for (const int k : blocks) {
    const Problem::Block& b = problem.block(k);
    std::vector<int> vars;
    for (const int v : b.variables) {
      auto& slot = values[static_cast<std::size_t>(v)];
      if (sub_index[static_cast<std::size_t>(v)] < 0) {
        const Problem::Variable& var = problem.variable(v);
        slot.assign(var.data, var.data + var.ambient_size);
        const int id = sub.add_variable_like(var, slot.data());
        if (var.constant) sub.set_constant(Var<void>{id});
        sub_index[static_cast<std::size_t>(v)] = id;
      }
      vars.push_back(sub_index[static_cast<std::size_t>(v)]);
    }
    const int kk = sub.add_residual(b.function, vars);
    sub.set_loss(kk, b.loss);
  }
  return sub;
}

// Lambda = J^T J and eta = J^T r of the blocks at the current values, over the stack (18.4).
inline void linearize(const Problem& problem, const std::vector<int>& blocks, const Stack& stack,
                      Eigen::MatrixXd& H, Eigen::VectorXd& g) {
  H = Eigen::MatrixXd::Zero(stack.n, stack.n);
  g = Eigen::VectorXd::Zero(stack.n);
  std::vector<std::vector<double>> values;
  const Problem sub = copy_blocks(problem, blocks, values);
  Evaluator e(sub);
  Eigen::VectorXd r;
  using Block = Eigen::Map<const JacobianBlock<Eigen::Dynamic, Eigen::Dynamic>>;
  const bool ok = e.evaluate(e.gather(), r, [&](int k, const double* const* J) {
    const std::vector<int>& vars = problem.block(blocks[static_cast<std::size_t>(k)]).variables;
    const int m = sub.block(k).function->num_residuals();
    const Eigen::Map<const Eigen::VectorXd> rk(r.data() + e.row_offset(k), m);
    for (std::size_t i = 0; i < vars.size(); ++i) {
      if (J[i] == nullptr) continue;
      const int pi = stack.position[static_cast<std::size_t>(vars[i])];
      const int di = problem.variable(vars[i]).tangent_size;
      const Block Ji(J[i], m, di);
      g.segment(pi, di) += Ji.transpose() * rk;
      for (std::size_t j = 0; j < vars.size(); ++j) {
        if (J[j] == nullptr) continue;
        const int dj = problem.variable(vars[j]).tangent_size;
        const Block Jj(J[j], m, dj);
        H.block(pi, stack.position[static_cast<std::size_t>(vars[j])], di, dj) +=
            Ji.transpose() * Jj;
      }
    }
  });
  liekit::detail::require(
      ok && r.allFinite() && H.allFinite(), "optim::marginalize",
      "a removed block cannot be evaluated (or is not finite) at the current values");
}

// Lambda~ and eta~ of the blanket (the first na entries of the stack) once the rest is
// minimized out (18.5), over a pseudo-inverse of Lambda_bb: a removed variable its factors leave
// partly undetermined contributes nothing in those directions.
inline void complement(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int na, double tolerance,
                       Marginalization& out) {
  const int nb = static_cast<int>(H.rows()) - na;
  Eigen::MatrixXd Ub;
  Eigen::VectorXd db;
  range(H.bottomRightCorner(nb, nb), tolerance, Ub, db);
  const Eigen::MatrixXd W = H.topRightCorner(na, nb) * Ub;  // Lambda_ab U_b
  out.information = H.topLeftCorner(na, na) - W * db.cwiseInverse().asDiagonal() * W.transpose();
  out.eta = g.head(na) - W * db.cwiseInverse().asDiagonal() * (Ub.transpose() * g.tail(nb));
}

// Lambda~ and eta~ of the blanket once `removed` is minimized out (the prior is left to the
// callers below).
inline Marginalization schur(const Problem& problem, const std::vector<int>& removed,
                             const MarginalizationOptions& options) {
  const std::vector<char> is_removed = removed_flags(problem, removed);
  Marginalization out;
  find_blanket(problem, is_removed, out);
  const Stack stack = stack_layout(problem, out.blanket, removed);
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  linearize(problem, out.removed_blocks, stack, H, g);
  complement(H, g, stack.na, options.rank_tolerance, out);
  return out;
}

// r = sqrt(D) U^T (e - gamma) from the information form (18.6, 18.7).
inline void square_root(const Eigen::MatrixXd& information, const Eigen::VectorXd& eta,
                        double tolerance, Eigen::MatrixXd& S, Eigen::VectorXd& gamma) {
  Eigen::MatrixXd U;
  Eigen::VectorXd d;
  range(information, tolerance, U, d);
  gamma = -U * (d.cwiseInverse().asDiagonal() * (U.transpose() * eta));
  S = d.cwiseSqrt().asDiagonal() * U.transpose();
}

}  // namespace detail

// Marginalizes `removed` out of `problem` at the variables' current values, prior in the global
// frame (see the top of the file).  The caller's values are not changed.
inline Marginalization marginalize(const Problem& problem, const std::vector<int>& removed,
                                   const MarginalizationOptions& options = {}) {
  Marginalization out = detail::schur(problem, removed, options);
  if (out.blanket.empty()) return out;
  Eigen::MatrixXd S;
  Eigen::VectorXd gamma;
  detail::square_root(out.information, out.eta, options.rank_tolerance, S, gamma);
  out.rank = static_cast<int>(S.rows());
  if (out.rank == 0) return out;  // the removed factors told nothing about the blanket
  std::vector<int> sizes;
  std::vector<Eigen::VectorXd> mu;
  std::vector<Problem::Minus> minus;
  for (const int v : out.blanket) {
    const Problem::Variable& var = problem.variable(v);
    sizes.push_back(var.tangent_size);
    mu.emplace_back(Eigen::Map<const Eigen::VectorXd>(var.data, var.ambient_size));
    minus.push_back(var.minus);
  }
  out.prior = std::make_shared<detail::GlobalPrior>(std::move(sizes), std::move(mu),
                                                    std::move(minus), S, gamma);
  return out;
}

// The same with the prior in the local frame of `anchor` (18.8), for a blanket of variables of
// group G only; `anchor` (a blanket variable; -1: the first) comes first in out.blanket.
template <LieGroupType G_>
Marginalization marginalize_local(const Problem& problem, const std::vector<int>& removed,
                                  int anchor = -1, const MarginalizationOptions& options = {}) {
  using G = typename G_::Group;
  using liekit::detail::require;
  Marginalization out = detail::schur(problem, removed, options);
  require(out.blanket.size() >= 2, "optim::marginalize_local",
          "a local-frame prior needs a blanket of at least two variables");
  for (const int v : out.blanket) {
    require(problem.variable(v).type == detail::type_tag<G>(), "optim::marginalize_local",
            "blanket variable ", v, " is not of the group the prior is written in");
  }
  if (anchor < 0) anchor = out.blanket.front();
  const auto it = std::find(out.blanket.begin(), out.blanket.end(), anchor);
  require(it != out.blanket.end(), "optim::marginalize_local", "the anchor ", anchor,
          " is not in the blanket");
  // Drop the anchor's rows and columns: the slice e_0 = 0 (see the top of the file).
  const int a = static_cast<int>(it - out.blanket.begin()), na = out.eta.size() / G::Dof;
  Eigen::VectorXi keep((na - 1) * G::Dof);
  for (int i = 0, k = 0; i < na * G::Dof; ++i) {
    if (i / G::Dof != a) keep(k++) = i;
  }
  out.information = Eigen::MatrixXd(out.information(keep, keep));
  out.eta = Eigen::VectorXd(out.eta(keep));
  out.blanket.erase(it);
  out.blanket.insert(out.blanket.begin(), anchor);

  Eigen::MatrixXd S;
  Eigen::VectorXd gamma;
  detail::square_root(out.information, out.eta, options.rank_tolerance, S, gamma);
  out.rank = static_cast<int>(S.rows());
  if (out.rank == 0) return out;
  const Eigen::Map<const G> mu0(problem.variable(anchor).data);
  std::vector<G> mu_0i;
  for (std::size_t i = 1; i < out.blanket.size(); ++i) {
    mu_0i.push_back(mu0.between(Eigen::Map<const G>(problem.variable(out.blanket[i]).data)));
  }
  out.prior = std::make_shared<detail::LocalPrior<G>>(static_cast<int>(mu_0i.size()),
                                                      std::move(mu_0i), S, gamma);
  return out;
}

}  // namespace liekit::optim

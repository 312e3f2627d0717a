// Least-squares problems over liekit groups: min 0.5 sum_k |r_k(x_{k,1}, ..., x_{k,j})|^2
// (reference notes (17.1)), with variables on any group (Bundles and Rn included) and residual
// blocks that each read a few of them.  Both solvers (optim/lm_dense.hpp through solve_dense()
// below, optim/lm_sparse.hpp) and the covariance (optim/covariance.hpp) work on a Problem.
//
//   liekit::optim::Problem problem;
//   auto a = problem.add_variable(pose_a);            // Var<SE3d>; pose_a is the user's storage
//   auto b = problem.add_variable(pose_b);
//   problem.add_analytic_residual<6>(Between{z}, a, b);
//   problem.set_constant(a);                          // fixes the gauge
//
// Variables stay in the caller's storage, as in Ceres: the problem keeps a pointer to the
// coefficients (owned groups or Eigen::Map<G> over raw memory) and the solvers write the result
// back there.  Steps are x (+) delta = x exp(delta), so every Jacobian is a right Jacobian
// dr/d(delta) at delta = 0 (reference notes (17.12)); the tangent of a Bundle is the stack of its
// parts' tangents.
//
// Residuals.  Analytic: a functor
//     bool operator()(const G1& x1, ..., Eigen::Matrix<double, M, 1>& r,
//                     Eigen::Matrix<double, M, G1::Dof>* J1, ...) const;
// whose J_i are null when not wanted (constant variables, cost-only evaluations).  Automatic, by
// ceres::Jet: liekit::optim::add_autodiff_residual in liekit/ceres/problem_autodiff.hpp (the Ceres
// layer; Problem itself needs no Ceres).  Any other ResidualFunction through add_residual.  A
// functor returns false where r cannot be evaluated; a solver then rejects the trial point.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <memory>
#include <tuple>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "../detail/checks.hpp"
#include "../lie_group_base.hpp"
#include "lm_dense.hpp"
#include "loss.hpp"

namespace liekit::optim {

// A typed handle to a variable of a Problem.
template <class G>
struct Var {
  int index = -1;
};

// Row-major Jacobian blocks, the layout every residual writes.
template <int Rows, int Cols>
using JacobianBlock =
    Eigen::Matrix<double, Rows, Cols, (Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;

// A residual block with type-erased variables.  x[i] holds the coefficients of variable i and
// J[i], when not null, receives dr/d(delta_i) row-major (num_residuals x tangent_sizes[i]).
class ResidualFunction {
 public:
  ResidualFunction(int num_residuals, std::vector<int> tangent_sizes)
      : num_residuals_(num_residuals), tangent_sizes_(std::move(tangent_sizes)) {}
  virtual ~ResidualFunction() = default;
  virtual bool evaluate(const double* const* x, double* r, double* const* J) const = 0;

  int num_residuals() const { return num_residuals_; }
  const std::vector<int>& tangent_sizes() const { return tangent_sizes_; }

 private:
  int num_residuals_;
  std::vector<int> tangent_sizes_;
};

namespace problem_detail {

template <class G>
const void* type_tag() {
  static const char tag = 0;  // one address per group type
  return &tag;
}

template <class G>
void plus(const double* x, const double* delta, double* out) {
  const typename G::Group y =
      Eigen::Map<const typename G::Group>(x).rplus(Eigen::Map<const typename G::Tangent>(delta));
  Eigen::Map<typename G::Coeffs> o(out);
  o = y.coeffs();
}

template <class G>
void coordinates(const double* x, double* out) {
  Eigen::Map<typename G::Tangent> o(out);
  o = Eigen::Map<const typename G::Group>(x).log();
}

// e = x (-) mu = log(mu^-1 x) and, when J is not null, de/d(delta) = dr_expinv(e) (column-major).
template <class G>
void minus(const double* x, const double* mu, double* e, double* J) {
  using Group = typename G::Group;
  typename Group::Jacobian Je;
  Eigen::Map<typename G::Tangent> out(e);
  out = Eigen::Map<const Group>(x).rminus(Eigen::Map<const Group>(mu), J ? &Je : nullptr);
  if (J) {
    Eigen::Map<typename Group::Jacobian> out_J(J);
    out_J = Je;
  }
}

template <int M, class... Gs>
constexpr int check_sizes() {
  static_assert(M > 0, "residual blocks have a fixed positive size");
  static_assert(sizeof...(Gs) > 0, "a residual reads at least one variable");
  static_assert((std::is_same_v<typename Gs::Scalar, double> && ...), "variables are double");
  return 0;
}

template <int M, class F, class... Gs>
class Analytic final : public ResidualFunction {
 public:
  explicit Analytic(F f) : ResidualFunction(M, {Gs::Dof...}), f_(std::move(f)) {}

  bool evaluate(const double* const* x, double* r, double* const* J) const override {
    return call(x, r, J, std::index_sequence_for<Gs...>());
  }

 private:
  template <std::size_t... I>
  bool call(const double* const* x, double* r, double* const* J, std::index_sequence<I...>) const {
    Eigen::Matrix<double, M, 1> rv;
    std::tuple<Eigen::Matrix<double, M, Gs::Dof>...> blocks;
    const bool ok = f_(typename Gs::Group(Eigen::Map<const typename Gs::Group>(x[I]))..., rv,
                       (J[I] != nullptr ? &std::get<I>(blocks) : nullptr)...);
    if (!ok) return false;
    Eigen::Map<Eigen::Matrix<double, M, 1>> rm(r);
    rm = rv;
    (write<I>(std::get<I>(blocks), J[I]), ...);
    return true;
  }
  template <std::size_t I, class B>
  static void write(const B& block, double* out) {
    if (out == nullptr) return;
    Eigen::Map<JacobianBlock<M, B::ColsAtCompileTime>> m(out);
    m = block;
  }

  F f_;
};

}  // namespace problem_detail

class Problem {
 public:
  using Minus = void (*)(const double* x, const double* mu, double* e, double* J);
  struct Variable {
    double* data = nullptr;  // the caller's coefficients
    int ambient_size = 0;    // RepSize
    int tangent_size = 0;    // Dof
    bool constant = false;
    const void* type = nullptr;
    void (*plus)(const double* x, const double* delta, double* out) = nullptr;
    void (*coordinates)(const double* x, double* out) = nullptr;
    Minus minus = nullptr;
  };
  struct Block {
    std::shared_ptr<const ResidualFunction> function;
    std::vector<int> variables;
    std::shared_ptr<const Loss> loss;  // null: plain 0.5 |r|^2
  };

  Problem() = default;
  Problem(Problem&&) = default;
  Problem& operator=(Problem&&) = default;

  // Registers the caller's element x (an owned group or a Map over double).  Adding the same
  // storage twice returns the same variable; as another group type it is an error.
  template <LieGroupType G>
  Var<typename G::Group> add_variable(G& x) {
    using Group = typename G::Group;
    static_assert(std::is_same_v<typename Group::Scalar, double>, "variables are double");
    static_assert(!std::is_const_v<std::remove_pointer_t<decltype(x.data())>>,
                  "a variable must be writable (not a Map<const G>)");
    return add_variable<Group>(x.data());
  }

  // Registers G's coefficients at data (a Ceres-style parameter block).
  template <LieGroupType G>
  Var<G> add_variable(double* data) {
    static_assert(std::is_same_v<typename G::Scalar, double>, "variables are double");
    return Var<G>{
        add_variable_like(Variable{data, G::RepSize, G::Dof, false, problem_detail::type_tag<G>(),
                                   &problem_detail::plus<G>, &problem_detail::coordinates<G>,
                                   &problem_detail::minus<G>},
                          data)};
  }

  // A variable of the same group as `like` (another problem's), at data; not constant.
  int add_variable_like(const Variable& like, double* data) {
    liekit::detail::require(data != nullptr, "optim::Problem", "null variable storage");
    if (const auto it = index_.find(data); it != index_.end()) {
      liekit::detail::require(variables_[it->second].type == like.type, "optim::Problem",
                              "storage added again as another group type");
      return it->second;
    }
    Variable v = like;
    v.data = data;
    v.constant = false;
    variables_.push_back(v);
    const int id = static_cast<int>(variables_.size()) - 1;
    index_.emplace(data, id);
    return id;
  }

  // A constant variable keeps its value; its Jacobians are never asked for.
  template <class G>
  void set_constant(Var<G> v, bool constant = true) {
    variable_at(v.index).constant = constant;
  }

  // r = f(x_1, ..., x_j) with the Jacobians f computes (see the top of the file).
  template <int M, class F, class... Gs>
  int add_analytic_residual(F f, Var<Gs>... vars) {
    problem_detail::check_sizes<M, Gs...>();
    return add_block(std::make_unique<problem_detail::Analytic<M, F, Gs...>>(std::move(f)),
                     {vars.index...});
  }

  // Any ResidualFunction over variables given by index; sizes are checked.  Shared, so one
  // function (a marginalization prior, say) can serve several problems.
  int add_residual(std::shared_ptr<const ResidualFunction> function, std::vector<int> variables) {
    liekit::detail::require(function != nullptr, "optim::Problem", "null residual function");
    return add_block(std::move(function), std::move(variables));
  }

  // Block k costs 0.5 rho(|r_k|^2) (optim/loss.hpp); null restores the plain square.
  void set_loss(int k, std::shared_ptr<const Loss> loss) {
    liekit::detail::require(k >= 0 && k < num_residual_blocks(), "optim::Problem", "block ", k,
                            " is not in this problem");
    blocks_[static_cast<std::size_t>(k)].loss = std::move(loss);
  }

  int num_variables() const { return static_cast<int>(variables_.size()); }
  int num_residual_blocks() const { return static_cast<int>(blocks_.size()); }
  const Variable& variable(int i) const { return variables_.at(static_cast<std::size_t>(i)); }
  const Block& block(int k) const { return blocks_.at(static_cast<std::size_t>(k)); }
  int num_residuals() const { return num_residuals_; }

  // Sum of the tangent sizes of the variables that are not constant: the solvers' n.
  int tangent_dim() const {
    int n = 0;
    for (const Variable& v : variables_) n += v.constant ? 0 : v.tangent_size;
    return n;
  }

 private:
  Variable& variable_at(int i) {
    liekit::detail::require(i >= 0 && i < num_variables(), "optim::Problem", "variable ", i,
                            " is not in this problem");
    return variables_[static_cast<std::size_t>(i)];
  }

  int add_block(std::shared_ptr<const ResidualFunction> function, std::vector<int> variables) {
    const auto& sizes = function->tangent_sizes();
    liekit::detail::require(sizes.size() == variables.size(), "optim::Problem", "residual reads ",
                            sizes.size(), " variables, given ", variables.size());
    liekit::detail::require(function->num_residuals() > 0, "optim::Problem", "residual of size 0");
    for (std::size_t i = 0; i < variables.size(); ++i) {
      const Variable& v = variable_at(variables[i]);
      liekit::detail::require(v.tangent_size == sizes[i], "optim::Problem", "variable ",
                              variables[i], " has tangent size ", v.tangent_size,
                              ", the residual expects ", sizes[i]);
      for (std::size_t j = 0; j < i; ++j) {
        liekit::detail::require(variables[j] != variables[i], "optim::Problem", "variable ",
                                variables[i], " appears twice in one residual");
      }
    }
    num_residuals_ += function->num_residuals();
    blocks_.push_back(Block{std::move(function), std::move(variables), nullptr});
    return static_cast<int>(blocks_.size()) - 1;
  }

  std::vector<Variable> variables_;
  std::vector<Block> blocks_;
  std::unordered_map<const double*, int> index_;
  int num_residuals_ = 0;
};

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
    loss_detail::weight(loss, rv.squaredNorm(), w, dw);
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

// The two functions below, like the solvers' entry points, are templates on an unused int so
// that only the translation units that call them instantiate the Eigen code inside: with them
// inline, this header alone compiled in 10.5 s at -O3 in every includer (now 3.9 s).

// r and the dense Jacobian (free variables, in order of addition) at the callers' values.
template <int = 0>
bool evaluate(const Problem& problem, Eigen::VectorXd& r, Eigen::MatrixXd* J = nullptr) {
  Evaluator e(problem);
  return e.evaluate_dense(e.gather(), r, J);
}

// The dense solver (Moré's LM, optim/lm_dense.hpp) on a Problem: the xtol test measures x in
// the chart log(x) of each variable.  The solution is written to the callers' storage unless
// the solve failed at the start.
template <int = 0>
Summary solve_dense(Problem& problem, const Options& options = Options()) {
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

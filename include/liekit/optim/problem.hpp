// Least-squares problems over liekit groups: min 0.5 sum_k |r_k(x_{k,1}, ..., x_{k,j})|^2
// (reference notes (17.1)), with variables on any group (Bundles and Rn included) and residual
// blocks that each read a few of them.  Both solvers (solve_dense in optim/lm_dense.hpp,
// solve_sparse in optim/lm_sparse.hpp), the covariance and the marginalization work on a Problem.
// This header holds the types only (Problem, Var, ResidualFunction): evaluating a problem is
// optim/evaluator.hpp, solving it the solver headers.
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

namespace detail {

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

}  // namespace detail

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
        add_variable_like(Variable{data, G::RepSize, G::Dof, false, detail::type_tag<G>(),
                                   &detail::plus<G>, &detail::coordinates<G>, &detail::minus<G>},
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
    detail::check_sizes<M, Gs...>();
    return add_block(std::make_unique<detail::Analytic<M, F, Gs...>>(std::move(f)),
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

}  // namespace liekit::optim

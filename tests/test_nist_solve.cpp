// The NIST StRD nonlinear regression problems (benchmarks/nist/nist.hpp) solved as
// optim::Problems: one variable Rn<double, N> holding the parameters and one autodiff residual
// block of size 1 per observation, by solve_dense from both NIST starts, with the options of
// benchmarks/nist_lm.cpp; and by solve_sparse from both starts of two quick problems.  Every
// parameter must reach NIST's pass mark, LRE >= 6 against the certified values, and so must the
// residual sum of squares, with one exception documented at Lanczos1.  Cases whose data file is
// not in <LIEKIT_SHARED_DATA_DIR>/nist skip (the folder holds 19 of the 27 problems here, and
// none on a machine without ../shared).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "liekit/ceres/problem_autodiff.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/rn.hpp"
#include "nist/lm.hpp"
#include "nist/nist.hpp"

namespace test_nist_solve {

namespace fs = std::filesystem;
namespace nist = liekit::nist;
using liekit::Rebind;
using liekit::optim::add_autodiff_residual;

// NIST's pass mark: 6 correct significant digits.
constexpr double kMinLre = 6.0;

fs::path nist_dir() {
  return fs::path(LIEKIT_SHARED_DATA_DIR) / "nist";
}

// Observation i's residual, for the parameters held in an Rn<T, N>.
template <class M>
struct Observation {
  const nist::Problem* problem;
  Eigen::Index i;
  template <class T>
  bool operator()(const Rebind<liekit::Rn<double, M::NumParams>, T>& b, T* r) const {
    r[0] = nist::residual<M>(b.coeffs().data(), *problem, i);
    return true;
  }
};

liekit::optim::SparseOptions sparse_options() {
  liekit::optim::SparseOptions o;
  o.ftol = 1e-15;
  o.gtol = 1e-15;
  o.xtol = 1e-15;
  o.max_iterations = 1000;
  return o;
}

struct Solution {
  Eigen::VectorXd params;
  liekit::optim::TerminationReason termination;
  std::string message;
  int iterations = 0;
};

// Solves p with model M from start by the dense (sparse = false) or the sparse LM.
template <class M>
Solution solve(const nist::Problem& p, const Eigen::VectorXd& start, bool sparse) {
  constexpr int N = M::NumParams;
  liekit::Rn<double, N> b = liekit::Rn<double, N>::from_coeffs_unchecked(start);
  liekit::optim::Problem problem;
  const auto v = problem.add_variable(b);
  for (Eigen::Index i = 0; i < p.num_observations(); ++i) {
    add_autodiff_residual<1>(problem, Observation<M>{&p, i}, v);
  }
  Solution out;
  if (sparse) {
    const auto summary = liekit::optim::solve_sparse(problem, sparse_options());
    out.termination = summary.termination;
    out.message = summary.message;
    out.iterations = summary.iterations;
  } else {
    const auto summary = liekit::optim::solve_dense(problem, nist::solver_options(N));
    out.termination = summary.termination;
    out.message = summary.message;
    out.iterations = summary.iterations;
  }
  out.params = b.coeffs();
  return out;
}

// Lanczos1's certified RSS, 1.43e-25, is the fit of data that are its model to 14 digits; a
// residual there is ~8e-14, while y (up to 2.5) is evaluated with an error of a few eps |y|, so
// double cannot give the RSS to 6 digits (nist_lm reaches 2.8-2.9).  The test asserts instead
// what evaluation in double allows: with d_i = 8 eps |y_i| (the error of y_i - f_i),
// |sqrt(rss) - sqrt(certified)| <= |d|, which is |rss - certified| <= 2 sqrt(certified) |d| +
// |d|^2 to first order (3.7e-2 relative here; measured 1.3e-3).
double rss_bound(const nist::Problem& p) {
  const Eigen::VectorXd d = 8.0 * std::numeric_limits<double>::epsilon() * p.y.cwiseAbs();
  return 2.0 * std::sqrt(p.certified_rss) * d.norm() + d.squaredNorm();
}

void check(const nist::Problem& p, const Solution& s) {
  const nist::Model& model = *nist::find_model(p.name);
  const double rss = nist::rss(p, model, s.params);
  EXPECT_TRUE(liekit::optim::converged(s.termination))
      << liekit::optim::to_string(s.termination) << ": " << s.message;
  for (Eigen::Index k = 0; k < s.params.size(); ++k) {
    EXPECT_GE(nist::lre(s.params(k), p.certified_params(k)), kMinLre)
        << "b" << k + 1 << " = " << s.params(k) << ", certified " << p.certified_params(k);
  }
  EXPECT_GE(nist::lre(s.params, p.certified_params), kMinLre);
  if (p.name == "Lanczos1") {
    EXPECT_LE(std::abs(rss - p.certified_rss), rss_bound(p))
        << "rss " << rss << ", certified " << p.certified_rss;
  } else {
    EXPECT_GE(nist::lre(rss, p.certified_rss), kMinLre)
        << "rss " << rss << ", certified " << p.certified_rss;
  }
}

// Reads the problem named name, or returns false when its file is absent.
bool read(const std::string& name, nist::Problem& p) {
  const fs::path path = nist_dir() / (name + ".dat");
  if (!fs::exists(path)) return false;
  p = nist::read_problem(path.string());
  return true;
}

using Case = std::tuple<std::string, int>;  // problem name, NIST start (1 or 2)

std::string case_name(const testing::TestParamInfo<Case>& info) {
  return std::get<0>(info.param) + "_Start" + std::to_string(std::get<1>(info.param));
}

class NistSolve : public testing::TestWithParam<Case> {};

TEST_P(NistSolve, DenseReachesTheCertifiedValues) {
  // named copies, not a structured binding: the lambda below uses them (C++20 lets a lambda
  // capture a binding, Clang 14 does not)
  const std::string name = std::get<0>(GetParam());
  const int start = std::get<1>(GetParam());
  nist::Problem p;
  if (!read(name, p)) GTEST_SKIP() << nist_dir() / (name + ".dat") << " not present";
  ASSERT_EQ(p.starts.size(), 2u);
  ASSERT_TRUE(nist::visit_model(p.name, [&](auto model) {
    using M = decltype(model);
    check(p, solve<M>(p, p.starts[static_cast<std::size_t>(start - 1)], false));
  }));
}

INSTANTIATE_TEST_SUITE_P(All, NistSolve,
                         testing::Combine(testing::ValuesIn(nist::model_names()),
                                          testing::Values(1, 2)),
                         case_name);

// The sparse solver on two problems of two parameters (one dense block), from both starts.
class NistSolveSparse : public testing::TestWithParam<Case> {};

TEST_P(NistSolveSparse, SparseReachesTheCertifiedValues) {
  // named copies, as in DenseReachesTheCertifiedValues
  const std::string name = std::get<0>(GetParam());
  const int start = std::get<1>(GetParam());
  nist::Problem p;
  if (!read(name, p)) GTEST_SKIP() << nist_dir() / (name + ".dat") << " not present";
  ASSERT_TRUE(nist::visit_model(p.name, [&](auto model) {
    using M = decltype(model);
    check(p, solve<M>(p, p.starts[static_cast<std::size_t>(start - 1)], true));
  }));
}

INSTANTIATE_TEST_SUITE_P(Quick, NistSolveSparse,
                         testing::Combine(testing::Values("Misra1a", "DanWood"),
                                          testing::Values(1, 2)),
                         case_name);

}  // namespace test_nist_solve

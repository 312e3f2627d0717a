// optim::Problem: variables in the caller's storage, residual blocks with Jacobians by
// ceres::Jet or by hand, the evaluator the solvers share, and the checks of the factories.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "liekit/ceres/problem_autodiff.hpp"
#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/optim/residuals.hpp"
#include "test_throws.hpp"

namespace test_optim_problem {

using liekit_test::ThrowsNaming;

using liekit::Bundle;
using liekit::R3d;
using liekit::Rebind;
using liekit::SE2d;
using liekit::SE3d;
using liekit::SO3d;
using liekit::optim::add_autodiff_residual;
using liekit::optim::Problem;

// r = log(Z^-1 a^-1 b), generic in the scalar.
template <class G>
struct Between {
  G z;
  template <class T>
  bool operator()(const Rebind<G, T>& a, const Rebind<G, T>& b, T* r) const {
    Eigen::Map<Eigen::Matrix<T, G::Dof, 1>> out(r);
    out = (z.template cast<T>().inverse() * a.inverse() * b).log();
    return true;
  }
};

// A residual of a Bundle and a point: r = R(x) p - t(x) with x = (SO3, R3).
struct BundlePoint {
  Eigen::Vector3d p;
  template <class T>
  bool operator()(const Rebind<Bundle<SO3d, R3d>, T>& x, const Rebind<R3d, T>& q, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = x.template get<0>() * p.cast<T>() - x.template get<1>().coeffs() + q.coeffs();
    return true;
  }
};

// Tolerance for Jet (exact to rounding) against the Richardson-extrapolated central differences
// of numerical_jacobian: error ~eps^(4/5) relative to the derivative size, 1e-9 leaves margin.
constexpr double kNumTol = 1e-9;

TEST(OptimProblem, AutodiffJacobianIsTheRightJacobian) {
  std::mt19937_64 urbg(3);
  SE3d a = SE3d::Random(urbg), b = SE3d::Random(urbg);
  const SE3d z = SE3d::Random(urbg);
  Problem problem;
  auto va = problem.add_variable(a);
  auto vb = problem.add_variable(b);
  add_autodiff_residual<6>(problem, Between<SE3d>{z}, va, vb);
  EXPECT_EQ(problem.num_residuals(), 6);
  EXPECT_EQ(problem.tangent_dim(), 12);

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(liekit::optim::evaluate(problem, r, &J));
  const Between<SE3d> f{z};
  auto r_of = [&](const SE3d& x, const SE3d& y) {
    Eigen::Matrix<double, 6, 1> out;
    f.operator()<double>(x, y, out.data());
    return out;
  };
  EXPECT_TRUE(r.isApprox(r_of(a, b), 1e-15));
  const auto Ja = liekit::numerical_jacobian([&](const SE3d& x) { return r_of(x, b); }, a);
  const auto Jb = liekit::numerical_jacobian([&](const SE3d& y) { return r_of(a, y); }, b);
  EXPECT_LT((J.leftCols(6) - Ja).norm(), kNumTol * Ja.norm());
  EXPECT_LT((J.rightCols(6) - Jb).norm(), kNumTol * Jb.norm());
}

TEST(OptimProblem, AnalyticMatchesAutodiffAndConstantsHaveNoColumns) {
  std::mt19937_64 urbg(4);
  SE2d a = SE2d::Random(urbg), b = SE2d::Random(urbg);
  const SE2d z = SE2d::Random(urbg);
  auto analytic = [z](const SE2d& x, const SE2d& y, Eigen::Vector3d& r, Eigen::Matrix3d* Jx,
                      Eigen::Matrix3d* Jy) {
    r = z.between(x.between(y)).log();
    const Eigen::Matrix3d Jl = SE2d::dr_expinv(r);
    if (Jx) *Jx = -Jl * x.between(y).inverse().Ad();
    if (Jy) *Jy = Jl;
    return true;
  };
  Eigen::VectorXd r1, r2;
  Eigen::MatrixXd J1, J2;
  {
    Problem p;  // variables in separate statements: their order fixes the columns of J
    const auto va = p.add_variable(a);
    p.add_analytic_residual<3>(analytic, va, p.add_variable(b));
    ASSERT_TRUE(liekit::optim::evaluate(p, r1, &J1));
  }
  {
    Problem p;
    const auto va = p.add_variable(a);
    add_autodiff_residual<3>(p, Between<SE2d>{z}, va, p.add_variable(b));
    ASSERT_TRUE(liekit::optim::evaluate(p, r2, &J2));
  }
  EXPECT_LT((r1 - r2).norm(), 1e-14);
  EXPECT_LT((J1 - J2).norm(), 1e-13 * J2.norm());

  Problem p;
  auto va = p.add_variable(a);
  p.add_analytic_residual<3>(analytic, va, p.add_variable(b));
  p.set_constant(va);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(liekit::optim::evaluate(p, r, &J));
  ASSERT_EQ(J.cols(), 3);  // only b is free
  EXPECT_LT((J - J1.rightCols(3)).norm(), 1e-13 * J.norm());
}

TEST(OptimProblem, BundlesAndMapsOverRawMemory) {
  std::mt19937_64 urbg(5);
  Bundle<SO3d, R3d> x = Bundle<SO3d, R3d>::Random(urbg);
  double q_storage[3] = {0.1, -0.2, 0.3};  // a Ceres-style parameter block
  const Eigen::Vector3d p(0.4, 0.5, -0.6);
  Problem problem;
  auto vx = problem.add_variable(x);
  auto vq = problem.add_variable<R3d>(q_storage);
  add_autodiff_residual<3>(problem, BundlePoint{p}, vx, vq);
  EXPECT_EQ(problem.tangent_dim(), 9);

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(liekit::optim::evaluate(problem, r, &J));
  const R3d q{Eigen::Map<const R3d>(q_storage)};
  auto r_of = [&](const Bundle<SO3d, R3d>& b, const R3d& qq) {
    Eigen::Vector3d out;
    BundlePoint{p}.operator()<double>(b, qq, out.data());
    return out;
  };
  const auto Jx =
      liekit::numerical_jacobian([&](const Bundle<SO3d, R3d>& b) { return r_of(b, q); }, x);
  const auto Jq = liekit::numerical_jacobian([&](const R3d& qq) { return r_of(x, qq); }, q);
  EXPECT_LT((J.leftCols(6) - Jx).norm(), kNumTol * Jx.norm());
  EXPECT_LT((J.rightCols(3) - Jq).norm(), kNumTol * Jq.norm());
}

TEST(OptimProblem, SolveDenseWritesTheCallersStorage) {
  std::mt19937_64 urbg(6);
  SE3d a = SE3d::Identity(), b = SE3d::Random(urbg);
  const SE3d z = SE3d::Random(urbg);
  Problem problem;
  auto va = problem.add_variable(a);
  add_autodiff_residual<6>(problem, Between<SE3d>{z}, va, problem.add_variable(b));
  problem.set_constant(va);
  const auto summary = liekit::optim::solve_dense(problem);
  ASSERT_TRUE(summary.converged()) << summary.message;
  // b = a z is the exact solution (cost 0); 1e-10 is the scale of lmder's xtol = 1.5e-8
  // relative steps near the end, squared by the quadratic convergence.
  EXPECT_LT(b.rminus(a * z).norm(), 1e-10);
  EXPECT_TRUE(a.coeffs().isApprox(SE3d::Identity().coeffs(), 0.0));  // constant kept exactly
}

template <class G>
class ReadyMadeResiduals : public ::testing::Test {};
using Poses = ::testing::Types<SE3d, SE2d, SO3d, liekit::S3d, liekit::SO2d>;
TYPED_TEST_SUITE(ReadyMadeResiduals, Poses);

TYPED_TEST(ReadyMadeResiduals, JacobiansMatchNumericalDerivatives) {
  using G = TypeParam;
  using Tangent = typename G::Tangent;
  std::mt19937_64 urbg(8);
  for (int trial = 0; trial < 10; ++trial) {
    const G a = G::Random(urbg), b = G::Random(urbg), z = G::Random(urbg);
    typename G::Jacobian L = G::Jacobian::Random();  // any square root of an information
    const liekit::optim::RelativePose<G> rel(z, L);
    const liekit::optim::AbsolutePose<G> abs(z, L);
    Tangent r;
    typename G::Jacobian Ja, Jb, Jx;
    ASSERT_TRUE(rel(a, b, r, &Ja, &Jb));
    auto rel_of = [&](const G& x, const G& y) {
      Tangent out;
      rel(x, y, out, nullptr, nullptr);
      return out;
    };
    EXPECT_TRUE(r.isApprox(L * (z.inverse() * a.inverse() * b).log(), 1e-12));
    const auto Na = liekit::numerical_jacobian([&](const G& x) { return rel_of(x, b); }, a);
    const auto Nb = liekit::numerical_jacobian([&](const G& y) { return rel_of(a, y); }, b);
    EXPECT_LT((Ja - Na).norm(), kNumTol * Na.norm());
    EXPECT_LT((Jb - Nb).norm(), kNumTol * Nb.norm());
    ASSERT_TRUE(abs(a, r, &Jx));
    auto abs_of = [&](const G& x) {
      Tangent out;
      abs(x, out, nullptr);
      return out;
    };
    const auto Nx = liekit::numerical_jacobian(abs_of, a);
    EXPECT_LT((Jx - Nx).norm(), kNumTol * Nx.norm());
  }
}

TEST(OptimProblem, FactoriesValidate) {
  SE3d a;
  SO3d c;
  Problem problem;
  auto va = problem.add_variable(a);
  EXPECT_EQ(problem.add_variable(a).index, va.index);  // same storage, same variable
  const auto rejects = [](auto add, const std::string& what) {
    return ThrowsNaming<std::invalid_argument>(add, {"optim::Problem", what});
  };
  EXPECT_TRUE(rejects([&] { problem.add_variable<SO3d>(a.data()); },  // another type
                      "another group type"));
  EXPECT_TRUE(rejects([&] { problem.add_variable<SO3d>(nullptr); }, "null variable storage"));
  // the same variable twice in one block
  EXPECT_TRUE(rejects([&] { add_autodiff_residual<6>(problem, Between<SE3d>{SE3d()}, va, va); },
                      "variable " + std::to_string(va.index) + " appears twice"));
  // an index that is not a variable of this problem
  EXPECT_TRUE(rejects(
      [&] {
        add_autodiff_residual<6>(problem, Between<SE3d>{SE3d()}, va, liekit::optim::Var<SE3d>{7});
      },
      "variable 7 is not in this problem"));
  auto vc = problem.add_variable(c);
  // a type-erased block whose variable sizes do not match
  struct Wrong final : liekit::optim::ResidualFunction {
    Wrong() : ResidualFunction(1, {6}) {}
    bool evaluate(const double* const*, double* r, double* const*) const override {
      r[0] = 0;
      return true;
    }
  };
  EXPECT_TRUE(rejects([&] { problem.add_residual(std::make_unique<Wrong>(), {vc.index}); },
                      "variable " + std::to_string(vc.index) + " has tangent size 3"));
  EXPECT_TRUE(rejects(
      [&] {
        problem.add_residual(std::make_unique<Wrong>(), {va.index, vc.index});
      },
      "given 2"));
  EXPECT_NO_THROW(problem.add_residual(std::make_unique<Wrong>(), {va.index}));
  EXPECT_EQ(problem.num_residual_blocks(), 1);
}

}  // namespace test_optim_problem

// Robust losses (optim/loss.hpp): rho and its derivatives, the reformulated block r~ = w r with
// |r~|^2 = rho(|r|^2) and its Jacobian, and robust fits that agree with Ceres' loss functions
// (same objective, other Hessian model) and resist outliers that pull plain least squares away.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/loss.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/optim/residuals.hpp"
#include "test_throws.hpp"

namespace test_loss {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::optim::CauchyLoss;
using liekit::optim::HuberLoss;
using liekit::optim::Loss;
using liekit::optim::Problem;
using R2d = liekit::Rn<double, 2>;

// Central differences of a smooth scalar function: error ~h^2 f''' ~1e-10 relative for h = 1e-5
// at the scales below, so 1e-7 relative leaves margin.
template <class F>
double derivative(F f, double s) {
  const double h = 1e-5 * std::max(1.0, s);
  return (f(s + h) - f(s - h)) / (2 * h);
}

TEST(Loss, DerivativesMatchNumericalOnesAndRhoIsSNearZero) {
  const HuberLoss huber(1.3);
  const CauchyLoss cauchy(0.7);
  for (const Loss* loss : {static_cast<const Loss*>(&huber), static_cast<const Loss*>(&cauchy)}) {
    for (const double s : {0.01, 0.5, 1.0, 1.69 * 0.5, 3.0, 40.0}) {
      double rho[3];
      loss->evaluate(s, rho);
      const auto f = [&](int k) {
        return [loss, k](double x) {
          double v[3];
          loss->evaluate(x, v);
          return v[k];
        };
      };
      EXPECT_NEAR(rho[1], derivative(f(0), s), 1e-7 * std::abs(rho[1])) << s;
      EXPECT_NEAR(rho[2], derivative(f(1), s), 1e-7 * std::abs(rho[1])) << s;
    }
    double rho0[3];
    loss->evaluate(0.0, rho0);
    EXPECT_EQ(rho0[0], 0.0);
    EXPECT_EQ(rho0[1], 1.0);  // rho(s) = s + O(s^2): a small residual is not down-weighted
  }
  // Huber: quadratic inside delta, 2 delta |r| - delta^2 outside (continuous at the joint).
  double rho[3];
  huber.evaluate(4.0, rho);
  EXPECT_DOUBLE_EQ(rho[0], 2 * 1.3 * 2.0 - 1.69);
  cauchy.evaluate(4.0, rho);
  EXPECT_DOUBLE_EQ(rho[0], 0.49 * std::log(1 + 4.0 / 0.49));
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([] { HuberLoss(0.0); }, {"HuberLoss", "delta", "got 0"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([] { CauchyLoss(-1.0); },
                                                  {"CauchyLoss", "c must", "got -1"}));
}

// The evaluator's robust block: |r~|^2 = rho(|r|^2) exactly, J~ = d r~ / d delta.
TEST(Loss, RobustBlockHasTheRobustCostAndItsExactJacobian) {
  std::mt19937_64 urbg(5);
  for (const double scale : {0.05, 1.0, 20.0}) {  // inside Huber's quadratic zone and beyond
    for (int which = 0; which < 2; ++which) {
      SE2d a = SE2d::Random(urbg), b = SE2d::Random(urbg);
      const SE2d z = a.between(b).rplus(scale * SE2d::Tangent::Random());
      std::shared_ptr<const Loss> loss;
      if (which == 0) {
        loss = std::make_shared<HuberLoss>(0.8);
      } else {
        loss = std::make_shared<CauchyLoss>(0.8);
      }
      Problem problem;
      auto va = problem.add_variable(a);
      auto vb = problem.add_variable(b);
      const int k = liekit::optim::add_relative_pose(problem, va, vb, z);
      problem.set_loss(k, loss);

      Eigen::VectorXd r;
      Eigen::MatrixXd J;
      ASSERT_TRUE(liekit::optim::evaluate(problem, r, &J));
      const Eigen::Vector3d plain = z.between(a.between(b)).log();
      double rho[3];
      loss->evaluate(plain.squaredNorm(), rho);
      // Both sides are a few operations on the same doubles: 1e-14 relative.
      EXPECT_NEAR(r.squaredNorm(), rho[0], 1e-14 * rho[0]);
      EXPECT_TRUE(r.normalized().isApprox(plain.normalized(), 1e-14));

      auto robust = [&](const SE2d& x, const SE2d& y) {
        const Eigen::Vector3d e = z.between(x.between(y)).log();
        double v[3];
        loss->evaluate(e.squaredNorm(), v);
        return Eigen::Vector3d(std::sqrt(v[0] / e.squaredNorm()) * e);
      };
      const auto Ja = liekit::numerical_jacobian([&](const SE2d& x) { return robust(x, b); }, a);
      const auto Jb = liekit::numerical_jacobian([&](const SE2d& y) { return robust(a, y); }, b);
      // Richardson-extrapolated central differences: ~1e-10 relative; Huber is C1 only at
      // its joint, which these residual sizes avoid.
      EXPECT_LT((J.leftCols(3) - Ja).norm(), 1e-8 * Ja.norm()) << scale << " " << which;
      EXPECT_LT((J.rightCols(3) - Jb).norm(), 1e-8 * Jb.norm()) << scale << " " << which;
    }
  }
}

// Line fit y = p0 + p1 x with 20 % gross outliers: plain least squares is pulled far off, the
// robust fits are not, and liekit's minimizer equals Ceres' with the same loss.
struct LinePoint {
  double x, y;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(y) - (p[0] + p[1] * T(x));
    return true;
  }
  bool operator()(const R2d& p, Eigen::Matrix<double, 1, 1>& r,
                  Eigen::Matrix<double, 1, 2>* J) const {
    r(0) = y - (p.coeffs()(0) + p.coeffs()(1) * x);
    if (J) *J << -1.0, -x;
    return true;
  }
};

TEST(Loss, RobustLineFitResistsOutliersAndAgreesWithCeres) {
  std::mt19937_64 urbg(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::uniform_real_distribution<double> wild(5.0, 20.0);
  const Eigen::Vector2d truth(0.5, -2.0);
  std::vector<LinePoint> points;
  for (int i = 0; i < 100; ++i) {
    const double x = i / 50.0 - 1.0;
    double y = truth(0) + truth(1) * x + noise(urbg);
    if (i % 5 == 0) y += wild(urbg);
    points.push_back({x, y});
  }
  const auto fit = [&](std::shared_ptr<const Loss> loss) {
    R2d p = R2d::Identity();
    Problem problem;
    auto v = problem.add_variable(p);
    for (const LinePoint& q : points) {
      const int k = problem.add_analytic_residual<1>(q, v);
      if (loss) problem.set_loss(k, loss);
    }
    liekit::optim::SparseOptions o;
    o.ftol = o.gtol = o.xtol = 1e-15;
    o.max_iterations = 200;
    const auto summary = liekit::optim::solve_sparse(problem, o);
    EXPECT_TRUE(summary.converged()) << summary.message;
    return Eigen::Vector2d(p.coeffs());
  };
  const auto ceres_fit = [&](ceres::LossFunction* loss) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    ceres::Problem problem;
    for (const LinePoint& q : points) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LinePoint, 1, 2>(new LinePoint(q)),
                               loss, p.data());
    }
    ceres::Solver::Options o;
    o.function_tolerance = o.gradient_tolerance = o.parameter_tolerance = 1e-15;
    o.max_num_iterations = 200;
    ceres::Solver::Summary s;
    ceres::Solve(o, &problem, &s);
    EXPECT_TRUE(s.IsSolutionUsable());
    return p;
  };
  const Eigen::Vector2d plain = fit(nullptr);
  const Eigen::Vector2d huber = fit(std::make_shared<HuberLoss>(0.1));
  const Eigen::Vector2d cauchy = fit(std::make_shared<CauchyLoss>(0.1));
  // The outliers add ~2.5 on average to the intercept of the plain fit.
  EXPECT_GT((plain - truth).norm(), 1.0);
  // 80 inliers with sigma 0.05: the robust estimates are within a few 0.05 / sqrt(80) of the
  // truth, plus the bias the bounded outlier influence leaves (Huber: linear in |r|).
  EXPECT_LT((cauchy - truth).norm(), 0.05);
  EXPECT_LT((huber - truth).norm(), 0.2);
  // Same objective as Ceres (its loss functions, its Triggs-corrected model): the same minimum.
  const Eigen::Vector2d ceres_huber = ceres_fit(new ceres::HuberLoss(0.1));
  const Eigen::Vector2d ceres_cauchy = ceres_fit(new ceres::CauchyLoss(0.1));
  const auto gradient = [&](const Loss& loss, const Eigen::Vector2d& p) {
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const LinePoint& q : points) {
      const double r = q.y - (p(0) + p(1) * q.x);
      double rho[3];
      loss.evaluate(r * r, rho);
      g -= rho[1] * r * Eigen::Vector2d(1.0, q.x);
    }
    return g;
  };
  // Both stop on their step and cost tolerances with |gradient| ~1e-7 (the cost's scale is
  // ~1); the Hessian's smallest eigenvalue is ~10 here, so the minimizers agree to ~1e-8.
  EXPECT_LT(gradient(HuberLoss(0.1), huber).norm(), 1e-6);
  EXPECT_LT(gradient(CauchyLoss(0.1), cauchy).norm(), 1e-6);
  EXPECT_LT((huber - ceres_huber).norm(), 1e-7);
  EXPECT_LT((cauchy - ceres_cauchy).norm(), 1e-7);
}

}  // namespace test_loss

// Tests of estimation/gaussian.hpp: Gaussians on groups, first-order and unscented propagation.
//
// Monte Carlo checks draw N = 10^5 samples with fixed seeds.  For a sample covariance S of N
// draws the standard error of an entry is sqrt((S_ii S_jj + S_ij^2) / N), of a mean entry
// sqrt(S_ii / N); a check passes within 5 standard errors (a false alarm rate below 1e-6 per
// entry) plus the bias of first order, bounded per test from the size of the second-order terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/estimation/gaussian.hpp"
#include "liekit/liekit.hpp"
#include "test_kit.hpp"

namespace test_gaussian {

using liekit_test::ThrowsNaming;

using liekit::Bundle;
using liekit::SE2d;
using liekit::SE3d;
using liekit::estimation::Gaussian;
using liekit::estimation::VectorGaussian;
using liekit_test::MatrixNear;
namespace est = liekit::estimation;

constexpr int kSamples = 100000;

// A random covariance with standard deviations sigma (per tangent entry) and correlations.
template <int N>
Eigen::Matrix<double, N, N> random_cov(const Eigen::Matrix<double, N, 1>& sigma,
                                       std::uint64_t salt) {
  auto urbg = liekit_test::make_rng(salt);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix<double, N, N> L = Eigen::Matrix<double, N, N>::Identity();
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < i; ++j) L(i, j) = 0.5 * u(urbg);
  Eigen::Matrix<double, N, N> C = L * L.transpose();
  const Eigen::Matrix<double, N, 1> d = sigma.cwiseQuotient(C.diagonal().cwiseSqrt());
  return d.asDiagonal() * C * d.asDiagonal();
}

// Sample mean and covariance of y_i (-) center.
template <class H>
struct Moments {
  typename H::Tangent mean;
  Eigen::Matrix<double, H::Dof, H::Dof> cov;
};
template <class H>
Moments<H> moments(const std::vector<H>& ys, const H& center) {
  Moments<H> m;
  m.mean.setZero();
  m.cov.setZero();
  std::vector<typename H::Tangent> d;
  d.reserve(ys.size());
  for (const H& y : ys) d.push_back(y.rminus(center)), m.mean += d.back();
  m.mean /= double(ys.size());
  for (const auto& di : d) m.cov += (di - m.mean) * (di - m.mean).transpose();
  m.cov /= double(ys.size() - 1);
  return m;
}

// The Monte Carlo moments of ys agree with the Gaussian g: mean offset within 5 SE + mean_bias,
// covariance entries within 5 SE + cov_bias.
template <class H>
::testing::AssertionResult MatchesMonteCarlo(const Gaussian<H>& g, const std::vector<H>& ys,
                                             double mean_bias, double cov_bias) {
  const Moments<H> m = moments(ys, g.mean());
  const double N = double(ys.size());
  for (int i = 0; i < H::Dof; ++i) {
    const double se = std::sqrt(m.cov(i, i) / N);
    if (!(std::abs(m.mean(i)) <= 5 * se + mean_bias))
      return ::testing::AssertionFailure() << "mean(" << i << ") = " << m.mean(i) << ", 5 SE "
                                           << 5 * se << " + bias " << mean_bias;
    for (int j = 0; j < H::Dof; ++j) {
      const double s = m.cov(i, j);
      const double se_c = std::sqrt((m.cov(i, i) * m.cov(j, j) + s * s) / N);
      if (!(std::abs(s - g.cov()(i, j)) <= 5 * se_c + cov_bias))
        return ::testing::AssertionFailure()
               << "cov(" << i << "," << j << "): Monte Carlo " << s << ", model " << g.cov()(i, j)
               << ", 5 SE " << 5 * se_c << " + bias " << cov_bias;
    }
  }
  return ::testing::AssertionSuccess();
}

template <class G>
Eigen::Matrix<double, G::Dof, 1> sigmas(double rot, double trans) {
  Eigen::Matrix<double, G::Dof, 1> s = Eigen::Matrix<double, G::Dof, 1>::Constant(trans);
  if constexpr (std::is_same_v<G, SE2d>) s(2) = rot;
  if constexpr (std::is_same_v<G, SE3d>) s.template tail<3>().setConstant(rot);
  return s;
}

// ---- construction and validation --------------------------------------------------------
TEST(Gaussian, RejectsInvalidCovariances) {
  const SE2d m = SE2d::from_xy_theta(1, 2, 0.3);
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  C(0, 1) = 0.5;  // not symmetric
  try {
    Gaussian<SE2d> g(m, C);
    ADD_FAILURE() << "an asymmetric covariance was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("liekit::Gaussian: the covariance is not symmetric"),
              std::string::npos)
        << e.what();
  }
  Eigen::Matrix3d D = Eigen::Vector3d(1, -0.1, 1).asDiagonal();  // indefinite
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Gaussian<SE2d>(m, D); },
                                                  {"liekit::Gaussian:", "eigenvalue -0.1"}));
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
  N(1, 1) = std::nan("");
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { Gaussian<SE2d>(m, N); }, {"liekit::Gaussian:", "covariance is not finite"}));
  SE2d bad = m;
  bad.coeffs()(0) = std::nan("");
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { Gaussian<SE2d>(bad, Eigen::Matrix3d::Identity()); },
                                          {"liekit::Gaussian:", "mean is not finite"}));
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { Gaussian<SE2d>::from_left(m, D); },
                                          {"liekit::Gaussian::from_left:", "eigenvalue -0.1"}));
}

TEST(Gaussian, SymmetrizesWithinToleranceAndAcceptsSingular) {
  const SE2d m = SE2d::Identity();
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  C(0, 1) = 1e-9;  // 1e-9 of max |C|, below the default 1e-6
  const Gaussian<SE2d> g(m, C);
  EXPECT_EQ(g.cov()(0, 1), g.cov()(1, 0));
  EXPECT_EQ(g.cov()(0, 1), 0.5e-9);
  // rank 1 and zero covariances are PSD: accepted, and their square roots reproduce them
  // (1e-15 absolute: a pivoted LDLT of entries of size 1).
  const Eigen::Vector3d v(1, -2, 0.5);
  for (const Eigen::Matrix3d& S :
       {Eigen::Matrix3d(v * v.transpose()), Eigen::Matrix3d::Zero().eval()}) {
    const Gaussian<SE2d> s(m, S);
    const Eigen::Matrix3d R = s.sqrt_cov();
    EXPECT_LE((R * R.transpose() - S).norm(), 1e-14);
  }
}

// mean exp(eps) = exp(Ad(mean) eps) mean exactly (4.15c), so left_cov is the covariance of
// the left perturbation; from_left inverts it.  1e-12: a few compositions of unit-size elements.
TEST(Gaussian, LeftAndRightConventions) {
  auto urbg = liekit_test::make_rng(3);
  const SE3d m = SE3d::Random(urbg);
  const Eigen::Matrix<double, 6, 6> C = random_cov<6>(sigmas<SE3d>(0.3, 0.5), 4);
  const Gaussian<SE3d> g(m, C);
  for (int i = 0; i < 20; ++i) {
    const SE3d::Tangent eps = liekit_test::random_tangent<SE3d>(urbg, 1.0);
    EXPECT_TRUE(liekit_test::GroupNear(m + eps, SE3d::exp(m.Ad() * eps) * m, 1e-12));
  }
  const Gaussian<SE3d> back = Gaussian<SE3d>::from_left(m, g.left_cov());
  EXPECT_TRUE(MatrixNear(back.cov(), C, 1e-12));
}

// ---- sampling and the Mahalanobis distance ----------------------------------------------
// x (-) mean of a sample is exactly the drawn eps (rotation below pi), so the sample moments
// are unbiased: 5 SE, no bias term.  The Mahalanobis d^2 is chi^2 with 6 degrees of freedom:
// mean 6, standard deviation sqrt(12 / N) of its sample mean.
TEST(Gaussian, SamplesHaveTheMeanAndCovariance) {
  auto urbg = liekit_test::make_rng(5);
  const SE3d m = SE3d::Random(urbg);
  const Gaussian<SE3d> g(m, random_cov<6>(sigmas<SE3d>(0.4, 0.7), 6));
  const std::vector<SE3d> xs = g.sample(urbg, kSamples);
  EXPECT_TRUE(MatchesMonteCarlo(g, xs, 0.0, 0.0));
  double m2 = 0;
  for (const SE3d& x : xs) m2 += g.mahalanobis_squared(x);
  m2 /= kSamples;
  EXPECT_NEAR(m2, 6.0, 5 * std::sqrt(12.0 / kSamples));
  // d^2 = eps^T C^-1 eps at a chosen eps (1e-10: C has condition ~100 here)
  const SE3d::Tangent eps = (SE3d::Tangent() << 0.1, -0.2, 0.3, 0.05, 0.1, -0.2).finished();
  const double ref = eps.dot(g.cov().ldlt().solve(eps));
  EXPECT_NEAR(g.mahalanobis_squared(m + eps), ref, 1e-10 * ref);
}

// A rank-2 covariance: samples stay in its support (null-direction component at rounding,
// 1e-12 for unit-size values), the Mahalanobis distance is finite there and +inf off it.
TEST(Gaussian, SingularCovarianceSamplesStayInTheSupport) {
  auto urbg = liekit_test::make_rng(8);
  const SE2d m = SE2d::from_xy_theta(1, -1, 0.5);
  Eigen::Matrix<double, 3, 2> B;
  B << 0.3, 0.0, 0.1, 0.2, 0.0, 0.4;
  const Gaussian<SE2d> g(m, B * B.transpose());
  const Eigen::Vector3d null = B.col(0).cross(B.col(1)).normalized();
  double worst = 0;
  for (const SE2d& x : g.sample(urbg, 1000)) {
    worst = std::max(worst, std::abs(null.dot(x - m)));
    EXPECT_TRUE(std::isfinite(g.mahalanobis(x)));
  }
  EXPECT_LE(worst, 1e-12);
  EXPECT_EQ(g.mahalanobis(m + Eigen::Vector3d(0.1 * null)),
            std::numeric_limits<double>::infinity());
}

// ---- first-order propagation against Monte Carlo -----------------------------------------
// Standard deviations of 0.02 (rad, m): first order leaves a mean offset of the second-order
// terms, |E q| <= sigma^2 (1 + |t|) with |t| <= 2 the translations involved (BCH: q = [a, b]/2,
// |ad_a| <= |a| (1 + |t|)), and a covariance bias of order sigma^4 (1 + |t|)^2: bounds
// 4 sigma^2 = 1.6e-3 and 50 sigma^4 = 8e-6 (the entries are ~4e-4, 5 SE ~ 2e-6 to 1e-5).
constexpr double kSigma = 0.02;
constexpr double kMeanBias = 4 * kSigma * kSigma;
constexpr double kCovBias = 50 * kSigma * kSigma * kSigma * kSigma;

TEST(Propagation, ComposeInverseBetweenIndependent) {
  auto urbg = liekit_test::make_rng(9);
  const Gaussian<SE3d> x(SE3d::Random(urbg), random_cov<6>(sigmas<SE3d>(kSigma, kSigma), 10));
  const Gaussian<SE3d> y(SE3d::Random(urbg), random_cov<6>(sigmas<SE3d>(kSigma, kSigma), 11));
  const auto xs = x.sample(urbg, kSamples), ys = y.sample(urbg, kSamples);
  std::vector<SE3d> xy, xi;
  for (int i = 0; i < kSamples; ++i) xy.push_back(xs[i] * ys[i]), xi.push_back(xs[i].inverse());
  EXPECT_TRUE(MatchesMonteCarlo(x.compose(y), xy, kMeanBias, kCovBias));
  EXPECT_TRUE(MatchesMonteCarlo(x.inverse(), xi, kMeanBias, kCovBias));

  const Gaussian<SE2d> a(SE2d::from_xy_theta(1, 0.5, 0.3),
                         random_cov<3>(sigmas<SE2d>(kSigma, kSigma), 12));
  const Gaussian<SE2d> b(SE2d::from_xy_theta(-0.5, 1, 2.0),
                         random_cov<3>(sigmas<SE2d>(kSigma, kSigma), 13));
  const auto as = a.sample(urbg, kSamples), bs = b.sample(urbg, kSamples);
  std::vector<SE2d> ab;
  for (int i = 0; i < kSamples; ++i) ab.push_back(as[i].between(bs[i]));
  EXPECT_TRUE(MatchesMonteCarlo(a.between(b), ab, kMeanBias, kCovBias));
}

// Correlated x and y (a joint Gaussian on Bundle<G, G> with cross-covariance): compose_joint and
// between_joint must use it; treating them as independent fails this test.
TEST(Propagation, ComposeAndBetweenJoint) {
  using B2 = Bundle<SE2d, SE2d>;
  auto urbg = liekit_test::make_rng(14);
  Eigen::Matrix<double, 6, 1> s;
  s << sigmas<SE2d>(kSigma, kSigma), sigmas<SE2d>(kSigma, kSigma);
  const Gaussian<B2> j(
      B2::from_parts(SE2d::from_xy_theta(1, 2, 0.4), SE2d::from_xy_theta(0.3, -1, -1)),
      random_cov<6>(s, 15));
  std::vector<SE2d> c, d;
  for (const B2& xy : j.sample(urbg, kSamples)) {
    const SE2d x(xy.get<0>()), y(xy.get<1>());
    c.push_back(x * y);
    d.push_back(x.between(y));
  }
  EXPECT_TRUE(MatchesMonteCarlo(est::compose_joint(j), c, kMeanBias, kCovBias));
  EXPECT_TRUE(MatchesMonteCarlo(est::between_joint(j), d, kMeanBias, kCovBias));
  // The independent formula ignores the correlations and is off by far more than the bound.
  const Gaussian<SE2d> x =
      Gaussian<SE2d>::unchecked(j.mean().get<0>(), j.cov().topLeftCorner<3, 3>());
  const Gaussian<SE2d> y =
      Gaussian<SE2d>::unchecked(j.mean().get<1>(), j.cov().bottomRightCorner<3, 3>());
  EXPECT_FALSE(MatchesMonteCarlo(x.compose(y), c, kMeanBias, kCovBias));
}

// exp of a tangent Gaussian (mean with a 1 rad rotation), log, and act on an uncertain point.
TEST(Propagation, ExpLogAct) {
  auto urbg = liekit_test::make_rng(16);
  using V6 = VectorGaussian<double, 6>;
  const SE3d::Tangent a0 = (SE3d::Tangent() << 0.5, -1, 0.3, 0.6, -0.5, 0.6).finished();
  const V6 a(liekit::R6d::from_vector(a0), random_cov<6>(sigmas<SE3d>(kSigma, kSigma), 17));
  std::vector<SE3d> ea;
  for (const auto& s : a.sample(urbg, kSamples)) ea.push_back(SE3d::exp(s.coeffs()));
  const Gaussian<SE3d> g = Gaussian<SE3d>::exp(a);
  EXPECT_TRUE(MatchesMonteCarlo(g, ea, kMeanBias, kCovBias));

  std::vector<liekit::R6d> la;
  for (const SE3d& x : ea) la.push_back(liekit::R6d::from_vector(x.log()));
  EXPECT_TRUE(MatchesMonteCarlo(g.log(), la, kMeanBias, kCovBias));

  using V3 = VectorGaussian<double, 3>;
  const V3 p(liekit::R3d::from_vector(Eigen::Vector3d(1, -2, 0.5)),
             random_cov<3>(Eigen::Vector3d::Constant(kSigma), 18));
  const auto ps = p.sample(urbg, kSamples);
  std::vector<liekit::R3d> gp;
  for (int i = 0; i < kSamples; ++i)
    gp.push_back(liekit::R3d::from_vector(ea[i].act(ps[i].coeffs())));
  EXPECT_TRUE(MatchesMonteCarlo(g.act(p), gp, kMeanBias, kCovBias));
}

// Any function: an integrator step with its Jacobian given (a unicycle's x exp(h (v, 0, w))),
// with process noise Q; and a range-bearing measurement differentiated numerically.
TEST(Propagation, FunctionsWithGivenOrNumericalJacobians) {
  auto urbg = liekit_test::make_rng(19);
  const Gaussian<SE2d> x(SE2d::from_xy_theta(1, 2, 0.7),
                         random_cov<3>(sigmas<SE2d>(kSigma, kSigma), 20));
  const Eigen::Vector3d a(0.5, 0, 0.2);
  const auto step = [&](const SE2d& s, SE2d::Jacobian* J) { return s.rplus(a, J); };
  const Eigen::Matrix3d Q = random_cov<3>(Eigen::Vector3d::Constant(kSigma), 21);
  const Gaussian<SE2d> noise(SE2d::Identity(), Q);
  const auto xs = x.sample(urbg, kSamples);
  const auto ws = noise.sample(urbg, kSamples);
  std::vector<SE2d> ys;
  for (int i = 0; i < kSamples; ++i) ys.push_back(xs[i] + a + ws[i].log());
  EXPECT_TRUE(MatchesMonteCarlo(est::propagate(x, step, Q), ys, kMeanBias, kCovBias));

  const Eigen::Vector2d landmark(3, 4);
  const auto range_bearing = [&](const SE2d& s) {
    const Eigen::Vector2d q = s.inverse().act(landmark);
    return Eigen::Vector2d(q.norm(), std::atan2(q.y(), q.x()));
  };
  std::vector<liekit::R2d> zs;
  for (const SE2d& s : xs) zs.push_back(liekit::R2d::from_vector(range_bearing(s)));
  const VectorGaussian<double, 2> z = est::propagate(x, range_bearing);
  EXPECT_TRUE(MatchesMonteCarlo(z, zs, kMeanBias, kCovBias));
}

// ---- unscented propagation ---------------------------------------------------------------
// For x -> x y the images are exactly m y (+) Ad(y^-1) (+-s_i): the sigma points reproduce
// the mean and Ad(y^-1) C Ad(y^-1)^T exactly (1e-12: rounding of ~20 group operations).
TEST(Unscented, ExactOnARightTranslation) {
  auto urbg = liekit_test::make_rng(22);
  const SE3d y = SE3d::Random(urbg);
  const Gaussian<SE3d> x(SE3d::Random(urbg), random_cov<6>(sigmas<SE3d>(0.3, 0.5), 23));
  const auto u = est::propagate_unscented(x, [&](const SE3d& s) { return s * y; });
  const Eigen::Matrix<double, 6, 6> A = y.inverse().Ad();
  EXPECT_TRUE(liekit_test::GroupNear(u.mean(), x.mean() * y, 1e-12));
  EXPECT_TRUE(MatrixNear(u.cov(), A * x.cov() * A.transpose(), 1e-12));
  // the same with beta = 2 (the covariance weight of the centre changes nothing: y_0 = mean)
  const auto u2 =
      est::propagate_unscented(x, [&](const SE3d& s) { return s * y; }, {1.0, 2.0, 0.0});
  EXPECT_TRUE(MatrixNear(u2.cov(), u.cov(), 1e-12));
}

// For small covariances unscented and first order agree to second order: relative difference
// of the covariances below 100 sigma^2 = 4e-2 (sigma = 0.02), of the means below 4 sigma^2.
TEST(Unscented, AgreesWithFirstOrderForSmallCovariances) {
  auto urbg = liekit_test::make_rng(24);
  const Gaussian<SE3d> x(SE3d::Random(urbg), random_cov<6>(sigmas<SE3d>(kSigma, kSigma), 25));
  const Gaussian<SE3d> y(SE3d::Random(urbg), random_cov<6>(sigmas<SE3d>(kSigma, kSigma), 26));
  const auto f = [&](const SE3d& s) { return s.between(y.mean()).log(); };
  const auto fo = est::propagate(x, f);
  const auto ut = est::propagate_unscented(x, f);
  EXPECT_TRUE(MatrixNear(ut.mean().coeffs(), fo.mean().coeffs(), kMeanBias));
  EXPECT_LE((ut.cov() - fo.cov()).norm(), 100 * kSigma * kSigma * fo.cov().norm());
}

// A strongly nonlinear case: the position of a point 2 m ahead of an SE2 pose with a heading
// standard deviation of 0.8 rad.  First order misses the mean by 2 (1 - e^{-0.32}) = 0.55 m and
// the covariance by ~0.3 m^2; the unscented transform must be at least 3 times closer to the
// Monte Carlo moments (whose standard errors are ~3e-3) in both.
TEST(Unscented, MoreAccurateThanFirstOrderOnALargeHeadingUncertainty) {
  auto urbg = liekit_test::make_rng(27);
  const Gaussian<SE2d> x(SE2d::Identity(),
                         Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.8 * 0.8).asDiagonal());
  const auto f = [](const SE2d& s) { return s.act(Eigen::Vector2d(2, 0)); };
  Eigen::Vector2d mc_mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d mc_cov = Eigen::Matrix2d::Zero();
  std::vector<Eigen::Vector2d> ps;
  for (const SE2d& s : x.sample(urbg, kSamples)) ps.push_back(f(s)), mc_mean += ps.back();
  mc_mean /= kSamples;
  for (const auto& p : ps) mc_cov += (p - mc_mean) * (p - mc_mean).transpose() / (kSamples - 1.0);
  const auto fo = est::propagate(x, f);
  const auto ut = est::propagate_unscented(x, f);
  const double fo_mean = (fo.mean().coeffs() - mc_mean).norm(),
               ut_mean = (ut.mean().coeffs() - mc_mean).norm();
  const double fo_cov = (fo.cov() - mc_cov).norm(), ut_cov = (ut.cov() - mc_cov).norm();
  EXPECT_GT(fo_mean, 0.5);
  EXPECT_LT(ut_mean, fo_mean / 3) << ut_mean << " vs " << fo_mean;
  EXPECT_LT(ut_cov, fo_cov / 3) << ut_cov << " vs " << fo_cov;
  std::cout << "[          ] mean error first order " << fo_mean << ", unscented " << ut_mean
            << "; covariance error first order " << fo_cov << ", unscented " << ut_cov << "\n";
}

// ---- NaN is never a plausible answer ------------------------------------------------------
TEST(Gaussian, NanPropagatesToTheResult) {
  SE2d m = SE2d::from_xy_theta(1, 2, 0.3);
  const Gaussian<SE2d> g(m, Eigen::Matrix3d::Identity() * 0.01);
  m.coeffs()(2) = std::nan("");
  const Gaussian<SE2d> bad = Gaussian<SE2d>::unchecked(m, g.cov());
  const auto f = [](const SE2d& s) { return s.act(Eigen::Vector2d(2, 0)); };
  EXPECT_FALSE(bad.compose(g).is_finite());
  EXPECT_FALSE(g.compose(bad).is_finite());
  EXPECT_FALSE(est::propagate(bad, f).is_finite());
  EXPECT_FALSE(est::propagate_unscented(bad, f).is_finite());
  EXPECT_TRUE(std::isnan(g.mahalanobis(m)));
  Eigen::Matrix3d C = g.cov();
  C(0, 0) = std::nan("");
  const Gaussian<SE2d> nan_cov = Gaussian<SE2d>::unchecked(g.mean(), C);
  EXPECT_FALSE(est::propagate_unscented(nan_cov, f).is_finite());
  EXPECT_TRUE(std::isnan(nan_cov.mahalanobis(g.mean())));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] {
        est::propagate_unscented(g, f, {1.0, 0.0, -3.0});
      },
      {"propagate_unscented", "alpha^2 (n + kappa)"}));
}

}  // namespace test_gaussian

// fit_bspline (spline/fit.hpp): a known spline is recovered from its noiseless samples (values,
// and velocities), noise degrades the fit in proportion, the smoothness term regularizes
// segments without data, bad input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/spline.hpp"
#include "test_throws.hpp"

namespace test_spline_fit {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
using liekit::SO3d;

template <class G>
std::vector<G> random_walk(int n, double step, std::mt19937_64& urbg) {
  std::normal_distribution<double> normal;
  std::vector<G> x{G::Random(urbg)};
  for (int i = 1; i < n; ++i) {
    typename G::Tangent a;
    for (int k = 0; k < G::Dof; ++k) a(k) = step * normal(urbg);
    x.push_back(x.back().rplus(a));
  }
  return x;
}

// Samples of s at m + 1 equally spaced times over its interval, each perturbed by
// exp(N(0, sigma^2 I)) on the right.
template <int K, class G>
std::vector<liekit::spline::Sample<G>> sample(const liekit::spline::BSpline<K, G>& s, int m,
                                              double sigma, std::mt19937_64& urbg) {
  std::normal_distribution<double> normal;
  std::vector<liekit::spline::Sample<G>> out;
  for (int k = 0; k <= m; ++k) {
    const double t = s.t_min() + k * (s.t_max() - s.t_min()) / m;
    typename G::Tangent e;
    for (int q = 0; q < G::Dof; ++q) e(q) = sigma * normal(urbg);
    out.push_back({t, s(t).rplus(e)});
  }
  return out;
}

// Root-mean-square and largest distance |log(a(t)^-1 b(t))| over 201 times.
template <int K, class G>
std::pair<double, double> distance(const liekit::spline::BSpline<K, G>& a,
                                   const liekit::spline::BSpline<K, G>& b) {
  double sum = 0, worst = 0;
  const int m = 200;
  for (int k = 0; k <= m; ++k) {
    const double t = a.t_min() + k * (a.t_max() - a.t_min()) / m;
    const double d = b(t).rminus(a(t)).norm();
    sum += d * d;
    worst = std::max(worst, d);
  }
  return {std::sqrt(sum / (m + 1)), worst};
}

template <class G>
class SplineFit : public ::testing::Test {};
using FitGroups = ::testing::Types<SO3d, SE3d, SE2d>;
TYPED_TEST_SUITE(SplineFit, FitGroups);

TYPED_TEST(SplineFit, RecoversAKnownSplineFromNoiselessSamples) {
  using G = TypeParam;
  std::mt19937_64 urbg(1);
  const liekit::spline::BSpline<3, G> truth(0.0, 0.5, random_walk<G>(10, 0.4, urbg));
  const auto samples = sample(truth, 120, 0.0, urbg);
  const auto fit = liekit::spline::fit_bspline<3>(samples, 0.0, 0.5, 10);
  ASSERT_TRUE(fit.summary.converged()) << fit.summary.message;
  // A zero-residual problem: LM converges quadratically to rounding (cost ~1e-28 here); 1e-9 is
  // the scale of the xtol = 1e-12 steps it may stop before.
  EXPECT_LT(distance(truth, fit.spline).second, 1e-9);
  for (int i = 0; i < 10; ++i) {
    EXPECT_LT(fit.spline.control_points()[i].rminus(truth.control_points()[i]).norm(), 1e-8);
  }
}

TYPED_TEST(SplineFit, NoiseDegradesTheFitInProportion) {
  using G = TypeParam;
  std::mt19937_64 urbg(2);
  const liekit::spline::BSpline<3, G> truth(0.0, 0.5, random_walk<G>(10, 0.4, urbg));
  double previous = 0;
  for (const double sigma : {1e-4, 1e-3, 1e-2}) {
    const auto samples = sample(truth, 300, sigma, urbg);
    liekit::spline::FitOptions o;
    o.value_sigma = sigma;
    const auto fit = liekit::spline::fit_bspline<3>(samples, 0.0, 0.5, 10, o);
    ASSERT_TRUE(fit.summary.converged()) << fit.summary.message;
    const auto [rms, worst] = distance(truth, fit.spline);
    // 60 parameters from 301 samples of 6 (3) coordinates: the fitted curve's error is a fraction
    // of sigma (about sqrt(params / samples) ~ 0.2-0.45 sigma); bounds [0.02, 1] sigma for the
    // rms and 3 sigma for the worst leave room for the seed.
    EXPECT_LT(rms, sigma);
    EXPECT_GT(rms, 0.02 * sigma);
    EXPECT_LT(worst, 3 * sigma);
    // whitened residuals at the optimum: 2 cost ~ chi^2(m - n), m - n = 301 Dof - 10 Dof
    const double dof = (301.0 - 10.0) * G::Dof;
    EXPECT_GT(2 * fit.summary.final_cost, 0.8 * dof);
    EXPECT_LT(2 * fit.summary.final_cost, 1.2 * dof);
    EXPECT_GT(rms, previous);
    previous = rms;
  }
}

TEST(SplineFit, VelocitySamplesDetermineTheCurve) {
  // One value sample fixes the start; body velocities everywhere fix the rest.
  std::mt19937_64 urbg(3);
  const liekit::spline::BSpline<4, SE3d> truth(1.0, 0.25, random_walk<SE3d>(12, 0.3, urbg));
  std::vector<liekit::spline::Sample<SE3d>> values{{truth.t_min(), truth(truth.t_min())}};
  std::vector<liekit::spline::VelocitySample<SE3d>> velocities;
  for (int k = 0; k <= 100; ++k) {
    const double t = truth.t_min() + k * (truth.t_max() - truth.t_min()) / 100;
    SE3d::Tangent w;
    truth.eval(t, &w);
    velocities.push_back({t, w});
  }
  const auto fit = liekit::spline::fit_bspline<4>(values, 1.0, 0.25, 12,
                                                  liekit::spline::FitOptions(), velocities);
  ASSERT_TRUE(fit.summary.converged()) << fit.summary.message;
  EXPECT_LT(distance(truth, fit.spline).second, 1e-8);  // as above, a zero-residual problem
}

TEST(SplineFit, SmoothnessRegularizesSegmentsWithoutData) {
  // Samples only in the first half: without the smoothness term the last control points are
  // free (J^T J singular; LM still returns a finite answer); with it the fit is unique and its
  // acceleration small where there is no data.
  std::mt19937_64 urbg(4);
  const liekit::spline::BSpline<3, SO3d> truth(0.0, 1.0, random_walk<SO3d>(12, 0.3, urbg));
  auto samples = sample(truth, 100, 0.0, urbg);
  std::erase_if(samples,
                [&](const auto& s) { return s.t > 0.5 * (truth.t_min() + truth.t_max()); });
  liekit::spline::FitOptions o;
  o.smoothness = 1e-3;
  const auto fit = liekit::spline::fit_bspline<3>(samples, 0.0, 1.0, 12, o);
  ASSERT_TRUE(fit.summary.converged()) << fit.summary.message;
  for (const SO3d& c : fit.spline.control_points()) EXPECT_TRUE(c.coeffs().allFinite());
  // Where there is data the fit follows it (the penalty is small): within 1e-2 rad.
  for (const auto& s : samples) EXPECT_LT(fit.spline(s.t).rminus(s.value).norm(), 1e-2);
  // Beyond, the curve continues with (nearly) no acceleration.
  SO3d::Tangent vel, acc;
  fit.spline.eval(truth.t_max() - 0.5, &vel, &acc);
  EXPECT_LT(acc.norm(), 0.05);
}

// Per-sample information: Omega = I / sigma^2 is value_sigma = sigma, and weighting each sample by
// its own (anisotropic, uneven) noise beats one sigma for all.
TEST(SplineFit, InformationMatricesWeighEachSample) {
  using Jacobian = SE3d::Jacobian;
  std::mt19937_64 urbg(6);
  const liekit::spline::BSpline<3, SE3d> truth(0.0, 0.5, random_walk<SE3d>(10, 0.4, urbg));
  std::normal_distribution<double> normal;
  std::vector<liekit::spline::Sample<SE3d>> weighted, plain, isotropic;
  const int m = 300;
  for (int k = 0; k <= m; ++k) {
    const double t = truth.t_min() + k * (truth.t_max() - truth.t_min()) / m;
    // every other sample is 100x noisier, and only in translation
    const double st = k % 2 ? 1e-1 : 1e-3;
    SE3d::Tangent sigma;
    sigma << st, st, st, 1e-3, 1e-3, 1e-3;
    SE3d::Tangent e;
    for (int q = 0; q < 6; ++q) e(q) = sigma(q) * normal(urbg);
    const SE3d z = truth(t).rplus(e);
    const Jacobian omega = sigma.array().square().inverse().matrix().asDiagonal();
    weighted.push_back({t, z, omega});
    plain.push_back({t, z});
    isotropic.push_back({t, z, Jacobian(Jacobian::Identity() / (0.05 * 0.05))});
  }
  liekit::spline::FitOptions o;
  o.value_sigma = 0.05;
  const auto fit_w = liekit::spline::fit_bspline<3>(weighted, 0.0, 0.5, 10, o);
  const auto fit_p = liekit::spline::fit_bspline<3>(plain, 0.0, 0.5, 10, o);
  const auto fit_i = liekit::spline::fit_bspline<3>(isotropic, 0.0, 0.5, 10, o);
  ASSERT_TRUE(fit_w.summary.converged() && fit_p.summary.converged() && fit_i.summary.converged());
  // The same normal equations, assembled from I / sigma^2 or from sigma: the same minimizer up to
  // the solver's tolerances (xtol 1e-12).
  for (int i = 0; i < 10; ++i) {
    EXPECT_LT(fit_i.spline.control_points()[i].rminus(fit_p.spline.control_points()[i]).norm(),
              1e-9);
  }
  // The noisy half carries almost no weight when weighted: its error is that of the 1e-3 half
  // (about 0.3e-3 rms), against a few 1e-3 for one sigma over both halves.
  const double rms_w = distance(truth, fit_w.spline).first;
  const double rms_p = distance(truth, fit_p.spline).first;
  EXPECT_LT(rms_w, 1e-3);
  EXPECT_LT(rms_w, 0.25 * rms_p);
  // whitened residuals at the optimum: 2 cost ~ chi^2(301 * 6 - 60)
  const double dof = (m + 1.0) * 6 - 60;
  EXPECT_GT(2 * fit_w.summary.final_cost, 0.8 * dof);
  EXPECT_LT(2 * fit_w.summary.final_cost, 1.2 * dof);
}

TEST(SplineFit, InformationThatIsNotPositiveDefiniteIsRefused) {
  std::mt19937_64 urbg(7);
  const liekit::spline::BSpline<3, SO3d> truth(0.0, 1.0, random_walk<SO3d>(6, 0.3, urbg));
  auto samples = sample(truth, 10, 0.0, urbg);
  samples[4].information = SO3d::Jacobian(Eigen::Vector3d(1, 1, -1).asDiagonal());
  try {
    liekit::spline::fit_bspline<3>(samples, 0.0, 1.0, 6);
    FAIL() << "an indefinite information matrix was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 4"), std::string::npos) << e.what();
  }
  samples[4].information = SO3d::Jacobian::Identity();
  (*samples[4].information)(0, 1) = 0.5;  // not symmetric
  const auto refuses_sample_4 = [&] {
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
        [&] { liekit::spline::fit_bspline<3>(samples, 0.0, 1.0, 6); },
        {"spline::fit_bspline", "sample 4"}));
  };
  refuses_sample_4();
  samples[4].information = SO3d::Jacobian::Identity() * std::nan("");
  refuses_sample_4();
}

TEST(SplineFit, BadInputIsRefused) {
  std::mt19937_64 urbg(5);
  const liekit::spline::BSpline<3, SO3d> truth(0.0, 1.0, random_walk<SO3d>(6, 0.3, urbg));
  auto samples = sample(truth, 10, 0.0, urbg);
  liekit::spline::FitOptions o;
  const auto refuses = [&](double dt, int n, const std::string& what) {
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
        [&] { liekit::spline::fit_bspline<3>(samples, 0.0, dt, n, o); },
        {"spline::fit_bspline", what}));
  };
  refuses(1.0, 3, "got 3 control points");
  refuses(-1.0, 6, "dt = -1");
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] {
        liekit::spline::fit_bspline<3>(std::vector<liekit::spline::Sample<SO3d>>{}, 0.0, 1.0, 6);
      },
      {"spline::fit_bspline", "no samples"}));
  o.value_sigma = 0;
  refuses(1.0, 6, "value_sigma = 0");
  o = {};
  samples.push_back({3.5, SO3d()});  // beyond t_max = 3
  refuses(1.0, 6, "sample " + std::to_string(samples.size() - 1) + " at t = 3.5");
}

}  // namespace test_spline_fit

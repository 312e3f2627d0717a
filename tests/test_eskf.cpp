// estimation/eskf.hpp: the error transition against a numerical derivative, the start from a
// rest phase, convergence, bias recovery and covariance consistency (NEES) on synthetic motion,
// and the BROAD trials (the recipe of benchmarks/broad/filters.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "broad/filters.hpp"
#include "liekit/estimation/eskf.hpp"
#include "liekit/numerical_diff.hpp"
#include "test_throws.hpp"

namespace test_eskf {

using liekit_test::ThrowsNaming;

using Eigen::Vector3d;
using liekit::S3d;
using liekit::estimation::AttitudeEskf;
using liekit::estimation::EskfParams;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
namespace broad = liekit::broad;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The true error [log(q^-1 q_true); b_true - b] of a state (q, b) against the truth.
Vector6 error_of(const AttitudeEskf& f, const S3d& q_true, const Vector3d& b_true) {
  Vector6 e;
  e << q_true.rminus(f.attitude()), b_true - f.gyro_bias();
  return e;
}

// F of predict() against the numerical derivative of the nominal propagation: the error after
// one step, as a function of the error before it, both filters fed the same rate.  A large step
// (0.39 rad) separates the exact transition from its first-order form (which differs by
// ~|u| / 2 = 0.2); the numerical derivative is good to ~1e-10 (numerical_diff.hpp).
TEST(Eskf, TransitionMatchesNumericalDerivative) {
  std::mt19937_64 rng(7);
  const S3d q = S3d::Random(rng);
  const Vector3d b(0.03, -0.02, 0.05), gyr(2.0, -3.0, 1.5);
  const double dt = 0.1;
  AttitudeEskf f;
  f.initialize(q, b, Matrix6::Identity(), 9.81, 20.0, -40.0);
  AttitudeEskf::Matrix6 F;
  f.predict(gyr, dt, &F);
  const auto propagate = [&](const Vector6& dx) {
    const S3d q_true = q + Vector3d(dx.head<3>());
    const Vector3d b_true = b + dx.tail<3>();
    const S3d q1 = q_true * S3d::exp((gyr - b_true) * dt);
    Vector6 e;
    e << q1.rminus(f.attitude()), b_true - f.gyro_bias();
    return e;
  };
  const Matrix6 J = liekit::numerical_jacobian(propagate, Vector6::Zero().eval());
  EXPECT_LT((F - J).norm(), 1e-6 * J.norm()) << "F\n" << F << "\nnumerical\n" << J;
}

// A sample is skipped, and the state left as it was, when it is not finite.
TEST(Eskf, NonFiniteSamplesAreSkipped) {
  AttitudeEskf f;
  f.initialize_at_rest(Vector3d(0.1, 0.2, 9.8), Vector3d(0.01, 0, 0), Vector3d(0, 15, -38));
  const S3d q = f.attitude();
  const Matrix6 P = f.covariance();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  f.predict(Vector3d(nan, 0, 0), 0.01);
  EXPECT_FALSE(f.update_acc(Vector3d(0, nan, 9.8)));
  EXPECT_FALSE(f.update_acc(Vector3d::Zero()));
  EXPECT_FALSE(f.update_mag(Vector3d(nan, 15, -38)));
  EXPECT_EQ(f.attitude().coeffs(), q.coeffs());
  EXPECT_EQ(f.covariance(), P);
  EXPECT_TRUE(f.update_acc(Vector3d(0.1, 0.2, 9.8)));  // and a good one is used
}

// The rest-phase start averages the samples before init_time (1 s) or before the first one
// turning faster than init_rest_rate (0.05 rad/s), whichever comes first, and then starts as
// the averages' overload does: the same sums in the same order, so the same state exactly.
TEST(Eskf, InitializesFromTheRestPhaseOfASampleRun) {
  using liekit::estimation::ImuSample;
  const double dt = 0.1;
  std::vector<ImuSample> samples;
  for (int i = 0; i < 20; ++i) {
    const double w = i < 6 ? 0.01 : 0.2;  // turning from the 7th sample on
    samples.push_back({i * dt, Vector3d(w, -0.002 * i, 0.003), Vector3d(0.1, 0.02 * i, 9.8),
                       Vector3d(0.3 * i, 15, -38), Eigen::Quaterniond::Identity(), false});
  }
  Vector3d acc = Vector3d::Zero(), gyr = acc, mag = acc;
  for (int i = 0; i < 6; ++i) {
    acc += samples[i].acc;
    gyr += samples[i].gyr;
    mag += samples[i].mag;
  }
  AttitudeEskf f, g;
  EXPECT_EQ(f.initialize_at_rest(samples, dt), 6u);
  g.initialize_at_rest(acc / 6.0, gyr / 6.0, mag / 6.0);
  EXPECT_EQ(f.attitude().coeffs(), g.attitude().coeffs());
  EXPECT_EQ(f.gyro_bias(), g.gyro_bias());
  EXPECT_EQ(f.covariance(), g.covariance());
  // At rest throughout: the first init_time = 1 s, 10 samples of 0.1 s.
  for (ImuSample& s : samples) s.gyr.x() = 0.01;
  EXPECT_EQ(f.initialize_at_rest(samples, dt), 10u);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { f.initialize_at_rest(std::span<const ImuSample>(), dt); },
      {"AttitudeEskf::initialize_at_rest", "no samples"}));
}

// ---- The rest phase: estimate_rest on synthetic data of known noise ---------------------------

// The quantile of chi^2(nu) / nu at the standard normal quantile z (Wilson-Hilferty, good to
// ~1e-4 relative for nu >= 1000).
double chi2_ratio(double nu, double z) {
  const double c = 2.0 / (9.0 * nu);
  return std::pow(1.0 - c + z * std::sqrt(c), 3);
}
constexpr double kZ = 3.29;  // two-sided 99.9 % normal quantile

// A rest phase of rest_n samples and then a turn at 0.5 rad/s: gyro = bias + noise, acc and mag
// constant + noise, the magnetometer new on every other sample only (the logger holds it).
// sigma_bias_walk > 0 lets the bias walk as well.
std::vector<liekit::estimation::ImuSample> rest_then_turn(std::mt19937_64& rng, int rest_n,
                                                          int total_n, double dt, double sg,
                                                          double sa, double sm,
                                                          double sigma_bias_walk = 0.0,
                                                          std::vector<Vector3d>* bias = nullptr) {
  std::normal_distribution<double> n01;
  const auto randn = [&] { return Vector3d(n01(rng), n01(rng), n01(rng)); };
  Vector3d b(0.01, -0.02, 0.005);
  std::vector<liekit::estimation::ImuSample> out;
  for (int i = 0; i < total_n; ++i) {
    const Vector3d turn = i < rest_n ? Vector3d::Zero() : Vector3d(0.5, 0, 0);
    const Vector3d mag =
        i % 2 == 1 ? out.back().mag : Vector3d(Vector3d(1, 15, -38) + sm * randn());
    out.push_back({i * dt, Vector3d(b + turn + sg * randn()),
                   Vector3d(Vector3d(0.2, -0.3, 9.8) + sa * randn()), mag,
                   Eigen::Quaterniond::Identity(), i >= rest_n});
    if (bias) bias->push_back(b);
    b += sigma_bias_walk * std::sqrt(dt) * randn();
  }
  return out;
}

// The noise figures lie within the 99.9 % interval of their chi-square spread: the pooled
// per-axis variance of n samples has 3 (n - 1) degrees of freedom (n/2 new magnetometer
// samples); the means within 3.29 sigma / sqrt(n) per axis.  The phase ends at the first turning
// sample (0.5^2 rad^2/s^2 against a gate of 30.66 * 0.003^2; a false alarm in the 2000 rest
// samples has probability 2000 * 1e-6).
TEST(Eskf, RestEstimateRecoversKnownNoise) {
  using liekit::estimation::estimate_rest;
  using liekit::estimation::ImuClass;
  std::mt19937_64 rng(11);
  const double dt = 0.005, sg = 0.003, sa = 0.05, sm = 0.6;
  const int n = 2000;
  const auto samples = rest_then_turn(rng, n, 2200, dt, sg, sa, sm);
  ImuClass cls;
  cls.gyro_bias_walk = 1e-9;  // averaging window ~1e5 s: only the turn ends the phase
  const auto r = estimate_rest(samples, dt, cls);
  ASSERT_EQ(r.count, std::size_t(n));
  EXPECT_DOUBLE_EQ(r.duration, n * dt);
  const double nu = 3.0 * (n - 1), nu_mag = 3.0 * (n / 2 - 1);
  const auto expect_variance = [](double estimate, double truth, double dof, const char* what) {
    EXPECT_GT(estimate * estimate, chi2_ratio(dof, -kZ) * truth * truth) << what;
    EXPECT_LT(estimate * estimate, chi2_ratio(dof, kZ) * truth * truth) << what;
  };
  expect_variance(r.gyro_noise, sg * std::sqrt(dt), nu, "gyro density");
  expect_variance(r.acc_noise, sa, nu, "acc");
  expect_variance(r.mag_noise, sm, nu_mag, "mag");
  EXPECT_LT((r.gyr_mean - Vector3d(0.01, -0.02, 0.005)).cwiseAbs().maxCoeff(),
            kZ * sg / std::sqrt(n));
  EXPECT_LT((r.acc_mean - Vector3d(0.2, -0.3, 9.8)).cwiseAbs().maxCoeff(), kZ * sa / std::sqrt(n));
  EXPECT_LT((r.mag_mean - Vector3d(1, 15, -38)).cwiseAbs().maxCoeff(), kZ * sm / std::sqrt(n / 2));
  std::printf("rest: %zu samples, gyro %.4e (true %.4e), acc %.4f, mag %.4f\n", r.count,
              r.gyro_noise, sg * std::sqrt(dt), r.acc_noise, r.mag_noise);

  // At rest throughout, the phase stops at the Allan time sqrt(3) sigma_g / sigma_b, here 10 s
  // for the true sigma_g; the estimate's spread (the same chi-square, halved for the root)
  // moves it, and the stop is checked once per sample.
  const auto still = rest_then_turn(rng, 6000, 6000, dt, sg, sa, sm);
  cls.gyro_bias_walk = std::sqrt(3.0) * sg * std::sqrt(dt) / 10.0;
  const auto a = estimate_rest(still, dt, cls);
  const double nu_a = 3.0 * (10.0 / dt - 1);
  EXPECT_GT(a.duration, 10.0 * std::sqrt(chi2_ratio(nu_a, -kZ)));
  EXPECT_LT(a.duration, 10.0 * std::sqrt(chi2_ratio(nu_a, kZ)) + dt);

  // A non-finite sample ends the phase; too few samples, a bad dt, a non-finite sample in the
  // first rest_min_time (0.25 s = 50 samples) or a bad class figure are errors.
  auto broken = samples;
  broken[700].acc.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(estimate_rest(broken, dt, cls).count, 700u);
  broken[10].acc.x() = std::numeric_limits<double>::quiet_NaN();
  // each message names the sample, the count, dt or the class figure that was wrong
  const auto rest_rejects = [&](const auto& s, double step, const ImuClass& c,
                                std::initializer_list<std::string_view> parts) {
    return ThrowsNaming<std::invalid_argument>([&] { estimate_rest(s, step, c); }, parts);
  };
  EXPECT_TRUE(rest_rejects(broken, dt, cls, {"estimate_rest", "sample 10 is not finite"}));
  EXPECT_TRUE(rest_rejects(std::span(samples).first(49), dt, cls,
                           {"estimate_rest", "49 samples", "needs 50"}));
  EXPECT_TRUE(rest_rejects(samples, 0.0, cls, {"estimate_rest", "dt", "got 0"}));
  ImuClass bad = cls;
  bad.gyro_bias_walk = -1e-5;
  EXPECT_TRUE(rest_rejects(samples, dt, bad, {"estimate_rest", "gyro_bias_walk"}));
  bad = cls;
  bad.movement_time = 0.0;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { liekit::estimation::eskf_params_from_rest(r, bad); },
      {"eskf_params_from_rest", "movement_time"}));
}

// bias_sigma, the std of the rest mean as the bias at the phase's end, against Monte Carlo:
// white noise plus a bias random walk of the class's density, 300 runs.  The sum of the
// squared normalized errors over 3 x 300 components is chi^2(900) when bias_sigma is right:
// its 99.9 % interval is [0.85, 1.16] times 900 ([0.75, 1.29] for the sanitizer build's 100
// runs).  The white noise and the walk contribute equally here (the phase stops at the Allan
// time, where they cross), so a missing term doubles the sum.
TEST(Eskf, RestBiasSigmaMatchesMonteCarlo) {
  using liekit::estimation::estimate_rest;
  std::mt19937_64 rng(5);
  const double dt = 0.01, sg = 0.01;
  liekit::estimation::ImuClass cls;
  cls.gyro_bias_walk = 3.5e-4;  // Allan time sqrt(3) * 1e-3 / 3.5e-4 = 4.9 s, ~490 samples
#ifdef LIEKIT_TEST_LITE
  constexpr int M = 100;
#else
  constexpr int M = 300;
#endif
  double chi2 = 0;
  for (int k = 0; k < M; ++k) {
    std::vector<Vector3d> bias;
    const auto s = rest_then_turn(rng, 800, 800, dt, sg, 0.05, 0.6, cls.gyro_bias_walk, &bias);
    const auto r = estimate_rest(s, dt, cls);
    chi2 += (r.gyr_mean - bias[r.count - 1]).squaredNorm() / (r.bias_sigma * r.bias_sigma);
  }
  const double nu = 3.0 * M;
  EXPECT_GT(chi2, chi2_ratio(nu, -kZ) * nu);
  EXPECT_LT(chi2, chi2_ratio(nu, kZ) * nu);
  std::printf("bias_sigma: chi2 %.1f over %g components\n", chi2, nu);
}

// The magnetometer gates: a repeated sample, a field 30 % too strong (gate 15 %), a dip 20 deg
// off (gate 10 deg) and a heading 60 deg off (chi-square: (60 deg / ~4 deg)^2 >> 10.83) are
// rejected; the undisturbed field is used.
TEST(Eskf, MagnetometerGates) {
  const Vector3d m(0, 15, -38);  // the reference, sensor aligned with ENU
  AttitudeEskf f;
  f.initialize_at_rest(Vector3d(0, 0, 9.8), Vector3d::Zero(), m);
  f.predict(Vector3d::Zero(), 0.01);
  const auto rotated = [&](double angle, const Vector3d& axis) {
    return Vector3d(S3d::exp(angle * axis).inverse() * m);
  };
  EXPECT_FALSE(f.update_mag(1.3 * m));
  EXPECT_FALSE(f.update_mag(rotated(20 * kDeg, Vector3d::UnitX())));  // dip -68 -> -48 deg
  EXPECT_FALSE(f.update_mag(rotated(60 * kDeg, Vector3d::UnitZ())));
  EXPECT_TRUE(f.update_mag(rotated(1 * kDeg, Vector3d::UnitZ())));
  EXPECT_FALSE(f.update_mag(rotated(1 * kDeg, Vector3d::UnitZ())));  // the same sample again
}

// Synthetic motion: R(t) = exp(a(t)), a(t) = t w0 + t^2 w1, so the body rate is
// dr_exp(a) a'(t) (evaluated mid-step, so the filter's q exp(omega dt) is exact to O(dt^3)).
// gyro = rate + bias + white noise, acc = R^T g e_z + noise, mag = R^T m + noise.
struct Sim {
  static constexpr double dt = 0.02, T = 60.0;
  static constexpr double sg = 2e-3, sa = 0.05, sm = 0.5;  // densities / per-sample sigmas
  const Vector3d w0{0.3, -0.2, 0.25}, w1{0.004, 0.006, -0.005};
  const Vector3d bias{0.02, -0.015, 0.01};
  const Vector3d m_w{0.0, 20.0, -40.0};

  static EskfParams params() {
    EskfParams p;
    p.gyro_noise = sg;
    p.gyro_rate_noise = 0;  // the simulated gyro has no scale error
    p.gyro_bias_walk = 1e-6;
    p.acc_noise = sa;
    p.acc_deviation_gain = 0;  // no linear acceleration: the measurement model is exact
    p.mag_noise = sm;
    p.mag_heading_error = 0;
    p.mag_delay = 0;  // the simulated magnetometer is synchronous
    return p;
  }
  S3d truth(double t) const { return S3d::exp(t * w0 + t * t * w1); }
  Vector3d rate(double t) const { return S3d::dr_exp(t * w0 + t * t * w1) * (w0 + 2 * t * w1); }

  // Runs one filter from an initial error drawn from P0; returns the final error and the
  // NEES at t = T/2 and T.
  struct Result {
    Vector6 error;
    double nees_mid, nees_end;
    Matrix6 P;
  };
  Result run(std::mt19937_64& rng, bool use_mag) const {
    std::normal_distribution<double> n01;
    const auto randn = [&] { return Vector3d(n01(rng), n01(rng), n01(rng)); };
    const double s_att = 2 * kDeg, s_b = 0.03;
    Matrix6 P0 = Matrix6::Zero();
    P0.diagonal() << Vector3d::Constant(s_att * s_att), Vector3d::Constant(s_b * s_b);
    AttitudeEskf f(params());
    f.initialize(truth(0) + Vector3d(s_att * randn()), Vector3d(s_b * randn()) + bias, P0, 9.81,
                 m_w.y(), m_w.z());
    Result r{};
    const int steps = int(T / dt);
    for (int k = 1; k <= steps; ++k) {
      const double t = k * dt;
      f.predict(rate(t - dt / 2) + bias + (sg / std::sqrt(dt)) * randn(), dt);
      const S3d q = truth(t);
      f.update_acc(q.inverse() * Vector3d(0, 0, 9.81) + sa * randn());
      if (use_mag) f.update_mag(q.inverse() * m_w + sm * randn());
      if (k == steps / 2 || k == steps) {
        const Vector6 e = error_of(f, q, bias);
        (k == steps ? r.nees_end : r.nees_mid) = e.dot(f.covariance().ldlt().solve(e));
        r.error = e;
      }
    }
    r.P = f.covariance();
    return r;
  }
};

// From a 2 deg / 0.03 rad/s initial error the filter ends, after 60 s, within 0.2 deg (9D;
// the tilt in 6D, whose heading is unobservable) and recovers the bias to 1e-3 rad/s, 5 % of
// its size (measured: 0.07 deg and 6e-4 rad/s in 9D, 0.09 deg tilt and 5e-4 in 6D; a wrong
// Jacobian or reset misses by far more).  Each bias component is also within 4 sigma of P.
TEST(Eskf, ConvergesAndRecoversBias) {
  std::mt19937_64 rng(2024);
  const Sim sim;
  for (bool use_mag : {true, false}) {
    const auto r = sim.run(rng, use_mag);
    SCOPED_TRACE(use_mag ? "9D" : "6D");
    // 6D: heading is unobservable, so only the tilt is checked (the error's world-vertical
    // component is the heading part).
    const Vector3d up = sim.truth(Sim::T).inverse() * Vector3d::UnitZ();
    const Vector3d att = r.error.head<3>();
    const Vector3d tilt = att - att.dot(up) * up;
    EXPECT_LT((use_mag ? att : tilt).norm(), 0.2 * kDeg);
    EXPECT_LT(r.error.tail<3>().norm(), 1e-3);
    for (int i = 3; i < 6; ++i) EXPECT_LT(std::abs(r.error(i)), 4 * std::sqrt(r.P(i, i)));
    std::printf("%s: attitude error %.4f deg (tilt %.4f), bias error %.2e rad/s\n",
                use_mag ? "9D" : "6D", att.norm() / kDeg, tilt.norm() / kDeg,
                r.error.tail<3>().norm());
  }
}

// NEES averaged over M = 25 runs: M * mean ~ chi^2(6 M = 150) when P is the error covariance.
// The two-sided 99 % interval of chi^2(150) is [109.1, 198.4] (Wilson-Hilferty), i.e. a mean
// NEES in [4.37, 7.94], at each of the two times checked.
TEST(Eskf, NeesIsConsistentWithCovariance) {
  std::mt19937_64 rng(99);
  const Sim sim;
  constexpr int M = 25;
  double mid = 0, end = 0;
  for (int i = 0; i < M; ++i) {
    const auto r = sim.run(rng, true);
    mid += r.nees_mid / M;
    end += r.nees_end / M;
  }
  EXPECT_GT(mid, 4.37);
  EXPECT_LT(mid, 7.94);
  EXPECT_GT(end, 4.37);
  EXPECT_LT(end, 7.94);
  std::printf("mean NEES over %d runs: %.3f at T/2, %.3f at T (expected 6)\n", M, mid, end);
}

// ---- BROAD ----------------------------------------------------------------------------------
struct Trial {
  const char* file;
  double mahony6_incl;   // README: the authors' Mahony in 6D, inclination RMSE
  double best9_total;    // README: the better published 9D total (Mahony or Madgwick)
  double mahony9_total;  // README: the published 9D totals
  double madgwick9_total;
  double eskf9_total;  // this filter, measured (docs/eskf.md)
  double eskf6_incl;
};
constexpr Trial kTrials[] = {
    {"01_undisturbed_slow_rotation_A.csv", 0.5961, 2.3096, 3.4222, 2.3096, 2.041, 0.814},
    {"06_undisturbed_fast_rotation_A.csv", 1.2951, 2.3070, 4.2889, 2.3070, 3.986, 1.033},
    {"15_undisturbed_fast_translation_A.csv", 6.9894, 9.1997, 9.1997, 12.3043, 2.082, 1.621},
    {"28_disturbed_stationary_magnet_A.csv", 5.1367, 6.3297, 6.3297, 8.3286, 3.389, 2.607},
};

// The default parameters on the four trials, against the goal: the mean 9D total
// RMSE below both published means (Mahony 5.81, Madgwick 6.31 deg), the 9D total below the
// better published filter on at least 3 of 4 trials, and the 6D inclination below the
// authors' Mahony 6D on at least 3 of 4.  Each figure is also held within 2 % of the value
// measured when the defaults were set (the run is deterministic; the margin is for compiler
// and libm differences), so a regression shows even while the goal still holds.
// The rest rule (every noise parameter from the trial's own rest phase or the sensor class,
// docs/eskf.md), 9D, against the published figures only: its mean below both published means,
// its 9D total below the authors' Mahony on every trial and below Madgwick on at least 3 of 4
// (on 06 it is not: the magnetometer's heading in motion is biased, docs/eskf.md).  The
// sanitizer build leaves the rule's runs out (+40 % of the test's time; the code they run is
// the filter above and estimate_rest, both covered by the synthetic tests), and runs the first
// trial only, with its per-trial checks (the reader and the filter on real data; the means need
// all four).
#ifdef LIEKIT_TEST_LITE
constexpr bool kBroadRule = false;
constexpr std::size_t kBroadTrials = 1;
#else
constexpr bool kBroadRule = true;
constexpr std::size_t kBroadTrials = std::size(kTrials);
#endif
TEST(Eskf, BroadTrials) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(LIEKIT_SHARED_DATA_DIR) / "broad";
  if (!fs::exists(dir / kTrials[0].file)) GTEST_SKIP() << dir << " not present";
  double mean9 = 0, mean_rule = 0;
  int better9 = 0, better6 = 0, rule_below_madgwick = 0;
  for (std::size_t k = 0; k < kBroadTrials; ++k) {
    const Trial& tr = kTrials[k];
    SCOPED_TRACE(tr.file);
    const auto rec = broad::read_csv((dir / tr.file).string());
    const auto r9 = broad::rmse(rec, broad::run_eskf(rec, true));
    const auto r6 = broad::rmse(rec, broad::run_eskf(rec, false));
    std::printf(
        "%.2s  9D total %.3f heading %.3f inclination %.3f (best published %.3f) | "
        "6D inclination %.3f (Mahony 6D %.3f)\n",
        tr.file, r9.total_deg, r9.heading_deg, r9.inclination_deg, tr.best9_total,
        r6.inclination_deg, tr.mahony6_incl);
    EXPECT_LT(r9.total_deg, 1.02 * tr.eskf9_total);
    EXPECT_LT(r6.inclination_deg, 1.02 * tr.eskf6_incl);
    mean9 += r9.total_deg / 4;
    better9 += r9.total_deg < tr.best9_total;
    better6 += r6.inclination_deg < tr.mahony6_incl;
    if (!kBroadRule) continue;
    const auto rule = broad::rmse(rec, broad::run_eskf_rest_rule(rec, true));
    std::printf("%.2s  rest rule 9D total %.3f (Mahony %.3f, Madgwick %.3f)\n", tr.file,
                rule.total_deg, tr.mahony9_total, tr.madgwick9_total);
    EXPECT_LT(rule.total_deg, tr.mahony9_total);
    rule_below_madgwick += rule.total_deg < tr.madgwick9_total;
    mean_rule += rule.total_deg / 4;
  }
  if (kBroadTrials < std::size(kTrials)) return;
  std::printf("mean 9D total %.3f, rest rule %.3f (Mahony 5.81, Madgwick 6.31)\n", mean9,
              mean_rule);
  EXPECT_LT(mean9, 5.81);
  EXPECT_GE(better9, 3);
  EXPECT_GE(better6, 3);
  if (kBroadRule) {
    EXPECT_LT(mean_rule, 5.81);
    EXPECT_GE(rule_below_madgwick, 3);
  }
}

}  // namespace test_eskf

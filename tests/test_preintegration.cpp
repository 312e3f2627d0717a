// IMU preintegration (estimation/preintegration.hpp): the preintegrated measurements against a
// closed-form trajectory (first-order convergence) and against a plain world-frame integration of
// the same samples; the bias Jacobians against finite differences and the bias correction's
// second-order error; the covariance against a closed form and against Monte Carlo; the residual
// Jacobians against numerical ones; and a small estimation problem solved by liekit's sparse LM
// and by Ceres through CeresResidual.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/ceres/residual.hpp"
#include "liekit/estimation/preintegration.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "test_kit.hpp"

namespace test_preintegration {

using liekit_test::ThrowsNaming;

namespace est = liekit::estimation;
namespace optim = liekit::optim;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using est::ImuFactor;
using est::ImuNoiseDensities;
using est::KeyframeState;
using est::PreintegratedImu;
using liekit::R3d;
using liekit::R6d;
using liekit::SO3d;
using liekit_test::rel_err;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;

const Vector3d kGravity(0, 0, -9.81);

// A smooth closed-form motion: R(t) = exp(t w0 + t^2 w1), p(t) trigonometric + quadratic.  The body
// rate is omega = R^T dR/dt = dr_exp(phi) phi' (right derivative of exp), the specific force
// f = R^T (p'' - g).
struct Trajectory {
  Vector3d w0{0.3, -0.2, 0.5}, w1{-0.4, 0.25, 0.3};

  Vector3d phi(double t) const { return t * w0 + t * t * w1; }
  SO3d R(double t) const { return SO3d::exp(phi(t)); }
  Vector3d p(double t) const {
    return {2 * std::sin(0.8 * t), 1.5 * std::cos(0.6 * t), 0.4 * t * t + 0.3 * t};
  }
  Vector3d v(double t) const {
    return {1.6 * std::cos(0.8 * t), -0.9 * std::sin(0.6 * t), 0.8 * t + 0.3};
  }
  Vector3d a(double t) const { return {-1.28 * std::sin(0.8 * t), -0.54 * std::cos(0.6 * t), 0.8}; }
  Vector3d omega(double t) const { return SO3d::dr_exp(phi(t)) * (w0 + 2 * t * w1); }
  Vector3d specific_force(double t) const {
    return R(t).rotation_matrix().transpose() * (a(t) - kGravity);
  }
  KeyframeState state(double t) const {
    return KeyframeState::from_parts(R(t), R3d::from_vector(p(t)), R3d::from_vector(v(t)));
  }
};

struct Sample {
  Vector3d gyro, accel;
  double dt;
};

// n samples from t0 on with step dt (times jitter in [1 - jitter, 1 + jitter] when asked), read
// at the start of each step, plus the bias.
std::vector<Sample> sample(const Trajectory& traj, double t0, double dt, int n,
                           const Vector6& bias = Vector6::Zero(), double jitter = 0.0) {
  std::mt19937_64 urbg(7);
  std::uniform_real_distribution<double> u(1 - jitter, 1 + jitter);
  std::vector<Sample> out;
  double t = t0;
  for (int k = 0; k < n; ++k) {
    const double h = jitter > 0 ? dt * u(urbg) : dt;
    out.push_back({traj.omega(t) + bias.head<3>(), traj.specific_force(t) + bias.tail<3>(), h});
    t += h;
  }
  return out;
}

PreintegratedImu preintegrate(const std::vector<Sample>& samples, const ImuNoiseDensities& noise,
                              const Vector6& bias = Vector6::Zero()) {
  PreintegratedImu pim(noise, bias);
  for (const Sample& s : samples) pim.integrate(s.gyro, s.accel, s.dt);
  return pim;
}

ImuNoiseDensities typical_noise() {
  ImuNoiseDensities n;
  n.gyro_noise_density = 1.7e-3;
  n.accel_noise_density = 2e-2;
  n.gyro_random_walk = 2e-5;
  n.accel_random_walk = 3e-3;
  return n;
}

Vector6 some_bias() {
  Vector6 b;
  b << 0.01, -0.02, 0.015, 0.1, -0.05, 0.08;
  return b;
}

// The synthetic data is right: omega against log(R(t)^T R(t +- h)) / 2h (error ~h^2 |omega''| ~
// 1e-8 at h = 1e-4) and p'' against the second difference of p (error ~h^2 |p''''| / 12 + eps /
// h^2, ~1e-7 at h = 1e-3).
TEST(PreintegrationTrajectory, RatesMatchNumericalDerivatives) {
  const Trajectory traj;
  for (const double t : {0.0, 0.4, 1.3, 2.5}) {
    const double h = 1e-4;
    const Vector3d w = ((traj.R(t + h) - traj.R(t)) - (traj.R(t - h) - traj.R(t))) / (2 * h);
    EXPECT_LE((w - traj.omega(t)).norm(), 1e-7) << t;
    const double k = 1e-3;
    const Vector3d a = (traj.p(t + k) - 2 * traj.p(t) + traj.p(t - k)) / (k * k);
    EXPECT_LE((a - traj.a(t)).norm(), 1e-6) << t;
    EXPECT_LE((traj.v(t) - (traj.p(t + k) - traj.p(t - k)) / (2 * k)).norm(), 1e-6) << t;
  }
}

// Against the closed-form motion over T = 1 s: the scheme holds each sample over its step (Euler),
// local error dt^2/2 times the integrand's derivative, so the global error is first order,
// ~(T/2) dt max|d/dt integrand|.  Halving dt halves it (ratio in [1.8, 2.2]; measured 1.99-2.00),
// and at dt = 1/1600 s it is below (T/2) dt times 2 rad/s^2 (|omega'|), 15 m/s^3 (|f| |omega'| +
// |p'''| for the velocity) and 15 m/s^3 T/2 (the position integrates the velocity error):
// 6.3e-4 rad, 4.7e-3 m/s, 2.3e-3 m (measured 3.4e-4, 1.4e-3, 4.7e-4).
TEST(PreintegratedImu, ConvergesAtFirstOrderToTheTrueMotion) {
  const Trajectory traj;
  const double ti = 0.3, T = 1.0;
  const SO3d Ri = traj.R(ti), Rj = traj.R(ti + T);
  const Matrix3d RiT = Ri.rotation_matrix().transpose();
  const Vector3d dv_true = RiT * (traj.v(ti + T) - traj.v(ti) - kGravity * T);
  const Vector3d dp_true =
      RiT * (traj.p(ti + T) - traj.p(ti) - traj.v(ti) * T - 0.5 * kGravity * T * T);
  const SO3d dR_true = Ri.inverse() * Rj;
  std::vector<Vector3d> errors;  // (rotation, velocity, position) per step size
  for (const int n : {200, 400, 800, 1600}) {
    const PreintegratedImu pim = preintegrate(sample(traj, ti, T / n, n), ImuNoiseDensities{});
    EXPECT_NEAR(pim.delta_t(), T, 1e-12);
    errors.emplace_back((pim.delta_R() - dR_true).norm(), (pim.delta_v() - dv_true).norm(),
                        (pim.delta_p() - dp_true).norm());
  }
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double ratio = errors[i](c) / errors[i + 1](c);
      EXPECT_GT(ratio, 1.8) << "component " << c << " at level " << i;
      EXPECT_LT(ratio, 2.2) << "component " << c << " at level " << i;
    }
  }
  const double bound = 0.5 * T * (T / 1600);
  EXPECT_LE(errors.back()(0), bound * 2.0);
  EXPECT_LE(errors.back()(1), bound * 15.0);
  EXPECT_LE(errors.back()(2), bound * 15.0 * T / 2);
}

// The same samples integrated plainly in the world frame, R <- R exp((w - b) dt),
// v <- v + (g + R (a - b)) dt, p <- p + v dt + (g + R (a - b)) dt^2 / 2, from the true state at i,
// give the preintegrated measurements by their definition (Forster (33)): equal up to rounding,
// 1e-12 relative for 300 steps of non-uniform length at a nonzero bias estimate.
TEST(PreintegratedImu, MatchesWorldFrameIntegration) {
  const Trajectory traj;
  const double ti = 0.7;
  const std::vector<Sample> samples = sample(traj, ti, 1.0 / 300, 300, some_bias(), 0.3);
  const Vector6 b_est = 0.5 * some_bias();
  const PreintegratedImu pim = preintegrate(samples, typical_noise(), b_est);

  Matrix3d R = traj.R(ti).rotation_matrix();
  Vector3d p = traj.p(ti), v = traj.v(ti);
  const Matrix3d Ri = R;
  const Vector3d pi = p, vi = v;
  double T = 0;
  for (const Sample& s : samples) {
    const Vector3d a_world = kGravity + R * (s.accel - b_est.tail<3>());
    p += v * s.dt + 0.5 * a_world * s.dt * s.dt;
    v += a_world * s.dt;
    R = R * SO3d::exp((s.gyro - b_est.head<3>()) * s.dt).rotation_matrix();
    T += s.dt;
  }
  EXPECT_NEAR(pim.delta_t(), T, 1e-14);
  EXPECT_LE(rel_err(pim.delta_R().rotation_matrix(), Matrix3d(Ri.transpose() * R)), 1e-12);
  EXPECT_LE(rel_err(pim.delta_v(), Vector3d(Ri.transpose() * (v - vi - kGravity * T))), 1e-12);
  EXPECT_LE(
      rel_err(pim.delta_p(), Vector3d(Ri.transpose() * (p - pi - vi * T - 0.5 * kGravity * T * T))),
      1e-12);
}

// The bias Jacobians are the exact derivatives of the discrete preintegration, so they agree with
// numerical_jacobian of a re-preintegration (Richardson-extrapolated central differences, error
// ~eps^(4/5) ~ 3e-13 times the size of the derivatives, O(1) here) to 1e-8 relative.
TEST(PreintegratedImu, BiasJacobiansMatchFiniteDifferences) {
  const Trajectory traj;
  const std::vector<Sample> samples = sample(traj, 0.2, 0.005, 200, some_bias());
  const Vector6 b_est = 0.3 * some_bias();
  const PreintegratedImu pim = preintegrate(samples, typical_noise(), b_est);
  const auto at = [&](const Vector6& b) { return preintegrate(samples, ImuNoiseDensities{}, b); };

  const Eigen::Matrix<double, 3, 6> NR =
      liekit::numerical_jacobian([&](const Vector6& b) { return at(b).delta_R(); }, b_est);
  const Eigen::Matrix<double, 3, 6> Nv =
      liekit::numerical_jacobian([&](const Vector6& b) { return at(b).delta_v(); }, b_est);
  const Eigen::Matrix<double, 3, 6> Np =
      liekit::numerical_jacobian([&](const Vector6& b) { return at(b).delta_p(); }, b_est);
  Eigen::Matrix<double, 3, 6> JR, Jv, Jp;
  JR << pim.dR_dbg(), Matrix3d::Zero();
  Jv << pim.dv_dbg(), pim.dv_dba();
  Jp << pim.dp_dbg(), pim.dp_dba();
  EXPECT_TRUE(liekit_test::MatrixNear(JR, NR, 1e-8));
  EXPECT_TRUE(liekit_test::MatrixNear(Jv, Nv, 1e-8));
  EXPECT_TRUE(liekit_test::MatrixNear(Jp, Np, 1e-8));
  // Not vacuous: a gyro bias moves all three, an accelerometer bias velocity and position.
  EXPECT_GT(pim.dR_dbg().norm(), 0.5);
  EXPECT_GT(pim.dv_dbg().norm(), 0.5);
  EXPECT_GT(pim.dp_dba().norm(), 0.1);
}

// The first-order correction for b = b^ + s d misses a re-preintegration by O(s^2): halving s
// quarters the error (ratio in [3.5, 4.5]) for rotation, velocity and position, and the corrected
// values are much closer (< 1/20) than the uncorrected ones.
TEST(PreintegratedImu, BiasCorrectionErrorIsSecondOrder) {
  const Trajectory traj;
  const std::vector<Sample> samples = sample(traj, 0.2, 0.005, 200);
  const PreintegratedImu pim = preintegrate(samples, typical_noise());
  Vector6 d;
  d << 0.02, -0.01, 0.015, 0.2, -0.1, 0.15;
  std::vector<Vector3d> errors;
  for (const double s : {1.0, 0.5, 0.25}) {
    const Vector6 b = s * d;
    const PreintegratedImu exact = preintegrate(samples, ImuNoiseDensities{}, b);
    const Vector3d err(exact.delta_R().rminus(pim.corrected_delta_R(b)).norm(),
                       (exact.delta_v() - pim.corrected_delta_v(b)).norm(),
                       (exact.delta_p() - pim.corrected_delta_p(b)).norm());
    const Vector3d uncorrected(exact.delta_R().rminus(pim.delta_R()).norm(),
                               (exact.delta_v() - pim.delta_v()).norm(),
                               (exact.delta_p() - pim.delta_p()).norm());
    EXPECT_LT(err(0), uncorrected(0) / 20) << s;
    EXPECT_LT(err(1), uncorrected(1) / 20) << s;
    EXPECT_LT(err(2), uncorrected(2) / 20) << s;
    errors.push_back(err);
  }
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double ratio = errors[i](c) / errors[i + 1](c);
      EXPECT_GT(ratio, 3.5) << "component " << c << " at level " << i;
      EXPECT_LT(ratio, 4.5) << "component " << c << " at level " << i;
    }
  }
}

// At rest without rotation (w~ = a~ = 0) the noise is integrated white noise, in closed form for N
// steps of dt (T = N dt): Sigma_phi = sigma_g^2 T, Sigma_v = sigma_a^2 T, Sigma_vp = sigma_a^2
// T^2/2, Sigma_p = sigma_a^2 (T^3/3 - T dt^2/12), no rotation-translation coupling.  Sums of 400
// terms: 1e-12 relative.
TEST(PreintegratedImu, CovarianceOfIntegratedWhiteNoise) {
  const ImuNoiseDensities noise = typical_noise();
  const int n = 400;
  const double dt = 0.0025, T = n * dt;
  PreintegratedImu pim(noise);
  for (int k = 0; k < n; ++k) pim.integrate(Vector3d::Zero(), Vector3d::Zero(), dt);
  const double g2 = noise.gyro_noise_density * noise.gyro_noise_density;
  const double a2 = noise.accel_noise_density * noise.accel_noise_density;
  Matrix9 expected = Matrix9::Zero();
  expected.block<3, 3>(0, 0).diagonal().setConstant(g2 * T);
  expected.block<3, 3>(3, 3).diagonal().setConstant(a2 * T);
  expected.block<3, 3>(3, 6).diagonal().setConstant(a2 * T * T / 2);
  expected.block<3, 3>(6, 3).diagonal().setConstant(a2 * T * T / 2);
  expected.block<3, 3>(6, 6).diagonal().setConstant(a2 * (T * T * T / 3 - T * dt * dt / 12));
  EXPECT_LE(liekit_test::strict_rel_err(pim.covariance(), expected), 1e-12);
}

// The covariance is the first-order propagation of the sample noise.  With noise eta_k added to
// sample k and e(eta) = [log(dR^T dR(eta)), dv(eta) - dv, dp(eta) - dp], Sigma = sum_k J_k Q_k
// J_k^T with J_k = de/deta_k from numerical_jacobian of re-preintegrations and Q_k = diag(sigma_g^2
// I, sigma_a^2 I) / dt_k.  The recursion linearizes the discrete map exactly, so they agree to the
// differences' error (~1e-12 relative): 1e-9, along the closed-form motion with jittered steps.
TEST(PreintegratedImu, CovarianceIsTheLinearizedNoisePropagation) {
  const Trajectory traj;
  const ImuNoiseDensities noise = typical_noise();
  const std::vector<Sample> samples = sample(traj, 0.4, 0.01, 40, some_bias(), 0.3);
  const PreintegratedImu nominal = preintegrate(samples, noise, some_bias());
  Matrix9 expected = Matrix9::Zero();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto error = [&](const Vector6& eta) {
      std::vector<Sample> noisy = samples;
      noisy[k].gyro += eta.head<3>();
      noisy[k].accel += eta.tail<3>();
      const PreintegratedImu pim = preintegrate(noisy, ImuNoiseDensities{}, some_bias());
      Vector9 e;
      e << pim.delta_R().rminus(nominal.delta_R()), pim.delta_v() - nominal.delta_v(),
          pim.delta_p() - nominal.delta_p();
      return e;
    };
    const Eigen::Matrix<double, 9, 6> J = liekit::numerical_jacobian(error, Vector6::Zero().eval());
    Vector6 q;
    q << Vector3d::Constant(noise.gyro_noise_density * noise.gyro_noise_density),
        Vector3d::Constant(noise.accel_noise_density * noise.accel_noise_density);
    expected += J * (q / samples[k].dt).asDiagonal() * J.transpose();
  }
  EXPECT_LE(liekit_test::strict_rel_err(nominal.covariance(), expected), 1e-9);
}

// Monte Carlo: 2000 runs of 50 noisy samples (dt = 5 ms, discrete noise sigma / sqrt(dt)) along
// the closed-form motion.  The errors e = [log(dR^T dR~), dv~ - dv, dp~ - dp] whitened by the
// predicted covariance have sample covariance C ~ I: each entry of C - I has standard deviation
// <= sqrt(2 / 2000) = 0.032, so |C - I|_max <= 0.16 (5 sigma); trace(C)/9 - 1 has standard
// deviation sqrt(2 / 18000) = 0.0105 and is held to 0.05 (measured 0.079 and 1.011).  The noise
// is small (rotation error ~1e-2 rad) so that the linearization error (~1e-2 relative) stays
// below these bounds, yet the rotation-to-velocity coupling carries more than half of the velocity
// variance (x2.5 the accelerometer-only sigma_a^2 T): dropping it would fail.
TEST(PreintegratedImu, CovarianceMatchesMonteCarlo) {
  const Trajectory traj;
  ImuNoiseDensities noise;
  noise.gyro_noise_density = 0.02;
  noise.accel_noise_density = 0.02;
  const double dt = 0.005;
  const std::vector<Sample> samples = sample(traj, 0.5, dt, 50);
  const PreintegratedImu nominal = preintegrate(samples, noise);
  const Eigen::LLT<Matrix9> llt(nominal.covariance());
  ASSERT_EQ(llt.info(), Eigen::Success);

  std::mt19937_64 urbg(2024);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sg = noise.gyro_noise_density / std::sqrt(dt);
  const double sa = noise.accel_noise_density / std::sqrt(dt);
  const int runs = 2000;
  Matrix9 C = Matrix9::Zero();
  for (int run = 0; run < runs; ++run) {
    PreintegratedImu noisy(noise);
    for (const Sample& s : samples) {
      const Vector3d ng(normal(urbg), normal(urbg), normal(urbg));
      const Vector3d na(normal(urbg), normal(urbg), normal(urbg));
      noisy.integrate(s.gyro + sg * ng, s.accel + sa * na, s.dt);
    }
    Vector9 e;
    e << noisy.delta_R().rminus(nominal.delta_R()), noisy.delta_v() - nominal.delta_v(),
        noisy.delta_p() - nominal.delta_p();
    const Vector9 w = llt.matrixL().solve(e);
    C += w * w.transpose() / runs;
  }
  EXPECT_LE((C - Matrix9::Identity()).cwiseAbs().maxCoeff(), 0.16) << C;
  EXPECT_NEAR(C.trace() / 9, 1.0, 0.05);
  // The coupling is there: the velocity variance exceeds the accelerometer-only sigma_a^2 T.
  const double accel_only = noise.accel_noise_density * noise.accel_noise_density * 0.25;
  const double velocity_variance = nominal.covariance().block<3, 3>(3, 3).trace() / 3;
  EXPECT_GT(velocity_variance, 1.5 * accel_only);
}

// A random keyframe pair near the motion the preintegration predicts.
struct FactorCase {
  KeyframeState xi, xj;
  R6d bi;
};
FactorCase random_case(std::mt19937_64& urbg, const PreintegratedImu& pim, double spread) {
  std::normal_distribution<double> n(0.0, 1.0);
  FactorCase c;
  c.xi = KeyframeState::Random(urbg);
  Vector6 db;
  for (int k = 0; k < 6; ++k) db(k) = 0.02 * n(urbg);
  c.bi = R6d::from_vector(pim.bias() + db);
  Vector9 d;
  for (int k = 0; k < 9; ++k) d(k) = spread * n(urbg);
  c.xj = pim.predict(c.xi, c.bi.vector(), kGravity) + d;
  return c;
}

// At the state pim.predict() gives, every residual vanishes (to rounding, 1e-12 of |v|, |p| ~ 10);
// and the whitening makes |r|^2 = e^T Sigma^-1 e (1e-10 relative: Sigma is conditioned ~1e4).
TEST(ImuFactor, ZeroAtThePredictionAndWhitenedByTheCovariance) {
  const Trajectory traj;
  const PreintegratedImu pim = preintegrate(sample(traj, 0.1, 0.005, 100), typical_noise());
  const ImuFactor factor(pim, kGravity);
  std::mt19937_64 urbg(3);
  for (int trial = 0; trial < 20; ++trial) {
    FactorCase c = random_case(urbg, pim, 0.0);
    ImuFactor::Residual e, r;
    ASSERT_TRUE(factor.error(c.xi, c.bi, c.xj, e, nullptr, nullptr, nullptr));
    EXPECT_LE(e.norm(), 1e-12 * 10);
    c = random_case(urbg, pim, 0.1);
    ASSERT_TRUE(factor.error(c.xi, c.bi, c.xj, e, nullptr, nullptr, nullptr));
    ASSERT_TRUE(factor(c.xi, c.bi, c.xj, r, nullptr, nullptr, nullptr));
    const double mahalanobis = e.dot(pim.covariance().ldlt().solve(e));
    EXPECT_NEAR(r.squaredNorm(), mahalanobis, 1e-10 * mahalanobis);
  }
}

// The analytic right Jacobians of the whitened residual against numerical_jacobian (error
// ~eps^(4/5) relative to the Jacobians' size, which the whitening makes ~1e3): 1e-6 relative to
// the norm of each block, at states 0.3 away from the prediction and a bias 0.02 away from the
// linearization point (so Jr^-1(r_R) and the correction's dr_exp are exercised).  The bias random
// walk likewise.
TEST(ImuFactor, JacobiansMatchNumerical) {
  const Trajectory traj;
  const PreintegratedImu pim =
      preintegrate(sample(traj, 0.1, 0.005, 100, some_bias()), typical_noise(), 0.5 * some_bias());
  const ImuFactor factor(pim, kGravity);
  const est::ImuBiasRandomWalk walk(pim.noise(), pim.delta_t());
  std::mt19937_64 urbg(4);
  for (int trial = 0; trial < 20; ++trial) {
    const FactorCase c = random_case(urbg, pim, 0.3);
    ImuFactor::Residual r;
    ImuFactor::JacobianState J_xi, J_xj;
    ImuFactor::JacobianBias J_bi;
    ASSERT_TRUE(factor(c.xi, c.bi, c.xj, r, &J_xi, &J_bi, &J_xj));
    const auto residual = [&](const KeyframeState& xi, const R6d& bi, const KeyframeState& xj) {
      ImuFactor::Residual out;
      EXPECT_TRUE(factor(xi, bi, xj, out, nullptr, nullptr, nullptr));
      return out;
    };
    const Matrix9 N_xi = liekit::numerical_jacobian(
        [&](const KeyframeState& x) { return residual(x, c.bi, c.xj); }, c.xi);
    const Matrix9 N_xj = liekit::numerical_jacobian(
        [&](const KeyframeState& x) { return residual(c.xi, c.bi, x); }, c.xj);
    const Eigen::Matrix<double, 9, 6> N_bi =
        liekit::numerical_jacobian([&](const R6d& b) { return residual(c.xi, b, c.xj); }, c.bi);
    EXPECT_LE(liekit_test::strict_rel_err(J_xi, N_xi), 1e-6) << trial;
    EXPECT_LE(liekit_test::strict_rel_err(J_xj, N_xj), 1e-6) << trial;
    EXPECT_LE(liekit_test::strict_rel_err(J_bi, N_bi), 1e-6) << trial;

    const R6d bj = R6d::from_vector(c.bi.vector() + Vector6::Constant(0.01));
    est::ImuBiasRandomWalk::Residual rb;
    est::ImuBiasRandomWalk::Jacobian J_i, J_j;
    ASSERT_TRUE(walk(c.bi, bj, rb, &J_i, &J_j));
    const auto wr = [&](const R6d& a, const R6d& b) {
      est::ImuBiasRandomWalk::Residual out;
      EXPECT_TRUE(walk(a, b, out, nullptr, nullptr));
      return out;
    };
    EXPECT_LE(liekit_test::strict_rel_err(
                  J_i, liekit::numerical_jacobian([&](const R6d& a) { return wr(a, bj); }, c.bi)),
              1e-10);
    EXPECT_LE(liekit_test::strict_rel_err(
                  J_j, liekit::numerical_jacobian([&](const R6d& b) { return wr(c.bi, b); }, bj)),
              1e-10);
  }
}

// Bad input is reported, never turned into a silently wrong factor.
TEST(ImuFactor, RejectsInvalidPreintegrations) {
  const ImuNoiseDensities noise = typical_noise();
  const auto factor_rejects = [](const PreintegratedImu& pim, const char* what) {
    return ThrowsNaming<std::invalid_argument>([&] { ImuFactor{pim}; },
                                               {"estimation::ImuFactor", what});
  };
  PreintegratedImu empty(noise);
  EXPECT_TRUE(factor_rejects(empty, "no sample"));
  PreintegratedImu one(noise);
  one.integrate(Vector3d(0.1, 0, 0), Vector3d(0, 0, 9.81), 0.01);
  // dv and dp exactly correlated
  EXPECT_TRUE(factor_rejects(one, "covariance is not positive definite"));
  PreintegratedImu quiet(ImuNoiseDensities{});
  for (int k = 0; k < 10; ++k) quiet.integrate(Vector3d(0.1, 0, 0), Vector3d(0, 0, 9.81), 0.01);
  // zero noise: singular
  EXPECT_TRUE(factor_rejects(quiet, "covariance is not positive definite"));
  for (const double dt : {0.0, -0.01, std::nan("")}) {
    PreintegratedImu bad(noise);
    for (int k = 0; k < 10; ++k) bad.integrate(Vector3d(0.1, 0, 0), Vector3d(0, 0, 9.81), 0.01);
    bad.integrate(Vector3d(0.1, 0, 0), Vector3d(0, 0, 9.81), dt);
    EXPECT_FALSE(bad.finite()) << dt;
    EXPECT_TRUE(std::isnan(bad.delta_t())) << dt;
    EXPECT_TRUE(factor_rejects(bad, "preintegration is not finite")) << dt;
  }
  PreintegratedImu nan_sample(noise);
  for (int k = 0; k < 10; ++k) {
    nan_sample.integrate(Vector3d(0.1, 0, 0), Vector3d(0, std::nan(""), 9.81), 0.01);
  }
  EXPECT_FALSE(nan_sample.finite());
  EXPECT_TRUE(factor_rejects(nan_sample, "preintegration is not finite"));

  ImuNoiseDensities negative = noise;
  negative.accel_noise_density = -1;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { PreintegratedImu{negative}; },
      {"estimation::ImuNoiseDensities", "accel_noise_density = -1"}));
  ImuNoiseDensities no_walk = noise;
  no_walk.gyro_random_walk = 0;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { est::ImuBiasRandomWalk(no_walk, 1.0); },
      {"estimation::ImuBiasRandomWalk", "gyro_random_walk = 0"}));
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { est::ImuBiasRandomWalk(noise, 0.0); },
                                          {"estimation::ImuBiasRandomWalk", "interval", "got 0"}));
}

// ---- a small estimation problem --------------------------------------------------------------

// r = [log(R0^T R) / s_R; (p - p0) / s_p]: a pose prior on a keyframe.
struct PosePrior {
  SO3d R0;
  Vector3d p0;
  double s_R, s_p;
  bool operator()(const KeyframeState& x, Eigen::Matrix<double, 6, 1>& r,
                  Eigen::Matrix<double, 6, 9>* J) const {
    Matrix3d Jr_inv;
    r << x.get<0>().rminus(R0, J ? &Jr_inv : nullptr) / s_R, (x.get<1>().vector() - p0) / s_p;
    if (J) {
      J->setZero();
      J->block<3, 3>(0, 0) = Jr_inv / s_R;
      J->block<3, 3>(3, 3) = Matrix3d::Identity() / s_p;
    }
    return true;
  }
};
// r = (p - p0) / s_p.
struct PositionPrior {
  Vector3d p0;
  double s_p;
  bool operator()(const KeyframeState& x, Eigen::Matrix<double, 3, 1>& r,
                  Eigen::Matrix<double, 3, 9>* J) const {
    r = (x.get<1>().vector() - p0) / s_p;
    if (J) {
      J->setZero();
      J->block<3, 3>(0, 3) = Matrix3d::Identity() / s_p;
    }
    return true;
  }
};

struct Scenario {
  std::vector<KeyframeState> truth;      // by world-frame integration of the true rates
  std::vector<std::vector<Sample>> imu;  // the samples between keyframes k and k + 1
};

// Six keyframes 0.5 s apart, 200 Hz samples with a constant bias.  The truth is the plain
// world-frame integration of the bias-free rates, so the model is exact at the truth.
Scenario make_scenario(const Vector6& bias) {
  const Trajectory traj;
  Scenario s;
  const int keyframes = 6, n = 100;
  const double dt = 0.005, t0 = 0.2;
  Matrix3d R = traj.R(t0).rotation_matrix();
  Vector3d p = traj.p(t0), v = traj.v(t0);
  s.truth.push_back(traj.state(t0));
  for (int k = 0; k + 1 < keyframes; ++k) {
    s.imu.push_back(sample(traj, t0 + k * n * dt, dt, n, bias));
    for (const Sample& m : s.imu.back()) {
      const Vector3d a_world = kGravity + R * (m.accel - bias.tail<3>());
      p += v * m.dt + 0.5 * a_world * m.dt * m.dt;
      v += a_world * m.dt;
      R = R * SO3d::exp((m.gyro - bias.head<3>()) * m.dt).rotation_matrix();
    }
    s.truth.push_back(
        KeyframeState::from_parts(SO3d::project(R), R3d::from_vector(p), R3d::from_vector(v)));
  }
  return s;
}

// The variables of one solve and the problem over them: rotations by dead reckoning from the
// first (at the bias estimate), positions from the priors, velocities zero, biases at estimate.
struct Estimate {
  std::vector<KeyframeState> x;
  std::vector<R6d> b;
  optim::Problem problem;
};
void build(Estimate& e, const Scenario& s, const std::vector<PreintegratedImu>& pims,
           bool initialize) {
  const std::size_t K = s.truth.size();
  if (initialize) {
    e.x.assign(K, KeyframeState::Identity());
    e.b.assign(K, R6d::from_vector(pims[0].bias()));
    SO3d R = s.truth[0].get<0>();
    for (std::size_t k = 0; k < K; ++k) {
      if (k > 0) R = R * pims[k - 1].delta_R();
      e.x[k] = KeyframeState::from_parts(R, R3d::from_vector(s.truth[k].get<1>().vector()),
                                         R3d::from_vector(Vector3d::Zero()));
    }
  }
  std::vector<optim::Var<KeyframeState>> xv;
  std::vector<optim::Var<R6d>> bv;
  for (std::size_t k = 0; k < K; ++k) {
    xv.push_back(e.problem.add_variable(e.x[k]));
    bv.push_back(e.problem.add_variable(e.b[k]));
  }
  e.problem.add_analytic_residual<6>(
      PosePrior{s.truth[0].get<0>(), s.truth[0].get<1>().vector(), 1e-3, 1e-3}, xv[0]);
  for (std::size_t k = 1; k < K; ++k) {
    e.problem.add_analytic_residual<3>(PositionPrior{s.truth[k].get<1>().vector(), 1e-3}, xv[k]);
  }
  for (std::size_t k = 0; k + 1 < K; ++k) {
    est::add_imu_factor(e.problem, pims[k], xv[k], bv[k], xv[k + 1], bv[k + 1], kGravity);
  }
}

std::vector<PreintegratedImu> preintegrate_all(const Scenario& s, const std::vector<R6d>& at) {
  std::vector<PreintegratedImu> pims;
  for (std::size_t k = 0; k < s.imu.size(); ++k) {
    pims.push_back(preintegrate(s.imu[k], typical_noise(), at[k].vector()));
  }
  return pims;
}

optim::SparseOptions tight_sparse() {
  optim::SparseOptions o;
  o.ftol = 1e-15;
  o.gtol = 1e-12;
  o.xtol = 1e-15;
  o.max_iterations = 200;
  return o;
}

// Noiseless IMU between six keyframes, a pose prior on the first and position priors on the
// others, velocities and biases unknown (zero at the start).  Preintegrated at b^ = 0 the bias
// enters by the first-order correction, so the optimum is off the truth by the correction's
// second-order error: velocities within 3e-4 m/s, gyro bias within 1e-4 rad/s, accelerometer
// bias within 2e-3 m/s^2 (measured 7e-5, 2.4e-5, 3.5e-4).  liekit's sparse LM and Ceres
// (to_ceres, the same blocks through CeresResidual) reach the same final cost to 1e-8 relative and
// the same estimate to 1e-9 (measured 1e-14).  Re-preintegrated at the estimated bias and solved
// again, the error is second order in the first solve's bias error (~3.5e-4): velocities within
// 1e-8 m/s, biases within 2e-8, rotations within 1e-9 rad (measured 2e-10, 1.7e-9, 4e-11).
TEST(ImuEstimation, SparseLmAndCeresRecoverVelocitiesAndBias) {
  const Vector6 b_true = some_bias();
  const Scenario s = make_scenario(b_true);
  const std::size_t K = s.truth.size();
  const std::vector<PreintegratedImu> pims =
      preintegrate_all(s, std::vector<R6d>(K, R6d::Identity()));

  Estimate lk;
  build(lk, s, pims, true);
  const optim::SparseSummary summary = optim::solve_sparse(lk.problem, tight_sparse());
  ASSERT_TRUE(summary.converged()) << summary.message;

  Estimate ce;
  build(ce, s, pims, true);
  const liekit::CeresManifold<KeyframeState> state_manifold;
  const liekit::CeresManifold<R6d> bias_manifold;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  optim::to_ceres(ce.problem, cp, [&](int i) -> const ceres::Manifold* {
    return ce.problem.variable(i).tangent_size == 9
               ? static_cast<const ceres::Manifold*>(&state_manifold)
               : static_cast<const ceres::Manifold*>(&bias_manifold);
  });
  ceres::Solver::Options co;
  co.linear_solver_type = ceres::DENSE_QR;
  co.function_tolerance = 1e-16;
  co.gradient_tolerance = 1e-16;
  co.parameter_tolerance = 1e-16;
  co.max_num_iterations = 200;
  ceres::Solver::Summary cs;
  ceres::Solve(co, &cp, &cs);
  ASSERT_TRUE(cs.IsSolutionUsable()) << cs.BriefReport();

  EXPECT_GT(summary.final_cost, 0.0);
  EXPECT_LT(summary.final_cost, 1e-3 * summary.initial_cost);
  EXPECT_NEAR(cs.final_cost, summary.final_cost, 1e-8 * summary.final_cost);
  for (std::size_t k = 0; k < K; ++k) {
    const Vector3d v_true = s.truth[k].get<2>().vector();
    EXPECT_LE((lk.x[k].get<2>().vector() - v_true).norm(), 3e-4) << k;
    EXPECT_LE((lk.b[k].vector() - b_true).head<3>().norm(), 1e-4) << k;
    EXPECT_LE((lk.b[k].vector() - b_true).tail<3>().norm(), 2e-3) << k;
    EXPECT_LE((lk.x[k].get<2>().vector() - ce.x[k].get<2>().vector()).norm(), 1e-9) << k;
    EXPECT_LE((lk.b[k].vector() - ce.b[k].vector()).norm(), 1e-9) << k;
  }

  // Relinearize the preintegration at the estimate and solve again from it.
  Estimate again;
  again.x = lk.x;
  again.b = lk.b;
  build(again, s, preintegrate_all(s, lk.b), false);
  ASSERT_TRUE(optim::solve_sparse(again.problem, tight_sparse()).converged());
  for (std::size_t k = 0; k < K; ++k) {
    EXPECT_LE((again.x[k].get<2>().vector() - s.truth[k].get<2>().vector()).norm(), 1e-8) << k;
    EXPECT_LE((again.b[k].vector() - b_true).norm(), 2e-8) << k;
    EXPECT_LE(again.x[k].get<0>().rminus(s.truth[k].get<0>()).norm(), 1e-9) << k;
  }
}

}  // namespace test_preintegration

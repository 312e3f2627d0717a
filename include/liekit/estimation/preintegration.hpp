// On-manifold IMU preintegration and the IMU factor between two keyframes, after
//   C. Forster, L. Carlone, F. Dellaert, D. Scaramuzza, "On-Manifold Preintegration for Real-Time
//   Visual-Inertial Odometry", IEEE T-RO 33(1), 2017 (arXiv:1512.02363), sections V-VI and the
//   appendix; docs/preintegration.md has the derivations as implemented.
//
// Frames.  W is the world frame (gravity g_W, default (0, 0, -9.81)), B the IMU (body) frame.  A
// keyframe's state is KeyframeState = Bundle<SO3d, R3d, R3d> = (R, p, v): R = R_WB, p and v the
// position and velocity of B in W.  Its tangent is [phi; dp; dv] with
//   (R, p, v) (+) (phi, dp, dv) = (R exp(phi), p + dp, v + dv)
// (translations perturbed in the world frame, unlike Forster's R dp).  The IMU bias is an R6d
// b = (b_g; b_a), gyro first.  Equation numbers "Forster (33)" are the arXiv version's, written
// from memory and unchecked (docs/preintegration.md); the tests check the formulas themselves.
//
// Measurements (Forster (27)): gyro w~ = w_B + b_g + eta_g, accelerometer a~ = R^T (a_W - g_W) +
// b_a + eta_a, with eta_g, eta_a continuous-time white noise of densities sigma_g [rad/s/sqrt(Hz)]
// and sigma_a [m/s^2/sqrt(Hz)].  A sample (w~_k, a~_k, dt_k) is held constant over [t_k, t_k +
// dt_k] (Euler, Forster (31)); its discrete noise has covariance sigma^2 / dt_k I (Forster, after
// (31)).
//
// Preintegration at the bias estimate b^ (Forster (33), with w = w~_k - b^_g, a = a~_k - b^_a):
//   dR_{k+1} = dR_k exp(w dt)
//   dv_{k+1} = dv_k + dR_k a dt
//   dp_{k+1} = dp_k + dv_k dt + 1/2 dR_k a dt^2
// Noise (Forster appendix A): the error [dphi, dv, dp] (true = measured (-) error) propagates as
//   e_{k+1} = A_k e_k + B_k eta_k,   Sigma_{k+1} = A_k Sigma_k A_k^T + B_k diag(q_g, q_a) B_k^T,
//   A_k = [exp(w dt)^T 0 0; -dR_k [a]x dt  I  0; -1/2 dR_k [a]x dt^2  I dt  I],
//   B_k = [Jr dt  0; 0  dR_k dt; 0  1/2 dR_k dt^2],   Jr = dr_exp(w dt),  q = sigma^2 / dt.
// Bias Jacobians (Forster appendix B), by the same recursion (old values on the right):
//   dp/db_a += dv/db_a dt - 1/2 dR dt^2          dv/db_a -= dR dt
//   dp/db_g += dv/db_g dt - 1/2 dR [a]x dR/db_g dt^2
//   dv/db_g -= dR [a]x dR/db_g dt                dR/db_g  = exp(w dt)^T dR/db_g - Jr dt
// They are the exact derivatives of the discrete preintegration at b^.  First-order bias
// correction for b = b^ + db (Forster (44)):
//   dR(b) = dR exp(dR/db_g db_g),  dv(b) = dv + dv/db_g db_g + dv/db_a db_a,  dp(b) likewise.
//
// Residual between keyframes i and j (Forster (45)), T = t_j - t_i, bias b_i:
//   r_R = log(dR(b_i)^T R_i^T R_j)
//   r_v = R_i^T (v_j - v_i - g T) - dv(b_i)
//   r_p = R_i^T (p_j - p_i - v_i T - 1/2 g T^2) - dp(b_i)
// whitened by L^-1, Sigma = L L^T (so |L^-1 r|^2 = r^T Sigma^-1 r).  Right Jacobians (derived in
// docs/preintegration.md; Forster appendix C has them for his perturbations):
//   d r_R / d phi_i = -Jr^-1(r_R) R_j^T R_i,   d r_R / d phi_j = Jr^-1(r_R)
//   d r_R / d b_g   = -Jr^-1(r_R) exp(r_R)^T Jr(dR/db_g db_g) dR/db_g
//   d r_v / d phi_i = [R_i^T (v_j - v_i - g T)]x,  d r_v / d v_i = -R_i^T,  d r_v / d v_j = R_i^T
//   d r_p / d phi_i = [R_i^T (p_j - p_i - v_i T - 1/2 g T^2)]x,
//   d r_p / d p_i = -R_i^T,  d r_p / d p_j = R_i^T,  d r_p / d v_i = -R_i^T T
//   d r_v / d b = -[dv/db_g  dv/db_a],  d r_p / d b = -[dp/db_g  dp/db_a]
// Bias random walk (b' = eta_b, densities sigma_bg, sigma_ba): r_b = W (b_j - b_i) with
// W = diag(1 / (sigma_bg sqrt(T)) I, 1 / (sigma_ba sqrt(T)) I).
//
// Usage:
//   PreintegratedImu pim(noise, bias_estimate);          // at keyframe i
//   for (each sample) pim.integrate(gyro, accel, dt);   // no allocation, no throw
//   add_imu_factor(problem, pim, x_i, b_i, x_j, b_j);    // at keyframe j: IMU + bias residuals
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "../bundle.hpp"
#include "../detail/checks.hpp"
#include "../detail/rotation.hpp"
#include "../optim/problem.hpp"
#include "../rn.hpp"
#include "../so3.hpp"

namespace liekit::estimation {

// (R_WB, p_W, v_W): tangent [phi; dp; dv], see the top of the file.
using KeyframeState = Bundle<SO3d, R3d, R3d>;

// Continuous-time IMU noise, the four numbers of an IMU data sheet / Kalibr's imu.yaml.
struct ImuNoiseDensities {
  double gyro_noise_density = 0.0;   // sigma_g  [rad/s/sqrt(Hz)]
  double accel_noise_density = 0.0;  // sigma_a  [m/s^2/sqrt(Hz)]
  double gyro_random_walk = 0.0;     // sigma_bg [rad/s^2/sqrt(Hz)]
  double accel_random_walk = 0.0;    // sigma_ba [m/s^3/sqrt(Hz)]

  // Throws std::invalid_argument unless every density is finite and >= 0.
  void validate() const {
    const Eigen::Vector4d s(gyro_noise_density, accel_noise_density, gyro_random_walk,
                            accel_random_walk);
    liekit::detail::require(
        s.allFinite() && (s.array() >= 0.0).all(), "estimation::ImuNoiseDensities",
        "noise densities must be finite and >= 0, got gyro_noise_density = ", gyro_noise_density,
        ", accel_noise_density = ", accel_noise_density, ", gyro_random_walk = ", gyro_random_walk,
        ", accel_random_walk = ", accel_random_walk);
  }
};

class PreintegratedImu {
 public:
  using Vector3 = Eigen::Vector3d;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix3 = Eigen::Matrix3d;
  using Matrix9 = Eigen::Matrix<double, 9, 9>;

  // Starts an empty preintegration (identity, zero covariance) at the bias estimate (b_g; b_a).
  explicit PreintegratedImu(const ImuNoiseDensities& noise, const Vector6& bias = Vector6::Zero())
      : noise_(noise), bias_(bias) {
    noise_.validate();
    liekit::detail::require(bias.allFinite(), "estimation::PreintegratedImu",
                            "the bias estimate is not finite");
    reset(bias);
  }

  // Drops every sample and restarts at a new bias estimate.
  void reset(const Vector6& bias) {
    bias_ = bias;
    delta_R_ = SO3d::Identity();
    delta_v_.setZero();
    delta_p_.setZero();
    delta_t_ = 0.0;
    covariance_.setZero();
    dR_dbg_.setZero();
    dv_dbg_.setZero();
    dv_dba_.setZero();
    dp_dbg_.setZero();
    dp_dba_.setZero();
    num_samples_ = 0;
  }

  // Adds one sample: gyro [rad/s] and accelerometer (specific force) [m/s^2] in the body frame,
  // held over dt [s] > 0.  Hot path: no allocation, no throw.  A sample with dt <= 0 or any
  // non-finite value turns every output into NaN (see finite()), which ImuFactor rejects.
  void integrate(const Vector3& gyro, const Vector3& accel, double dt) {
    if (!(dt > 0.0)) dt = std::numeric_limits<double>::quiet_NaN();
    const Vector3 w = gyro - bias_.head<3>();
    const Vector3 a = accel - bias_.tail<3>();
    const double dt2 = dt * dt;

    Matrix3 Jr;
    const SO3d step = SO3d::exp(w * dt, &Jr);
    const Matrix3 R = delta_R_.rotation_matrix();
    const Matrix3 step_t = step.rotation_matrix().transpose();
    const Matrix3 Ra = R * liekit::detail::skew(a);  // dR [a]x

    // Covariance: A Sigma A^T + B diag(q_g I, q_a I) B^T, by blocks: A = [D 0 0; F I 0;
    // F dt/2  I dt  I] with D = exp(w dt)^T, F = -dR [a]x dt, so M = A Sigma and M A^T cost a third
    // of the dense 9x9 products.  Since R R^T = I, the accelerometer term is
    // q_a [dt^2 I, dt^3/2 I; dt^3/2 I, dt^4/4 I] in the (v, p) block.
    const Matrix3 F = -Ra * dt;
    const Eigen::Matrix<double, 3, 9> FS = F * covariance_.topRows<3>();
    Matrix9 M;
    M.topRows<3>() = step_t * covariance_.topRows<3>();
    M.middleRows<3>(3) = FS + covariance_.middleRows<3>(3);
    M.bottomRows<3>() =
        (0.5 * dt) * FS + dt * covariance_.middleRows<3>(3) + covariance_.bottomRows<3>();
    const Eigen::Matrix<double, 9, 3> MF = M.leftCols<3>() * F.transpose();
    Matrix9 next;
    next.leftCols<3>() = M.leftCols<3>() * step_t.transpose();
    next.middleCols<3>(3) = MF + M.middleCols<3>(3);
    next.rightCols<3>() = (0.5 * dt) * MF + dt * M.middleCols<3>(3) + M.rightCols<3>();
    const double qg = noise_.gyro_noise_density * noise_.gyro_noise_density / dt;
    const double qa = noise_.accel_noise_density * noise_.accel_noise_density / dt;
    next.block<3, 3>(0, 0) += (qg * dt2) * Jr * Jr.transpose();
    next.block<3, 3>(3, 3).diagonal().array() += qa * dt2;
    next.block<3, 3>(3, 6).diagonal().array() += qa * 0.5 * dt2 * dt;
    next.block<3, 3>(6, 3).diagonal().array() += qa * 0.5 * dt2 * dt;
    next.block<3, 3>(6, 6).diagonal().array() += qa * 0.25 * dt2 * dt2;
    covariance_ = next;

    // Bias Jacobians, p before v before R: each update reads the previous values.
    dp_dba_ += dv_dba_ * dt - 0.5 * R * dt2;
    dp_dbg_ += dv_dbg_ * dt - 0.5 * Ra * dR_dbg_ * dt2;
    dv_dba_ -= R * dt;
    dv_dbg_ -= Ra * dR_dbg_ * dt;
    dR_dbg_ = step_t * dR_dbg_ - Jr * dt;

    // The measurements, in the same order.
    const Vector3 Ra_dt = R * a * dt;
    delta_p_ += delta_v_ * dt + 0.5 * Ra_dt * dt;
    delta_v_ += Ra_dt;
    delta_R_ = delta_R_ * step;
    delta_t_ += dt;
    ++num_samples_;
  }

  // ---- the preintegrated measurements at bias() ------------------------------------------
  const SO3d& delta_R() const { return delta_R_; }     // R_i^T R_j
  const Vector3& delta_v() const { return delta_v_; }  // R_i^T (v_j - v_i - g T)
  const Vector3& delta_p() const { return delta_p_; }  // R_i^T (p_j - p_i - v_i T - g T^2 / 2)
  double delta_t() const { return delta_t_; }          // T = sum dt
  int num_samples() const { return num_samples_; }
  const Vector6& bias() const { return bias_; }  // the linearization point (b_g; b_a)
  const ImuNoiseDensities& noise() const { return noise_; }
  // Covariance of [dphi, dv, dp] (the residual order).
  const Matrix9& covariance() const { return covariance_; }

  // Jacobians of the measurements in the bias (rotation: right Jacobian of dR).
  const Matrix3& dR_dbg() const { return dR_dbg_; }
  const Matrix3& dv_dbg() const { return dv_dbg_; }
  const Matrix3& dv_dba() const { return dv_dba_; }
  const Matrix3& dp_dbg() const { return dp_dbg_; }
  const Matrix3& dp_dba() const { return dp_dba_; }

  // False when a sample was invalid (NaN, dt <= 0) or produced a non-finite value.
  bool finite() const {
    return delta_R_.coeffs().allFinite() && delta_v_.allFinite() && delta_p_.allFinite() &&
           std::isfinite(delta_t_) && covariance_.allFinite() && dR_dbg_.allFinite() &&
           dv_dbg_.allFinite() && dv_dba_.allFinite() && dp_dbg_.allFinite() && dp_dba_.allFinite();
  }

  // ---- first-order bias correction (Forster (44)) ----------------------------------------
  SO3d corrected_delta_R(const Vector6& bias) const {
    return delta_R_ * SO3d::exp(dR_dbg_ * (bias.head<3>() - bias_.head<3>()));
  }
  Vector3 corrected_delta_v(const Vector6& bias) const {
    const Vector6 db = bias - bias_;
    return delta_v_ + dv_dbg_ * db.head<3>() + dv_dba_ * db.tail<3>();
  }
  Vector3 corrected_delta_p(const Vector6& bias) const {
    const Vector6 db = bias - bias_;
    return delta_p_ + dp_dbg_ * db.head<3>() + dp_dba_ * db.tail<3>();
  }

  // The state at j from the state at i, the bias at i and gravity: where the residual is zero.
  KeyframeState predict(const KeyframeState& x_i, const Vector6& bias,
                        const Vector3& gravity = Vector3(0, 0, -9.81)) const {
    const Matrix3 Ri = x_i.get<0>().rotation_matrix();
    const Vector3 pi = x_i.get<1>().vector(), vi = x_i.get<2>().vector();
    const double T = delta_t_;
    return KeyframeState::from_parts(
        x_i.get<0>() * corrected_delta_R(bias),
        R3d::from_vector(pi + vi * T + 0.5 * gravity * T * T + Ri * corrected_delta_p(bias)),
        R3d::from_vector(vi + gravity * T + Ri * corrected_delta_v(bias)));
  }

 private:
  ImuNoiseDensities noise_;
  Vector6 bias_;
  SO3d delta_R_;
  Vector3 delta_v_, delta_p_;
  double delta_t_ = 0.0;
  Matrix9 covariance_;
  Matrix3 dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
  int num_samples_ = 0;
};

// The IMU residual [r_R; r_v; r_p] between (x_i, b_i) and x_j, whitened, as an analytic functor
// for optim::Problem::add_analytic_residual<9>(factor, x_i, b_i, x_j).  The bias at j enters
// only the random walk below.
class ImuFactor {
 public:
  using Residual = Eigen::Matrix<double, 9, 1>;
  using JacobianState = Eigen::Matrix<double, 9, 9>;
  using JacobianBias = Eigen::Matrix<double, 9, 6>;

  // Throws std::invalid_argument when the preintegration is not finite, holds no sample, or its
  // covariance is not positive definite (zero noise, or a single sample: dv and dp then share
  // one accelerometer noise and are exactly correlated).
  explicit ImuFactor(const PreintegratedImu& pim,
                     const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81))
      : pim_(pim), gravity_(gravity) {
    using liekit::detail::require;
    require(pim.num_samples() > 0, "estimation::ImuFactor", "the preintegration has no sample");
    require(pim.finite(), "estimation::ImuFactor",
            "the preintegration is not finite (a sample with NaN or dt <= 0)");
    require(gravity.allFinite(), "estimation::ImuFactor", "gravity is not finite");
    const Eigen::LLT<Eigen::Matrix<double, 9, 9>> llt(pim.covariance());
    require(llt.info() == Eigen::Success, "estimation::ImuFactor",
            "the covariance is not positive definite (zero noise density or a single sample?)");
    sqrt_information_ = llt.matrixL().solve(Eigen::Matrix<double, 9, 9>::Identity());
  }

  // The unwhitened [r_R; r_v; r_p] and its right Jacobians (any may be null).
  bool error(const KeyframeState& x_i, const R6d& b_i, const KeyframeState& x_j, Residual& r,
             JacobianState* J_xi, JacobianBias* J_bi, JacobianState* J_xj) const {
    using liekit::detail::skew;
    using Matrix3 = Eigen::Matrix3d;
    using Vector3 = Eigen::Vector3d;
    const SO3d Ri = x_i.get<0>(), Rj = x_j.get<0>();
    const Vector3 pi = x_i.get<1>().vector(), vi = x_i.get<2>().vector();
    const Vector3 pj = x_j.get<1>().vector(), vj = x_j.get<2>().vector();
    const Eigen::Matrix<double, 6, 1> db = b_i.vector() - pim_.bias();
    const double T = pim_.delta_t();

    Matrix3 J_corr;  // dr_exp of the rotation correction
    const Vector3 phi_corr = pim_.dR_dbg() * db.head<3>();
    const SO3d dR = pim_.delta_R() * SO3d::exp(phi_corr, &J_corr);
    const SO3d E = dR.inverse() * Ri.inverse() * Rj;
    Matrix3 Jinv;
    const Vector3 rR = E.log(&Jinv);
    const Matrix3 RiT = Ri.rotation_matrix().transpose();
    const Vector3 dv = RiT * (vj - vi - gravity_ * T);
    const Vector3 dp = RiT * (pj - pi - vi * T - 0.5 * gravity_ * T * T);
    r << rR, dv - pim_.corrected_delta_v(b_i.vector()), dp - pim_.corrected_delta_p(b_i.vector());

    // Column blocks: state [phi, dp, dv] (0, 3, 6); bias [b_g, b_a] (0, 3).
    if (J_xi) {
      J_xi->setZero();
      J_xi->block<3, 3>(0, 0) = -Jinv * (Rj.rotation_matrix().transpose() * Ri.rotation_matrix());
      J_xi->block<3, 3>(3, 0) = skew(dv);
      J_xi->block<3, 3>(3, 6) = -RiT;
      J_xi->block<3, 3>(6, 0) = skew(dp);
      J_xi->block<3, 3>(6, 3) = -RiT;
      J_xi->block<3, 3>(6, 6) = -RiT * T;
    }
    if (J_xj) {
      J_xj->setZero();
      J_xj->block<3, 3>(0, 0) = Jinv;
      J_xj->block<3, 3>(3, 6) = RiT;
      J_xj->block<3, 3>(6, 3) = RiT;
    }
    if (J_bi) {
      J_bi->setZero();
      J_bi->block<3, 3>(0, 0) = -Jinv * E.rotation_matrix().transpose() * J_corr * pim_.dR_dbg();
      J_bi->block<3, 3>(3, 0) = -pim_.dv_dbg();
      J_bi->block<3, 3>(3, 3) = -pim_.dv_dba();
      J_bi->block<3, 3>(6, 0) = -pim_.dp_dbg();
      J_bi->block<3, 3>(6, 3) = -pim_.dp_dba();
    }
    return r.allFinite();
  }

  // The whitened residual L^-1 [r_R; r_v; r_p]; false where it is not finite.
  bool operator()(const KeyframeState& x_i, const R6d& b_i, const KeyframeState& x_j, Residual& r,
                  JacobianState* J_xi, JacobianBias* J_bi, JacobianState* J_xj) const {
    if (!error(x_i, b_i, x_j, r, J_xi, J_bi, J_xj)) return false;
    r = sqrt_information_ * r;
    if (J_xi) *J_xi = sqrt_information_ * *J_xi;
    if (J_bi) *J_bi = sqrt_information_ * *J_bi;
    if (J_xj) *J_xj = sqrt_information_ * *J_xj;
    return true;
  }

  const PreintegratedImu& preintegration() const { return pim_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  // L^-1 with Sigma = L L^T (lower triangular).
  const Eigen::Matrix<double, 9, 9>& sqrt_information() const { return sqrt_information_; }

 private:
  PreintegratedImu pim_;
  Eigen::Vector3d gravity_;
  Eigen::Matrix<double, 9, 9> sqrt_information_;
};

// The bias random walk r_b = W (b_j - b_i) over an interval T, for
// optim::Problem::add_analytic_residual<6>(walk, b_i, b_j).
class ImuBiasRandomWalk {
 public:
  using Residual = Eigen::Matrix<double, 6, 1>;
  using Jacobian = Eigen::Matrix<double, 6, 6>;

  // Throws std::invalid_argument unless T > 0 and both random-walk densities are > 0.
  ImuBiasRandomWalk(const ImuNoiseDensities& noise, double T) {
    noise.validate();
    liekit::detail::require(std::isfinite(T) && T > 0.0, "estimation::ImuBiasRandomWalk",
                            "the interval must be finite and > 0, got ", T);
    liekit::detail::require(
        noise.gyro_random_walk > 0.0 && noise.accel_random_walk > 0.0,
        "estimation::ImuBiasRandomWalk",
        "random-walk densities must be > 0, got gyro_random_walk = ", noise.gyro_random_walk,
        ", accel_random_walk = ", noise.accel_random_walk);
    weights_ << Eigen::Vector3d::Constant(1.0 / (noise.gyro_random_walk * std::sqrt(T))),
        Eigen::Vector3d::Constant(1.0 / (noise.accel_random_walk * std::sqrt(T)));
  }

  bool operator()(const R6d& b_i, const R6d& b_j, Residual& r, Jacobian* J_i, Jacobian* J_j) const {
    r = weights_.cwiseProduct(b_j.vector() - b_i.vector());
    if (J_i) *J_i = -weights_.asDiagonal().toDenseMatrix();
    if (J_j) *J_j = weights_.asDiagonal().toDenseMatrix();
    return r.allFinite();
  }

  // The diagonal of W: 1 / (sigma sqrt(T)) per bias coordinate.
  const Eigen::Matrix<double, 6, 1>& weights() const { return weights_; }

 private:
  Eigen::Matrix<double, 6, 1> weights_;
};

// The residual blocks add_imu_factor created.
struct ImuFactorBlocks {
  int imu = -1;   // ImuFactor over (x_i, b_i, x_j)
  int bias = -1;  // ImuBiasRandomWalk over (b_i, b_j)
};

// Adds the IMU factor and the bias random walk between keyframes i and j.
inline ImuFactorBlocks add_imu_factor(optim::Problem& problem, const PreintegratedImu& pim,
                                      optim::Var<KeyframeState> x_i, optim::Var<R6d> b_i,
                                      optim::Var<KeyframeState> x_j, optim::Var<R6d> b_j,
                                      const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0,
                                                                                       -9.81)) {
  ImuFactorBlocks blocks;
  blocks.imu = problem.add_analytic_residual<9>(ImuFactor(pim, gravity), x_i, b_i, x_j);
  blocks.bias =
      problem.add_analytic_residual<6>(ImuBiasRandomWalk(pim.noise(), pim.delta_t()), b_i, b_j);
  return blocks;
}

}  // namespace liekit::estimation

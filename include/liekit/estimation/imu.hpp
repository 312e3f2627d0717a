// The IMU measurement model (reference notes 16.1) and IMU data synthesized from a known pose
// trajectory, so that filters can be tested without recorded data.
//
// For the pose T_WI = (R, p) of the IMU frame I in the world frame W, with the body velocity
// xi = (T^-1 dT/dt)^v = [v; omega] (liekit's SE3 tangent order, v = R^T dp/dt) and its time
// derivative xi' = [v'; omega'] (what BSpline<K, SE3d>::eval returns as vel and acc):
//
//   gyro           omega~ = omega + b_g + n_g                                        (16.1a)
//   accelerometer  a~ = R^T (p'' - g_W) + b_a + n_a = v' + omega x v - R^T g_W + b_a + n_a
//   magnetometer   m~ = R^T m_W + n_m
//
// g_W is the gravitational acceleration (0, 0, -9.81) in a z-up world: at rest the
// accelerometer reads +9.81 along the sensor's up axis.  The accelerometer line corrects
// (16.1b): the linear part of the body acceleration is v' = R^T p'' - omega x v (differentiate
// v = R^T p' with R' = R [omega]x), not R^T p''; and the notes' "+ q^-1 g_W" holds only for
// g_W pointing up.
//
// Noise: n_g, n_a, n_m are white, drawn per sample with standard deviation density / sqrt(dt)
// (a continuous white-noise density N [unit/sqrt(Hz)] sampled at 1/dt).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "../se3.hpp"
#include "../so3.hpp"
#include "../spline/bspline.hpp"
#include "imu_data.hpp"

namespace liekit::estimation {

inline constexpr double kStandardGravity = 9.80665;  // [m/s^2]

// (16.1a): the gyro reading from the body angular velocity.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> gyro_model(const Eigen::Matrix<Scalar, 3, 1>& omega,
                                       const Eigen::Matrix<Scalar, 3, 1>& bias,
                                       const Eigen::Matrix<Scalar, 3, 1>& noise) {
  return omega + bias + noise;
}

// (16.1b, corrected): the specific force from the body velocity xi = [v; omega] and its
// derivative xi_dot, with R = R_WI and g_W the gravitational acceleration in W.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> accelerometer_model(const SO3<Scalar>& R_WI,
                                                const Eigen::Matrix<Scalar, 6, 1>& xi,
                                                const Eigen::Matrix<Scalar, 6, 1>& xi_dot,
                                                const Eigen::Matrix<Scalar, 3, 1>& g_W,
                                                const Eigen::Matrix<Scalar, 3, 1>& bias,
                                                const Eigen::Matrix<Scalar, 3, 1>& noise) {
  const auto v = xi.template head<3>();
  const auto omega = xi.template tail<3>();
  return xi_dot.template head<3>() + omega.cross(v) - R_WI.inverse().act(g_W) + bias + noise;
}

// The magnetometer reading of the world field m_W.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> magnetometer_model(const SO3<Scalar>& R_WI,
                                               const Eigen::Matrix<Scalar, 3, 1>& m_W,
                                               const Eigen::Matrix<Scalar, 3, 1>& noise) {
  return R_WI.inverse().act(m_W) + noise;
}

// What to simulate.  The defaults are a z-up ENU world with BROAD's lab field (15 uT north,
// -38 uT vertical), so a Mahony filter's NWU state maps to this world by enu_from_nwu().
struct ImuSimulation {
  double dt = 0.0035;                                      // [s]
  Eigen::Vector3d gravity_world{0, 0, -kStandardGravity};  // [m/s^2]
  Eigen::Vector3d field_world{0, 15, -38};                 // [uT]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();     // [rad/s]
  Eigen::Vector3d acc_bias = Eigen::Vector3d::Zero();      // [m/s^2]
  double gyro_noise_density = 0;                           // [rad/s/sqrt(Hz)]
  double acc_noise_density = 0;                            // [m/s^2/sqrt(Hz)]
  double mag_noise_density = 0;                            // [uT/sqrt(Hz)]
  std::uint64_t seed = 1;
};

// Samples the trajectory T_WI(t) every sim.dt over [t_min, t_max] and returns the readings with
// the true attitude R_WI as truth (every sample flagged as movement), ready for a metric.
inline ImuRecording simulate_imu(const spline::BSpline<3, SE3d>& trajectory,
                                 const ImuSimulation& sim, const std::string& name = "synthetic") {
  if (!(sim.dt > 0) || !std::isfinite(sim.dt))
    throw std::invalid_argument("simulate_imu: dt must be finite and positive");
  std::mt19937_64 urbg(sim.seed);
  std::normal_distribution<double> normal;
  const double sqrt_rate = 1 / std::sqrt(sim.dt);
  auto noise = [&](double density) -> Eigen::Vector3d {
    Eigen::Vector3d n;
    for (int k = 0; k < 3; ++k) n[k] = normal(urbg);  // in order: repeatable across compilers
    return n * (density * sqrt_rate);
  };
  ImuRecording rec{name, sim.dt, {}};
  const double t0 = trajectory.t_min(), span = trajectory.t_max() - t0;
  const auto n = static_cast<std::size_t>(std::floor(span / sim.dt + 1e-9)) + 1;
  rec.samples.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t0 + double(i) * sim.dt;
    SE3d::Tangent xi, xi_dot;
    const SE3d T = trajectory.eval(t, &xi, &xi_dot);
    const SO3d R = T.so3();
    ImuSample& s = rec.samples.emplace_back();
    s.t = double(i) * sim.dt;
    s.gyr = gyro_model<double>(xi.tail<3>(), sim.gyro_bias, noise(sim.gyro_noise_density));
    s.acc = accelerometer_model<double>(R, xi, xi_dot, sim.gravity_world, sim.acc_bias,
                                        noise(sim.acc_noise_density));
    s.mag = magnetometer_model<double>(R, sim.field_world, noise(sim.mag_noise_density));
    s.truth = T.quaternion();
    s.movement = true;
  }
  return rec;
}

// A smooth test trajectory: a cubic B-spline through control poses every knot_dt seconds, the
// rotation increments up to max_angle [rad] about random axes, positions within +-reach [m]
// (0.05 m every 0.5 s: accelerations of ~1 m/s^2, so gravity dominates the accelerometer).  The
// first control pose has R = I, so the motion starts near level and facing north.
inline spline::BSpline<3, SE3d> random_trajectory(double duration, double knot_dt = 0.5,
                                                  double max_angle = 0.6, double reach = 0.05,
                                                  std::uint64_t seed = 7) {
  std::mt19937_64 urbg(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = static_cast<int>(std::ceil(duration / knot_dt)) + 3;
  std::vector<SE3d> ctrl;
  ctrl.reserve(static_cast<std::size_t>(n));
  SO3d R = SO3d::Identity();
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      Eigen::Vector3d a;
      for (int k = 0; k < 3; ++k) a[k] = u(urbg) * (max_angle / std::sqrt(3.0));
      R += a;
    }
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = reach * u(urbg);
    ctrl.push_back(SE3d::from_parts(R, p));
  }
  return spline::BSpline<3, SE3d>(0.0, knot_dt, std::move(ctrl));
}

}  // namespace liekit::estimation

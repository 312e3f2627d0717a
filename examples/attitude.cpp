// Attitude from an IMU with the Mahony filter, 9D (gyro + accelerometer + magnetometer) and 6D
// (no magnetometer), on a BROAD trial or, without one, on IMU data synthesized from a spline
// trajectory.
//
// Usage: attitude [output.csv [trial.csv]]   (default ./attitude.csv, synthetic data)
//
// The filter state is the sensor -> North-West-Up attitude; it starts from the BROAD authors'
// acc/mag init on the first sample, runs with BROAD's gains (Kp = 0.74, Ki = 0.0012) and the
// exact step x exp(omega dt), and is reported in ENU.  The CSV has one row per 20 ms or so:
//   t, movement, {roll,pitch,yaw}_{true,9d,6d} (ZYX Euler angles of sensor -> ENU, degrees;
//   true is NaN where the optical tracking was lost), total_9d, heading_9d, inclination_9d,
//   inclination_6d (the BROAD error angles, degrees).
// stdout: the BROAD RMSE of both modes.  scripts/plot.py draws the CSV.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include "broad/filters.hpp"
#include "liekit/estimation/imu.hpp"
#include "liekit/estimation/mahony.hpp"

namespace {

namespace est = liekit::estimation;
namespace broad = liekit::broad;
constexpr double kDeg = 180 / std::numbers::pi;

// ZYX Euler angles (roll, pitch, yaw) in degrees of the rotation sensor -> ENU.
Eigen::Vector3d roll_pitch_yaw(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  return kDeg * Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)),
                                std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                                std::atan2(R(1, 0), R(0, 0)));
}

// 3.5 s at rest on the ENU axes (where the authors' init is exact), then 40 s of rotation and
// a little translation; a consumer IMU's noise and gyro bias; BROAD's lab field.  As in BROAD,
// only the movement phase is scored.
est::ImuRecording synthetic_trial() {
  const auto motion = est::random_trajectory(40.0);
  constexpr int kRestKnots = 10;  // 10 equal control points: at rest over (10 - 3) knots
  constexpr double kKnotDt = 0.5, kRest = (kRestKnots - 3) * kKnotDt;
  std::vector<liekit::SE3d> ctrl(kRestKnots, motion.control_points().front());
  ctrl.insert(ctrl.end(), motion.control_points().begin() + 1, motion.control_points().end());
  est::ImuSimulation sim;
  sim.gyro_bias = Eigen::Vector3d(0.004, -0.003, 0.002);
  sim.gyro_noise_density = 2e-4;
  sim.acc_noise_density = 2e-3;
  sim.mag_noise_density = 5e-2;
  est::ImuRecording rec = est::simulate_imu(
      liekit::spline::BSpline<3, liekit::SE3d>(0.0, kKnotDt, ctrl), sim, "synthetic");
  for (est::ImuSample& s : rec.samples) s.movement = s.t > kRest;
  return rec;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_path = argc > 1 ? argv[1] : "attitude.csv";
  est::ImuRecording rec;
  try {
    rec = argc > 2 ? broad::read_csv(argv[2]) : synthetic_trial();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "attitude: %s\n", e.what());
    return 1;
  }
  const std::vector<Eigen::Quaterniond> nine = broad::run_mahony<liekit::S3d>(rec, true);
  const std::vector<Eigen::Quaterniond> six = broad::run_mahony<liekit::S3d>(rec, false);

  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "attitude: cannot write %s\n", out_path.c_str());
    return 1;
  }
  std::fprintf(out,
               "t,movement,roll_true,pitch_true,yaw_true,roll_9d,pitch_9d,yaw_9d,roll_6d,pitch_6d,"
               "yaw_6d,total_9d,heading_9d,inclination_9d,inclination_6d\n");
  const std::size_t stride = std::max<std::size_t>(1, std::size_t(0.02 / rec.dt));
  for (std::size_t i = 0; i < rec.samples.size(); i += stride) {
    const est::ImuSample& s = rec.samples[i];
    const Eigen::Vector3d t = roll_pitch_yaw(s.truth), a = roll_pitch_yaw(nine[i]),
                          b = roll_pitch_yaw(six[i]);
    const broad::AttitudeError e9 = broad::attitude_error(nine[i], s.truth);
    const broad::AttitudeError e6 = broad::attitude_error(six[i], s.truth);
    std::fprintf(out, "%.4f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f\n",
                 s.t, int(s.movement), t.x(), t.y(), t.z(), a.x(), a.y(), a.z(), b.x(), b.y(),
                 b.z(), kDeg * e9.total, kDeg * e9.heading, kDeg * e9.inclination,
                 kDeg * e6.inclination);
  }
  std::fclose(out);

  const broad::AttitudeRmse r9 = broad::rmse(rec, nine), r6 = broad::rmse(rec, six);
  std::printf("%s: %zu samples, %zu scored\n", rec.name.c_str(), rec.samples.size(), r9.count);
  std::printf("Mahony 9D  total %.4f  heading %.4f  inclination %.4f deg (RMSE)\n", r9.total_deg,
              r9.heading_deg, r9.inclination_deg);
  std::printf("Mahony 6D  inclination %.4f deg (heading is not observable without the field)\n",
              r6.inclination_deg);
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

// estimation/imu.hpp, mahony.hpp and the BROAD benchmark (benchmarks/broad): the BROAD reader's
// errors name their line; the metric on hand-checkable offsets; the authors' init; the IMU model
// against finite differences of a spline trajectory; the Mahony filter on SO3 and S3 (agreement,
// NaN inputs, convergence and gyro-bias recovery on synthetic data, passive and direct); and, when
// <LIEKIT_SHARED_DATA_DIR>/broad holds the trials, the README's spot values and the published
// RMSE.  Tests that need the data skip when it is absent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "broad/filters.hpp"
#include "liekit/estimation/imu.hpp"
#include "liekit/estimation/mahony.hpp"
#include "test_throws.hpp"

namespace test_attitude {

using liekit_test::ThrowsNaming;

namespace fs = std::filesystem;
namespace est = liekit::estimation;
namespace broad = liekit::broad;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Options = est::MahonyOptions;

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// ---- the reader ---------------------------------------------------------------------------

const std::string kHeader =
    "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z,movement";
const std::string kRow0 = "0.0000,0.1,0.2,0.3,0,0,9.81,15,0,-38,1,0,0,0,0";
const std::string kRow1 = "0.0035,0.1,0.2,0.3,0,0,9.81,15,0,-38,nan,nan,nan,nan,1";
const std::string kRow2 = "0.0070,0.1,0.2,0.3,0,0,9.81,15,0,-38,0.5,0.5,0.5,0.5,1";

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("liekit_test_attitude_" + name + ".csv");
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// The BroadError message of reading text, or "" when it parses.
std::string read_error(const std::string& name, const std::string& text) {
  try {
    broad::read_csv(write_temp(name, text));
  } catch (const broad::ReadError& e) {
    return e.what();
  }
  return "";
}

TEST(BroadReader, ParsesValuesNanTruthAndTimeStep) {
  const std::string path =
      write_temp("good", kHeader + "\n" + kRow0 + "\n" + kRow1 + "\n" + kRow2 + "\n");
  const est::ImuRecording rec = broad::read_csv(path);
  EXPECT_EQ(rec.name, "liekit_test_attitude_good");
  ASSERT_EQ(rec.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(rec.dt, 0.0035);
  const est::ImuSample& s = rec.samples[2];
  EXPECT_EQ(s.gyr, Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(s.acc, Vector3d(0, 0, 9.81));
  EXPECT_EQ(s.mag, Vector3d(15, 0, -38));
  EXPECT_EQ(s.truth.coeffs(), Eigen::Vector4d(0.5, 0.5, 0.5, 0.5));  // (x, y, z, w) storage
  EXPECT_TRUE(s.movement);
  EXPECT_FALSE(rec.samples[0].movement);
  EXPECT_TRUE(std::isnan(rec.samples[1].truth.w()));
  EXPECT_EQ(rec.samples[0].truth.w(), 1.0);  // csv w first
}

TEST(BroadReader, ErrorsNameTheLine) {
  const std::string ok = kHeader + "\n" + kRow0 + "\n" + kRow1 + "\n";
  auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  // A truncated last row (a partial write), on line 4.
  std::string e = read_error("truncated", ok + "0.0070,0.1,0.2,0.3,0,0,9.8");
  EXPECT_TRUE(has(e, "truncated.csv:4: expected 15 comma-separated cells")) << e;
  // A bad number on line 3.
  e = read_error("badnum", kHeader + "\n" + kRow0 + "\n" +
                               "0.0035,0.1,0.2x,0.3,0,0,9.81,15,0,-38,1,0,0,0,1\n");
  EXPECT_TRUE(has(e, "badnum.csv:3: expected a number in column 3, got '0.2x'")) << e;
  // A wrong header.
  e = read_error("header", "time,gx\n" + kRow0 + "\n");
  EXPECT_TRUE(has(e, "header.csv:1: expected the BROAD header")) << e;
  EXPECT_TRUE(has(e, "got 'time,gx'")) << e;
  // 'nan' where only the truth may be missing, on line 2.
  e = read_error("nangyr",
                 kHeader + "\nnan,0.1,0.2,0.3,0,0,9.81,15,0,-38,1,0,0,0,0\n" + kRow1 + "\n");
  EXPECT_TRUE(has(e, "nangyr.csv:2: expected a finite number in column 1")) << e;
  // A sample missing: t jumps from 0.0035 to 0.0105 on line 4.
  e = read_error("gap", ok + "0.0105,0.1,0.2,0.3,0,0,9.81,15,0,-38,1,0,0,0,1\n");
  EXPECT_TRUE(has(e, "gap.csv:4: expected a constant time step")) << e;
  // A 16th cell, and movement = 2.
  e = read_error("extra", ok + kRow2 + ",7\n");
  EXPECT_TRUE(has(e, "extra.csv:4: expected 15 comma-separated cells")) << e;
  e = read_error("movement", ok + "0.0070,0.1,0.2,0.3,0,0,9.81,15,0,-38,1,0,0,0,2\n");
  EXPECT_TRUE(has(e, "movement.csv:4: expected movement 0 or 1")) << e;
  e = read_error("missing_file_dir/none", "");
  EXPECT_TRUE(has(e, "cannot open")) << e;
}

// ---- the metric and the init --------------------------------------------------------------

// n samples of the given truth, all in movement.
est::ImuRecording constant_truth(const Quaterniond& truth, int n) {
  est::ImuRecording rec{"const", 0.01, {}};
  for (int i = 0; i < n; ++i)
    rec.samples.push_back(
        {0.01 * i, Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(), truth, true});
  return rec;
}

// Tolerance 1e-9 degrees: acos near 1 loses half the digits (its error is eps / sin(angle)),
// still 1e-14 rad at 10 degrees; 1e-9 leaves room and catches any formula slip.
TEST(BroadMetric, ConstantOffsetsGiveTheirAngle) {
  const Quaterniond truth(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  const est::ImuRecording rec = constant_truth(truth, 10);
  // A heading offset is a rotation about the earth vertical, applied on the left.
  const Quaterniond yaw(Eigen::AngleAxisd(10 * kDeg, Vector3d::UnitZ()));
  broad::AttitudeRmse r = broad::rmse(rec, std::vector<Quaterniond>(10, yaw * truth));
  EXPECT_NEAR(r.total_deg, 10, 1e-9);
  EXPECT_NEAR(r.heading_deg, 10, 1e-9);
  EXPECT_NEAR(r.inclination_deg, 0, 1e-9);
  EXPECT_EQ(r.count, 10u);
  // A tilt about the earth x axis is all inclination; the sign of the quaternion is irrelevant.
  const Quaterniond roll(Eigen::AngleAxisd(-10 * kDeg, Vector3d::UnitX()));
  const Quaterniond est_q = roll * truth;
  r = broad::rmse(rec, std::vector<Quaterniond>(10, Quaterniond(-est_q.coeffs())));
  EXPECT_NEAR(r.total_deg, 10, 1e-9);
  EXPECT_NEAR(r.heading_deg, 0, 1e-9);
  EXPECT_NEAR(r.inclination_deg, 10, 1e-9);
}

TEST(BroadMetric, SkipsRestAndMissingTruthButNotANanEstimate) {
  est::ImuRecording rec = constant_truth(Quaterniond::Identity(), 4);
  rec.samples[0].movement = false;  // at rest: not counted, whatever its error
  rec.samples[1].truth.coeffs().setConstant(kNan);
  std::vector<Quaterniond> q(4, Quaterniond(Eigen::AngleAxisd(3 * kDeg, Vector3d::UnitZ())));
  q[0] = Quaterniond(Eigen::AngleAxisd(90 * kDeg, Vector3d::UnitX()));
  q[3] = Quaterniond(Eigen::AngleAxisd(4 * kDeg, Vector3d::UnitZ()));
  const broad::AttitudeRmse r = broad::rmse(rec, q);
  EXPECT_EQ(r.count, 2u);
  EXPECT_NEAR(r.total_deg, std::sqrt((9.0 + 16.0) / 2), 1e-9);  // samples 2 and 3 only
  q[2].coeffs().setConstant(kNan);                              // a diverged filter must not score
  EXPECT_TRUE(std::isnan(broad::rmse(rec, q).total_deg));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { broad::rmse(rec, std::vector<Quaterniond>(3)); }, {"broad::rmse", "3 estimates for"}));
}

// A level sensor on the ENU axes, in BROAD's lab field: the authors' init is then the true NWU
// attitude, a yaw of -90 degrees, and maps to the identity in ENU (1e-15: a few roundings).
TEST(BroadInit, LevelSensorOnTheEnuAxes) {
  const Quaterniond q = broad::quat_from_acc_mag(Vector3d(0, 0, 9.81), Vector3d(0, 15, -38));
  EXPECT_NEAR(q.angularDistance(Quaterniond(Eigen::AngleAxisd(-90 * kDeg, Vector3d::UnitZ()))), 0,
              1e-15);
  EXPECT_NEAR((est::enu_from_nwu() * q).angularDistance(Quaterniond::Identity()), 0, 1e-15);
  EXPECT_NEAR(q.norm(), 1, 1e-15);
}

// ---- the IMU model ------------------------------------------------------------------------

// The model against finite differences of the spline pose, independent of its vel/acc: the
// central second difference has truncation error h^2/12 |p''''| (measured 5e-6 m/s^2 at
// h = 1e-3 s, so ~2e-7 at h = 2e-4) and rounding eps |p| / h^2 ~ 1e-8: 1e-6 m/s^2.  The notes'
// (16.1b) as printed (v' in place of R^T p'') is off by |omega x v|, well above that.
TEST(ImuModel, MatchesFiniteDifferencesOfTheTrajectory) {
  const auto traj = est::random_trajectory(4.0, 0.5, 0.6, 1.0);  // 1 m: a large omega x v
  const Vector3d g(0, 0, -est::kStandardGravity), zero = Vector3d::Zero();
  const double h = 2e-4;
  double worst_printed = 0;
  for (double t = 0.3; t < 3.7; t += 0.37) {
    liekit::SE3d::Tangent xi, xi_dot;
    const liekit::SE3d T = traj.eval(t, &xi, &xi_dot);
    const liekit::SO3d R = T.so3();
    const Vector3d pm = traj(t - h).translation(), p0 = T.translation(),
                   pp = traj(t + h).translation();
    const Vector3d pdd = (pp - 2 * p0 + pm) / (h * h);
    const Vector3d f = est::accelerometer_model<double>(R, xi, xi_dot, g, zero, zero);
    EXPECT_LT((f - R.rotation_matrix().transpose() * (pdd - g)).norm(), 1e-6) << "t = " << t;
    // The gyro: body rate from the relative rotation over [t - h, t + h].
    const Vector3d omega_fd = (traj(t - h).so3().inverse() * traj(t + h).so3()).log() / (2 * h);
    const Vector3d omega = est::gyro_model<double>(xi.tail<3>(), zero, zero);
    EXPECT_LT((omega - omega_fd).norm(), 1e-5 * std::max(1.0, omega.norm())) << "t = " << t;
    worst_printed = std::max(worst_printed, (xi_dot.head<3>() - R.inverse().act(g) - f).norm());
    EXPECT_LT((est::magnetometer_model<double>(R, Vector3d(0, 15, -38), zero) -
               R.rotation_matrix().transpose() * Vector3d(0, 15, -38))
                  .norm(),
              1e-12);
  }
  EXPECT_GT(worst_printed, 0.1);  // m/s^2: the omega x v term matters
}

TEST(ImuModel, SimulationAtRestReadsGravityAndField) {
  // Four identical control poses: the sensor rests at R = I.
  const liekit::spline::BSpline<3, liekit::SE3d> still(0.0, 1.0, std::vector<liekit::SE3d>(4));
  est::ImuSimulation sim;
  sim.gyro_bias = Vector3d(0.01, -0.02, 0.03);
  const est::ImuRecording rec = est::simulate_imu(still, sim);
  ASSERT_EQ(rec.samples.size(), std::size_t(1.0 / sim.dt) + 1);
  for (const est::ImuSample& s : {rec.samples.front(), rec.samples.back()}) {
    EXPECT_LT((s.acc - Vector3d(0, 0, est::kStandardGravity)).norm(), 1e-12);
    EXPECT_LT((s.gyr - sim.gyro_bias).norm(), 1e-12);
    EXPECT_LT((s.mag - sim.field_world).norm(), 1e-12);
  }
}

// ---- the filter on synthetic data ---------------------------------------------------------

template <class G>
class MahonySynthetic : public ::testing::Test {};
using RotationGroups = ::testing::Types<liekit::SO3d, liekit::S3d>;
TYPED_TEST_SUITE(MahonySynthetic, RotationGroups);

struct Synthetic {
  est::ImuRecording rec;
  Vector3d bias;
};

// 60 s of rotation (no translation: its accelerations would bias the gravity reference), a
// constant gyro bias, white noise of a consumer IMU, and a field with a 34 degree dip (BROAD's
// lab has 68, which makes heading slow to correct; see the gains below).
const Synthetic& synthetic() {
  static const Synthetic data = [] {
    est::ImuSimulation sim;
    sim.field_world = Vector3d(0, 30, -20);
    sim.gyro_bias = Vector3d(0.02, -0.015, 0.01);
    sim.gyro_noise_density = 2e-4;
    sim.acc_noise_density = 2e-3;
    sim.mag_noise_density = 5e-2;
    const auto trajectory = est::random_trajectory(60.0, 0.5, 0.6, 0.0);
    return Synthetic{est::simulate_imu(trajectory, sim), sim.gyro_bias};
  }();
  return data;
}

// Runs a filter from a 40 degree attitude error; returns the worst attitude error over the last
// 20 s (radians) and the final bias error (rad/s).
template <class G>
std::pair<double, double> converge(const Options& o, bool use_mag) {
  const Synthetic& d = synthetic();
  const Quaterniond enu_from_nwu = est::enu_from_nwu();
  const Quaterniond start =
      enu_from_nwu.conjugate() * d.rec.samples[0].truth *
      Quaterniond(Eigen::AngleAxisd(40 * kDeg, Vector3d(1, -1, 2).normalized()));
  est::Mahony<G> filter(o, G::from_quaternion(start));
  double worst = 0;
  for (const est::ImuSample& s : d.rec.samples) {
    if (use_mag) {
      filter.update(s.gyr, s.acc, s.mag, d.rec.dt);
    } else {
      filter.update(s.gyr, s.acc, d.rec.dt);
    }
    if (s.t < 40) continue;
    const Quaterniond q = enu_from_nwu * filter.attitude().quaternion();
    if (use_mag) {
      worst = std::max(worst, q.angularDistance(s.truth));
    } else {  // 6D: only the tilt, the angle between the estimated and true up directions
      const Vector3d up = q.conjugate() * Vector3d::UnitZ(),
                     up_true = s.truth.conjugate() * Vector3d::UnitZ();
      worst = std::max(worst, std::acos(std::min(1.0, up.dot(up_true))));
    }
  }
  return {worst, (filter.gyro_bias() - d.bias).norm()};
}

// Gains for a settling time of a few seconds (BROAD's Ki = 0.0012 takes minutes).  Linearised,
// an error angle d about an axis with error gain k (the sum of sin^2 of the angles between the
// axis and the reference directions: ~1 for tilt, cos^2(dip) ~ 0.69 for heading) obeys
// d'' + k Kp d' + k Ki d = 0: with Kp = 1, Ki = 0.2 the slowest time constant is 3.6 s, so
// after 40 s the start error (40 degrees) is gone.  What remains, measured: 0.15 degrees
// without noise (the estimate after an update is a sample ahead of the truth, |omega| dt), 0.22
// with noise; tilt 0.15 in 6D; bias error 3e-4 rad/s.  Tolerances about 3x those: 0.6 degrees,
// 0.5 degrees in 6D, 1e-3 rad/s (4 % of the 0.027 rad/s bias); without the integral term the
// bias error is the whole bias.
TYPED_TEST(MahonySynthetic, PassiveAndDirectConvergeAndRecoverTheBias) {
  for (const auto form : {Options::Form::Passive, Options::Form::Direct}) {
    Options o;
    o.kp = 1.0;
    o.ki = 0.2;
    o.form = form;
    const auto [attitude_9d, bias_9d] = converge<TypeParam>(o, true);
    EXPECT_LT(attitude_9d, 0.6 * kDeg) << "form " << int(form);
    EXPECT_LT(bias_9d, 1e-3) << "form " << int(form);
    const auto [tilt_6d, bias_6d] = converge<TypeParam>(o, false);
    EXPECT_LT(tilt_6d, 0.5 * kDeg) << "form " << int(form);
    EXPECT_LT(bias_6d, 1e-3) << "form " << int(form);
    o.ki = 0;  // without the integral the bias stays unknown
    EXPECT_GT(converge<TypeParam>(o, true).second, 0.02) << "form " << int(form);
  }
}

// The state stays on the group to rounding over 10^6 updates (2e5 under the sanitizers) at
// 2.5 rad/s, for both steps: the exact step renormalizes by one Newton step, the first-order
// one by the exact norm.  Bound 1e-14 on | |q|^2 - 1 | or max |R^T R - I|: a few eps, where a
// missing renormalization drifts by about sqrt(n) eps = 1e-13 and a wrong one by 1e-5 per step.
TYPED_TEST(MahonySynthetic, StaysOnTheGroup) {
#ifdef LIEKIT_TEST_LITE
  constexpr int kSteps = 200000;
#else
  constexpr int kSteps = 1000000;
#endif
  for (const auto step : {Options::Step::Exact, Options::Step::FirstOrder}) {
    Options o;
    o.step = step;
    est::Mahony<TypeParam> filter(o);
    double worst = 0;
    for (int i = 0; i < kSteps; ++i) {
      const double t = 1e-3 * i;
      const Vector3d gyr(2 * std::sin(t), 1.5 * std::cos(0.7 * t), 0.5);
      filter.update(gyr, Vector3d(0.1, 0.2, 9.8), Vector3d(20, 3, -40), 1e-2);
      if (i % 1000 != 999) continue;
      const Eigen::Matrix3d R = filter.attitude().rotation_matrix();
      worst =
          std::max(worst, (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
      if constexpr (liekit::SameGroup<TypeParam, liekit::S3d>)
        worst = std::max(worst, std::abs(filter.attitude().coeffs().squaredNorm() - 1));
    }
    EXPECT_LT(worst, 1e-14) << "step " << int(step);
  }
}

// SO3 and S3 run the same algorithm: they agree to rounding (1e-9 rad over 17000 samples; the
// filter is contracting, so the ~1e-16 per-step differences do not accumulate).
TEST(Mahony, SO3AndS3AgreeOnSyntheticData) {
  const Synthetic& d = synthetic();
  for (const auto step : {Options::Step::Exact, Options::Step::FirstOrder}) {
    for (const auto form : {Options::Form::Passive, Options::Form::Direct}) {
      Options o;
      o.step = step;
      o.form = form;
      const auto a = broad::run_mahony<liekit::SO3d>(d.rec, true, o);
      const auto b = broad::run_mahony<liekit::S3d>(d.rec, true, o);
      double worst = 0;
      for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, a[i].angularDistance(b[i]));
      EXPECT_LT(worst, 1e-9) << "step " << int(step) << " form " << int(form);
    }
  }
}

// A bad sample never reaches the state: a zero or NaN accelerometer (magnetometer) drops its term,
// a NaN gyro or dt the sample.  Equalities to 1e-15: the same operations in the same order.
TEST(Mahony, BadInputsAreSkippedNotPropagated) {
  const liekit::S3d x0 = liekit::S3d::exp(Vector3d(0.3, -0.2, 0.1));
  const Vector3d gyr(0.1, 0.2, -0.3), acc(1, 2, 9), mag(15, 3, -38);
  const double dt = 0.01;
  Options o;
  est::Mahony<liekit::S3d> filter(o, x0);
  filter.update(gyr, Vector3d::Zero(), dt);  // no correction: the gyro alone
  EXPECT_TRUE(filter.attitude().isApprox(x0 + Vector3d(gyr * dt), 1e-15));
  EXPECT_EQ(filter.integral(), Vector3d::Zero());

  est::Mahony<liekit::S3d> nine(o, x0), six(o, x0);
  nine.update(gyr, acc, Vector3d(kNan, 0, 0), dt);  // a NaN field: the 6D update
  six.update(gyr, acc, dt);
  EXPECT_TRUE(nine.attitude().isApprox(six.attitude(), 1e-15));
  EXPECT_TRUE(nine.integral().isApprox(six.integral(), 1e-15));

  const liekit::S3d before = nine.attitude();
  nine.update(Vector3d(kNan, 0, 0), acc, mag, dt);
  nine.update(gyr, acc, mag, kNan);
  nine.update(gyr, Vector3d(kNan, kNan, kNan), Vector3d::Zero(), dt);
  EXPECT_TRUE(nine.attitude().coeffs().allFinite());
  EXPECT_TRUE(nine.attitude().isApprox(before + Vector3d((gyr + nine.integral()) * dt), 1e-15));
}

// The first-order step is the Cayley map on both groups: with no correction (Kp = Ki = 0) one
// update gives x (I - P/2)^-1 (I + P/2), P = hat(omega dt), a rotation by 2 atan(|p|/2), not
// |p|.  A 0.5 rad step makes the difference from exp (2e-3 rad) visible; 1e-14: a few roundings.
template <class G>
Eigen::Matrix3d first_order_step(const G& x0, const Vector3d& p) {
  Options o;
  o.kp = o.ki = 0;
  o.step = Options::Step::FirstOrder;
  est::Mahony<G> filter(o, x0);
  filter.update(p, Vector3d(0, 0, 1), 1.0);
  return filter.attitude().rotation_matrix();
}

TEST(Mahony, FirstOrderStepIsTheCayleyMap) {
  const Vector3d p(0.3, -0.2, 0.35);
  const liekit::SO3d x0 = liekit::SO3d::exp(Vector3d(0.1, 0.7, -0.4));
  const Eigen::Matrix3d P = liekit::SO3d::hat(p), I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d cayley = x0.rotation_matrix() * (I - P / 2).inverse() * (I + P / 2);
  EXPECT_LT((first_order_step(x0, p) - cayley).norm(), 1e-14);
  EXPECT_LT((first_order_step(x0.to_s3(), p) - cayley).norm(), 1e-14);
  EXPECT_GT((first_order_step(x0, p) - (x0 + p).rotation_matrix()).norm(), 1e-3);
}

// Errata check of notes 16.2 (continuous passive filter, R_y = R): with the error
// R~ = R^^T R (the notes print R^ R_y) and omega = vex(P_a(R~)),
// d/dt (1/2) tr(I - R~) = -k_p |omega|^2 (the notes print -k_p/2 |omega|^2).  Central
// difference of the flow, h = 1e-5: truncation ~ h^2 = 1e-10, rounding eps / h ~ 1e-11, so 1e-8.
TEST(Mahony, LyapunovRateOfThePassiveFilter) {
  const liekit::SO3d R = liekit::SO3d::exp(Vector3d(0.4, -0.7, 0.2));
  const liekit::SO3d R_hat = liekit::SO3d::exp(Vector3d(-0.3, 0.5, 1.1));
  const Vector3d Omega(0.3, -1.2, 0.8);
  const double kp = 0.9, h = 1e-5;
  auto omega_of = [](const liekit::SO3d& Rh, const liekit::SO3d& Rt) -> Vector3d {
    const Eigen::Matrix3d E = (Rh.inverse() * Rt).rotation_matrix();
    return Vector3d(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1)) / 2;
  };
  const Vector3d omega = omega_of(R_hat, R);
  auto V = [&](double s) {
    const liekit::SO3d Rs = R + Vector3d(Omega * s);
    const liekit::SO3d Rhs = R_hat + Vector3d((Omega + kp * omega) * s);
    return 0.5 * (3 - (Rhs.inverse() * Rs).rotation_matrix().trace());
  };
  const double rate = (V(h) - V(-h)) / (2 * h);
  EXPECT_NEAR(rate, -kp * omega.squaredNorm(), 1e-8);
  EXPECT_LT(rate, 0);
}

// ---- BROAD --------------------------------------------------------------------------------

fs::path broad_file(const std::string& stem) {
  return fs::path(LIEKIT_SHARED_DATA_DIR) / "broad" / (stem + ".csv");
}

// Each trial is read once (a second under ASan).
const est::ImuRecording* broad_trial(const std::string& stem) {
  static std::map<std::string, est::ImuRecording> cache;
  const fs::path path = broad_file(stem);
  if (!fs::exists(path)) return nullptr;
  auto it = cache.find(stem);
  if (it == cache.end()) it = cache.emplace(stem, broad::read_csv(path.string())).first;
  return &it->second;
}

#define LIEKIT_BROAD_OR_SKIP(rec, stem)             \
  const est::ImuRecording* rec = broad_trial(stem); \
  if (!rec) GTEST_SKIP() << broad_file(stem) << " not present (BROAD data in ../shared)"

const std::string kTrial01 = "01_undisturbed_slow_rotation_A";

TEST(Broad, InitialStateMatchesTheReadme) {
  LIEKIT_BROAD_OR_SKIP(rec, kTrial01);
  const Quaterniond q = broad::quat_from_acc_mag(rec->samples[0].acc, rec->samples[0].mag);
  // The README prints 12 digits: 1e-11.
  EXPECT_NEAR(q.w(), 0.723799406629, 1e-11);
  EXPECT_NEAR(q.x(), 0.02145036995, 1e-11);
  EXPECT_NEAR(q.y(), 0.004005922434, 1e-11);
  EXPECT_NEAR(q.z(), -0.689665319686, 1e-11);
}

// The README's q_ENU (w, x, y, z) after rows 0, 9999, 29999, 56939 of trial 01 (first-order
// step, Kp = 0.74, Ki = 0.0012).  They are printed to 10 decimals (rounding <= 5e-11); a double
// build of the same steps differs by ~1e-16 per step in a contracting filter, so 2e-10 per
// component.  In float, rounding (6e-8 a step) random-walks the heading, which 9D corrects only
// slowly (time constant ~10 s = 3000 samples) and 6D never (57000 samples): sqrt(N) 6e-8 is
// 3e-6 and 1.4e-5; measured over the whole trial, 1.5e-5 (9D) and 3.8e-5 (6D) from the double
// run (the authors' float C code: 5e-6, 7e-6).  Float tolerances 5e-5 and 1e-4.
template <class G>
void expect_spot_values(const est::ImuRecording& rec, double tol_9d, double tol_6d) {
  const int rows[4] = {0, 9999, 29999, 56939};
  const double spot9[4][4] = {{0.9994732869, 0.0122558809, 0.0179201901, 0.0241207152},
                              {0.9959631694, -0.0245519951, -0.0055534428, 0.0861610353},
                              {0.1904793418, -0.9432736456, -0.1445311770, -0.2303544851},
                              {0.9975783326, -0.0199749802, -0.0015583584, 0.0666036186}};
  const double spot6[4][4] = {{0.9994717421, 0.0122535857, 0.0179757992, 0.0241445027},
                              {0.9838838582, -0.0247585267, 0.0058074403, 0.1769910806},
                              {0.2458872901, -0.8677093801, -0.3999513661, -0.1632751572},
                              {0.8823911532, -0.0220689119, 0.0012113618, 0.4699971793}};
  Options o;
  o.step = Options::Step::FirstOrder;
  for (const bool use_mag : {true, false}) {
    const auto q = broad::run_mahony<G>(rec, use_mag, o);
    for (int k = 0; k < 4; ++k) {
      const double* want = use_mag ? spot9[k] : spot6[k];
      const Quaterniond& got = q[static_cast<std::size_t>(rows[k])];
      const double sign = got.w() * want[0] >= 0 ? 1 : -1;  // q and -q are the same attitude
      const double have[4] = {got.w(), got.x(), got.y(), got.z()};
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(sign * have[c], want[c], use_mag ? tol_9d : tol_6d)
            << (use_mag ? "9D" : "6D") << " row " << rows[k];
    }
  }
}

TEST(Broad, SpotValuesTrial01) {
  LIEKIT_BROAD_OR_SKIP(rec, kTrial01);
  expect_spot_values<liekit::S3d>(*rec, 2e-10, 2e-10);
  expect_spot_values<liekit::SO3d>(*rec, 2e-10, 2e-10);
  expect_spot_values<liekit::S3f>(*rec, 5e-5, 1e-4);
}

struct Published {
  const char* stem;
  double total, heading, inclination, inclination_6d;
};

// The README's published BROAD numbers (9D) and the authors' code in 6D; within 1 % each.
class BroadPublished : public ::testing::TestWithParam<Published> {};

TEST_P(BroadPublished, RmseWithinOnePercent) {
  const Published& p = GetParam();
  LIEKIT_BROAD_OR_SKIP(rec, p.stem);
  Options o;
  o.step = Options::Step::FirstOrder;
  const broad::AttitudeRmse nine = broad::rmse(*rec, broad::run_mahony<liekit::S3d>(*rec, true, o));
  const broad::AttitudeRmse six = broad::rmse(*rec, broad::run_mahony<liekit::S3d>(*rec, false, o));
  EXPECT_NEAR(nine.total_deg, p.total, 0.01 * p.total);
  EXPECT_NEAR(nine.heading_deg, p.heading, 0.01 * p.heading);
  EXPECT_NEAR(nine.inclination_deg, p.inclination, 0.01 * p.inclination);
  EXPECT_NEAR(six.inclination_deg, p.inclination_6d, 0.01 * p.inclination_6d);
}

INSTANTIATE_TEST_SUITE_P(
    Trials, BroadPublished,
    ::testing::Values(
        Published{"01_undisturbed_slow_rotation_A", 3.4222, 3.2204, 1.1582, 0.5961},
        Published{"06_undisturbed_fast_rotation_A", 4.2889, 3.8437, 1.9031, 1.2951},
        Published{"15_undisturbed_fast_translation_A", 9.1997, 6.9463, 6.0363, 6.9894},
        Published{"28_disturbed_stationary_magnet_A", 6.3297, 4.4968, 4.4558, 5.1367}),
    [](const auto& info) { return std::string(info.param.stem).substr(0, 2); });

// SO3 and S3 on a real trial, both steps: 1e-9 rad over 57000 samples (see the synthetic test).
TEST(Broad, SO3AndS3AgreeOnTrial01) {
  LIEKIT_BROAD_OR_SKIP(rec, kTrial01);
  for (const auto step : {Options::Step::Exact, Options::Step::FirstOrder}) {
    Options o;
    o.step = step;
    const auto a = broad::run_mahony<liekit::SO3d>(*rec, true, o);
    const auto b = broad::run_mahony<liekit::S3d>(*rec, true, o);
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, a[i].angularDistance(b[i]));
    EXPECT_LT(worst, 1e-9) << "step " << int(step);
  }
}

}  // namespace test_attitude

// The Mahony complementary attitude filter (reference notes 16.2; R. Mahony, T. Hamel,
// J.-M. Pflimlin, "Nonlinear complementary filters on the special orthogonal group", IEEE TAC
// 53(5), 2008), written once for any rotation group: liekit::SO3 (3x3 matrix) and liekit::S3
// (unit quaternion), the notes' TODO 16.3.
//
// State: x, the attitude sensor -> earth frame E (z up; x = magnetic north in 9D, so E is
// North-West-Up), and the integral I = -(gyro bias estimate).  Per sample, with a = acc/|acc|,
// m = mag/|mag|:
//   v = x^-1 e_z                             predicted gravity direction, sensor frame
//   h = x m,  b = (sqrt(h_x^2 + h_y^2), 0, h_z),  w = x^-1 b      9D: predicted field
//   e = a x v + m x w                        (6D: e = a x v)   TAC's omega_mes with k_i = 1
//   I += Ki e dt
//   passive: omega = gyr + I + Kp e          Rdot = R (Omega_y - b + k_P omega_mes)^  (TAC 32)
//   direct:  omega = Rt (gyr + I) + Kp e,  I += Ki Rt^T e dt instead, with Rt = x^-1 x_y the
//            rotation taking the measured directions onto the predicted ones (TRIAD on (a, m) in
//            9D, the shortest rotation a -> v in 6D): the TAC direct filter (R_y Omega_y fed
//            forward instead of R Omega_y, notes' remark) written in the body frame.
//   x <- x exp(omega dt)                     Step::Exact, the group's exp
//   x <- x cay(omega dt)                     Step::FirstOrder: cay(p) = (p/2, 1)/|(p/2, 1)|,
//            the Cayley map (I - P/2)^-1 (I + P/2), P = hat(p), and the C code's
//            q <- normalize(q + dt/2 q (x) (0, omega)), since q + q (x) (0, p/2) = q (x) (p/2, 1);
//            a rotation by 2 atan(|p|/2) instead of |p| about the same axis (relative error
//            |p|^2/12).  It reproduces the published BROAD numbers; Exact is the default.
//
// Gains: Kp and Ki are those of Madgwick's C code MahonyAHRS.c as BROAD uses it (Kp = 0.74,
// Ki = 0.0012): the code stores twoKp = 2 Kp and multiplies it by the half error e/2, so Kp
// above multiplies the full e.  Against the TAC explicit filter with the error written as
// e = sum_i k_i v_i x v^_i and unit weights k_i, Kp = k_P and Ki = k_I [rad/s].
//
// Robustness (the hot path never throws or allocates): a zero or non-finite accelerometer
// (magnetometer) vector skips the gravity (field) term of e for that sample; a non-finite gyro
// or dt skips the sample.  NaN never enters the state.  Degenerate direct-form
// reconstructions (a opposite to v, m parallel to a) fall back to Rt = I for that sample.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "../s3.hpp"
#include "../so3.hpp"

namespace liekit::estimation {

// The rotation groups the filter runs on.
template <class G>
concept RotationGroup =
    SameGroup<G, SO3<typename G::Scalar>> || SameGroup<G, S3<typename G::Scalar>>;

struct MahonyOptions {
  enum class Form { Passive, Direct };
  enum class Step { Exact, FirstOrder };
  double kp = 0.74;    // proportional gain on e [rad/s]; BROAD's common value
  double ki = 0.0012;  // integral gain on e [rad/s^2]
  Form form = Form::Passive;
  Step step = Step::Exact;
};

template <RotationGroup G>
class Mahony {
 public:
  using Scalar = typename G::Scalar;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  using Options = MahonyOptions;

  explicit Mahony(const Options& options = {}, const G& attitude = G::Identity())
      : kp_(Scalar(options.kp)),
        ki_(Scalar(options.ki)),
        direct_(options.form == Options::Form::Direct),
        first_order_(options.step == Options::Step::FirstOrder),
        x_(attitude) {}

  void reset(const G& attitude, const Vec3& integral = Vec3::Zero()) {
    x_ = attitude;
    integral_ = integral;
  }

  // 6D: gyro [rad/s] and accelerometer (any unit), sensor frame.
  void update(const Vec3& gyr, const Vec3& acc, Scalar dt) { step(gyr, acc, nullptr, dt); }
  // 9D: plus magnetometer (any unit).
  void update(const Vec3& gyr, const Vec3& acc, const Vec3& mag, Scalar dt) {
    step(gyr, acc, &mag, dt);
  }

  const G& attitude() const { return x_; }  // sensor -> earth (NWU in 9D)
  const Vec3& integral() const { return integral_; }
  Vec3 gyro_bias() const { return -integral_; }

 private:
  // The unit direction of u, or false for a zero / non-finite vector.
  static bool direction(const Vec3& u, Vec3& out) {
    const Scalar n2 = u.squaredNorm();
    if (!(n2 > Scalar(0) && n2 < std::numeric_limits<Scalar>::infinity())) return false;
    out = u * (Scalar(1) / std::sqrt(n2));
    return true;
  }

  // Rt with Rt p = q for unit p, q: I + [k]x + [k]x^2 / (1 + c), k = p x q, c = p . q.
  static Mat3 shortest_rotation(const Vec3& p, const Vec3& q) {
    const Scalar c = p.dot(q);
    if (!(c > Scalar(-0.99))) return Mat3::Identity();
    const Mat3 K = liekit::detail::skew(p.cross(q));
    return Mat3::Identity() + K + K * K / (Scalar(1) + c);
  }

  // Rt with Rt a = v and Rt (a x m) parallel to v x w (TRIAD, a and v exactly matched).
  static Mat3 triad(const Vec3& a, const Vec3& m, const Vec3& v, const Vec3& w) {
    Vec3 r, s;
    if (!direction(a.cross(m), r) || !direction(v.cross(w), s)) return Mat3::Identity();
    Mat3 body, predicted;
    body << a, r, a.cross(r);
    predicted << v, s, v.cross(s);
    return predicted * body.transpose();
  }

  // x cay(p), up to the scale advance() removes.  On S3 that is the C code's sum
  // q + q (x) (0, p/2) = q + (d q / d delta) p, the first-order ambient update through the
  // plus Jacobian.  On SO3 it is the Cayley rotation (I - P/2)^-1 (I + P/2), P = hat(p).
  void cayley_step(const Vec3& p) {
    if constexpr (SameGroup<G, S3<Scalar>>) {
      x_.coeffs() += x_.ambient_plus_jacobian() * p;
    } else {
      Eigen::Matrix<Scalar, 4, 1> c;
      c << p / Scalar(2), Scalar(1);
      x_ *= G::from_s3(S3<Scalar>::from_coeffs_unchecked(c / c.norm()));
    }
  }

  // x <- x exp(p) (or x cay(p)), kept on the group against rounding.  Exact steps and the SO3
  // Cayley rotation are on the group to rounding, so the correction is one Newton step, and
  // it is taken on x before the step: it depends on the old x only and runs beside the error
  // computation instead of after the step, on the filter's critical path.
  //  * S3: 1/|q| by (3 - |q|^2) / 2, no sqrt or division; | |q|^2 - 1 | stays at a few eps.
  //  * SO3: towards the polar factor, R (3 I - R^T R) / 2 (the SVD projection costs ten times
  //    more).
  //  * S3, first order: the ambient sum leaves |q| off by |p|^2 / 8; the exact norm after it.
  void advance(const Vec3& p) {
    if constexpr (SameGroup<G, S3<Scalar>>) {
      if (first_order_) {
        cayley_step(p);
        x_.coeffs() *= Scalar(1) / x_.coeffs().norm();
        return;
      }
      x_.coeffs() *= Scalar(0.5) * (Scalar(3) - x_.coeffs().squaredNorm());
    } else {
      Eigen::Map<Mat3> R(x_.coeffs().data());
      const Mat3 RtR = R.transpose() * R;
      R = R * (Scalar(1.5) * Mat3::Identity() - Scalar(0.5) * RtR);
    }
    if (first_order_) {
      cayley_step(p);
    } else {
      x_ += p;
    }
  }

  void step(const Vec3& gyr, const Vec3& acc, const Vec3* mag, Scalar dt) {
    if (!gyr.allFinite() || !(dt >= Scalar(0) && dt < std::numeric_limits<Scalar>::infinity()))
      return;
    // One 3x3 matrix for all three rotations (a view of the state on SO3).
    const Mat3 R = x_.rotation_matrix();
    Vec3 a, m, e = Vec3::Zero();
    Vec3 v = Vec3::Zero(), w = Vec3::Zero();
    const bool use_acc = direction(acc, a);
    const bool use_mag = mag != nullptr && direction(*mag, m);
    if (use_acc) {
      v = R.row(2).transpose();  // R^T e_z
      e += a.cross(v);
    }
    if (use_mag) {
      const Vec3 h = R * m;
      w = R.transpose() * Vec3(std::sqrt(h.x() * h.x() + h.y() * h.y()), Scalar(0), h.z());
      e += m.cross(w);
    }
    Vec3 omega;
    if (!direct_) {
      if (ki_ > Scalar(0)) integral_ += ki_ * dt * e;
      omega = gyr + integral_ + kp_ * e;
    } else {
      Mat3 Rt = Mat3::Identity();
      if (use_acc) Rt = use_mag ? triad(a, m, v, w) : shortest_rotation(a, v);
      if (ki_ > Scalar(0)) integral_ += ki_ * dt * (Rt.transpose() * e);
      omega = Rt * (gyr + integral_) + kp_ * e;
    }
    advance(omega * dt);
  }

  Scalar kp_, ki_;
  bool direct_, first_order_;
  G x_;
  Vec3 integral_ = Vec3::Zero();
};

// The rotation NWU -> ENU, a yaw of +90 degrees: q_enu = enu_from_nwu() q_nwu takes the 9D
// filter's North-West-Up attitude to East-North-Up (the frame of imu.hpp's simulation and of
// BROAD's truth).
inline Eigen::Quaterniond enu_from_nwu() {
  return Eigen::Quaterniond(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
}

}  // namespace liekit::estimation

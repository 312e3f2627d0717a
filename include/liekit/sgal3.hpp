// SGal(3): the Galilean group, rotations, boosts (velocities), translations and time shifts;
// the symmetry of inertial navigation with time (Kelly, "All about the Galilean group SGal(3)",
// arXiv 2312.07555, 2023; Delama, Fornasier, Mahony and Weiss, "Equivariant IMU preintegration
// with biases: a Galilean group approach", arXiv 2411.05548, 2024).
//
//   storage   (p, v, t, qx, qy, qz, qw): position, velocity, time, then the unit quaternion
//             (as SE3 and SE_2(3), whose (p, v, q) it extends: the quaternion ends the
//             coefficients, so q and -q, canonicalize (qw >= 0) and isApprox share
//             detail/rotation.hpp's helpers).  log takes the shortest rotation.
//   tangent   [rho, nu, w, tau] (3, 3, 3, 1): position, velocity, rotation vector, time
//   hat       [W nu rho; 0 0 tau; 0 0 0]  (5 x 5),  W = hat(w)
//   matrix    [R v p; 0 1 t; 0 0 1]
//   act       the events (x, s) of space-time, as the matrix on (x, s, 1):
//             (x, s) -> (R x + s v + p, s + t)       (PointDim 4)
// With the coefficients of detail/rotation.hpp (Jl = dl_exp_SO3(w), Jr = dr_exp_SO3(w)) and
// N(w) = sum_k W^k/(k+2)! = I/2 + c W + cosc4 W^2 (detail/galilean.hpp):
//   compose   (p, v, t, R) (p', v', t', R') = (p + R p' + t' v, v + R v', t + t', R R')
//   inverse   (-R^T (p - t v), -R^T v, -t, R^T)
//   exp       (Jl rho + tau N(w) nu, Jl nu, tau, exp(w))          (from the powers of hat)
//   log       w = log R, tau = t, nu = Jl^-1 v, rho = Jl^-1 (p - t N(w) nu)
//   Ad        [R  -t R  hat(p - t v) R  v;  0 R hat(v) R 0;  0 0 R 0;  0 0 0 1]
//   ad        [W  -tau I  hat(rho)  nu;  0 W hat(nu) 0;  0 0 W 0;  0 0 0 0]
//   dr_exp    [Jr  tau R^T N(w)  Q(-rho, -w) + tau R^T D(nu, w)  -N(-w) nu;
//              0   Jr            Q(-nu, -w)                      0;
//              0   0             Jr                              0;
//              0   0             0                               1]
//             from exp(a)^-1 d exp(a) block by block: (R^T dR, R^T dv, R^T (dp - v dt), dt);
//             Q is SE3's (Barfoot (7.86)), D(nu, w) = d(N(w) nu)/dw (detail/galilean.hpp);
//             checked against the series sum_k (-ad a)^k/(k+1)! in long double
//             (tests/test_sgal3.cpp)
//   dr_expinv the inverse of that block-triangular matrix, with A = Jr^-1:
//             [A  -A B A  A B A F A - A C A  -A E;  0 A -A F A 0;  0 0 A 0;  0 0 0 1]
//             for dr_exp = [Jr B C E; 0 Jr F 0; 0 0 Jr 0; 0 0 0 1].
#pragma once

#include <Eigen/Geometry>
#include <numbers>
#include <random>
#include <string_view>

#include "detail/checks.hpp"
#include "detail/galilean.hpp"
#include "detail/rotation.hpp"
#include "lie_group_base.hpp"
#include "s3.hpp"
#include "se3.hpp"
#include "sek3.hpp"
#include "so3.hpp"

namespace liekit {

template <class Derived>
class SGal3Interface;

template <class Scalar_>
struct SGal3Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 10, RepSize = 11, Dim = 5, PointDim = 4;
  template <class T>
  using Rebind = SGal3Kernel<T>;
  template <class Derived>
  using Interface = SGal3Interface<Derived>;
  static constexpr std::string_view name = "SGal3";
  static constexpr TangentBlock rotation{6, 3};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, RepSize, 1>;
  using Tangent = Eigen::Matrix<S, Dof, 1>;
  using Jacobian = Eigen::Matrix<S, Dof, Dof>;
  using MatrixType = Eigen::Matrix<S, Dim, Dim>;
  using Point = Eigen::Matrix<S, PointDim, 1>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Quat = Eigen::Quaternion<S>;
  using Rotation = S3Kernel<S>;
  using Coeffs3 = detail::RotationCoeffs<S>;
  // Where each part starts, in the coefficients (kP, kV, kT, kQ) and in the tangent (the
  // rotation at 6, tau at 9).
  static constexpr int kP = 0, kV = 3, kT = 6, kQ = 7;
  static constexpr int kRho = 0, kNu = 3, kW = 6, kTau = 9;

  template <class X>
  static Eigen::Map<const Quat> quat(const X& x) {
    return Eigen::Map<const Quat>(x.data() + kQ);
  }
  // Element by element, as SE3's pack (GCC 12's -Warray-bounds on packet copies).
  static Coeffs pack(const Vec3& p, const Vec3& v, const S& t, const Vec4& q) {
    Coeffs c;
    for (int j = 0; j < 3; ++j) {
      c(kP + j) = p(j);
      c(kV + j) = v(j);
    }
    c(kT) = t;
    for (int j = 0; j < 4; ++j) c(kQ + j) = q(j);
    return c;
  }

  static Coeffs identity() {
    Coeffs c = Coeffs::Zero();
    c(RepSize - 1) = S(1);
    return c;
  }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    const Mat3 R = quat(x).toRotationMatrix();
    const Vec3 vx = x.template segment<3>(kV);
    return pack(x.template segment<3>(kP) + R * y.template segment<3>(kP) + y(kT) * vx,
                vx + R * y.template segment<3>(kV), x(kT) + y(kT), (quat(x) * quat(y)).coeffs());
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    const Quat qi = quat(x).conjugate();
    const Mat3 Rt = qi.toRotationMatrix();
    const Vec3 v = x.template segment<3>(kV);
    return pack(-(Rt * (x.template segment<3>(kP) - x(kT) * v)), -(Rt * v), -x(kT), qi.coeffs());
  }

  // exp: the powers of hat(a) have the blocks W^k, W^(k-1) nu and W^(k-1) rho + W^(k-2) nu tau.
  static Coeffs exp(const Tangent& a, Jacobian* J) {
    const Vec3 w = a.template segment<3>(kW);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    if (J) *J = dr_exp(a, k);
    const Mat3 Jl = detail::rotation_series(w, S(1), k.b, k.c);
    const Vec3 nu = a.template segment<3>(kNu);
    const S tau = a(kTau);
    return pack(Jl * a.template segment<3>(kRho) + tau * (detail::galilean_n(w, k) * nu), Jl * nu,
                tau, detail::quaternion_exp(w, k));
  }
  template <class X>
  static Tangent log(const X& x, Jacobian* J) {
    const Vec4 q = x(RepSize - 1) < S(0) ? Vec4(-x.template tail<4>()) : Vec4(x.template tail<4>());
    const Vec3 w = Rotation::log(q, nullptr);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    const Mat3 Jl_inv = detail::rotation_series(w, S(1), S(-0.5), k.cotc());
    const S tau = x(kT);
    const Vec3 nu = Jl_inv * x.template segment<3>(kV);
    Tangent a;
    a.template segment<3>(kRho) =
        Jl_inv * (x.template segment<3>(kP) - tau * (detail::galilean_n(w, k) * nu));
    a.template segment<3>(kNu) = nu;
    a.template segment<3>(kW) = w;
    a(kTau) = tau;
    if (J) *J = dr_expinv(a, k);
    return a;
  }

  // Every Jacobian below is block upper triangular in (rho, nu, w, tau) with the same 3 x 3
  // block D on the diagonal, 1 or 0 in the corner and four other blocks.
  static Jacobian triangular(const Mat3& D, const Mat3& B, const Mat3& C, const Mat3& F,
                             const Vec3& E, const S& corner) {
    Jacobian M = Jacobian::Zero();
    M.template block<3, 3>(0, 0) = D;
    M.template block<3, 3>(0, 3) = B;
    M.template block<3, 3>(0, 6) = C;
    M.template block<3, 1>(0, 9) = E;
    M.template block<3, 3>(3, 3) = D;
    M.template block<3, 3>(3, 6) = F;
    M.template block<3, 3>(6, 6) = D;
    M(9, 9) = corner;
    return M;
  }
  template <class X>
  static Jacobian Ad(const X& x) {
    const Mat3 R = quat(x).toRotationMatrix();
    const Vec3 p = x.template segment<3>(kP), v = x.template segment<3>(kV);
    const S t = x(kT);
    return triangular(R, Mat3(-t * R), detail::skew_times(Vec3(p - t * v), R),
                      detail::skew_times(v, R), v, S(1));
  }
  static Jacobian ad(const Tangent& a) {
    return triangular(detail::skew(a.template segment<3>(kW)), Mat3(-a(kTau) * Mat3::Identity()),
                      detail::skew(a.template segment<3>(kRho)),
                      detail::skew(a.template segment<3>(kNu)), a.template segment<3>(kNu), S(0));
  }
  static MatrixType hat(const Tangent& a) {
    MatrixType A = MatrixType::Zero();
    A.template topLeftCorner<3, 3>() = detail::skew(a.template segment<3>(kW));
    A.template block<3, 1>(0, 3) = a.template segment<3>(kNu);
    A.template block<3, 1>(0, 4) = a.template segment<3>(kRho);
    A(3, 4) = a(kTau);
    return A;
  }
  static Tangent vee(const MatrixType& A) {
    Tangent a;
    a.template segment<3>(kRho) = A.template block<3, 1>(0, 4);
    a.template segment<3>(kNu) = A.template block<3, 1>(0, 3);
    a.template segment<3>(kW) = Vec3(A(2, 1), A(0, 2), A(1, 0));
    a(kTau) = A(3, 4);
    return a;
  }
  template <class X>
  static MatrixType matrix(const X& x) {
    MatrixType M = MatrixType::Identity();
    M.template topLeftCorner<3, 3>() = quat(x).toRotationMatrix();
    M.template block<3, 1>(0, 3) = x.template segment<3>(kV);
    M.template block<3, 1>(0, 4) = x.template segment<3>(kP);
    M(3, 4) = x(kT);
    return M;
  }

  // The event e = (y, s) -> (R y + s v + p, s + t);  d/dx = [R  s R  -R hat(y)  v; 0 0 0 1]
  // (x exp(d) e moves y by rho + s nu + w x y and s by tau), d/de = [R v; 0 1].
  template <class X>
  static Point act(const X& x, const Point& e, Eigen::Matrix<S, 4, Dof>* J_x,
                   Eigen::Matrix<S, 4, 4>* J_e) {
    const Mat3 R = quat(x).toRotationMatrix();
    const Vec3 y = e.template head<3>(), v = x.template segment<3>(kV);
    const S s = e(3);
    if (J_x) {
      J_x->setZero();
      J_x->template block<3, 3>(0, kRho) = R;
      J_x->template block<3, 3>(0, kNu) = s * R;
      J_x->template block<3, 3>(0, kW) = -R * detail::skew(y);
      J_x->template block<3, 1>(0, kTau) = v;
      (*J_x)(3, kTau) = S(1);
    }
    if (J_e) {
      J_e->setZero();
      J_e->template topLeftCorner<3, 3>() = R;
      J_e->template block<3, 1>(0, 3) = v;
      (*J_e)(3, 3) = S(1);
    }
    Point out;
    out.template head<3>() = R * y + s * v + x.template segment<3>(kP);
    out(3) = s + x(kT);
    return out;
  }

  // Ambient Jacobians.  x exp(d) = (p + R rho + tau v, v + R nu, t + tau, q exp(w)) to first
  // order, and log(x^-1 y) = (R^T (dp - v dt), R^T dv, S3's, dt) for y = x + d.
  template <class X>
  static Eigen::Matrix<S, RepSize, Dof> plus_jacobian(const X& x) {
    Eigen::Matrix<S, RepSize, Dof> J = Eigen::Matrix<S, RepSize, Dof>::Zero();
    const Mat3 R = quat(x).toRotationMatrix();
    J.template block<3, 3>(kP, kRho) = R;
    J.template block<3, 1>(kP, kTau) = x.template segment<3>(kV);
    J.template block<3, 3>(kV, kNu) = R;
    J(kT, kTau) = S(1);
    J.template block<4, 3>(kQ, kW) = Rotation::plus_jacobian(x.template tail<4>());
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, Dof, RepSize> minus_jacobian(const X& x) {
    Eigen::Matrix<S, Dof, RepSize> J = Eigen::Matrix<S, Dof, RepSize>::Zero();
    const Mat3 Rt = quat(x).toRotationMatrix().transpose();
    J.template block<3, 3>(kRho, kP) = Rt;
    J.template block<3, 1>(kRho, kT) = -(Rt * x.template segment<3>(kV));
    J.template block<3, 3>(kNu, kV) = Rt;
    J.template block<3, 4>(kW, kQ) = Rotation::minus_jacobian(x.template tail<4>());
    J(kTau, kT) = S(1);
    return J;
  }

  // dr_exp: exp(a)^-1 d exp(a) = (R^T (dp - v dt), R^T dv, Jr dw, dt) differentiated through
  // exp's blocks (see the sheet above); R^T D(nu, w) is the one product of two matrices.
  static Jacobian dr_exp(const Tangent& a, const Coeffs3& k) {
    const Vec3 rho = a.template segment<3>(kRho), nu = a.template segment<3>(kNu),
               w = a.template segment<3>(kW);
    const S tau = a(kTau);
    const Mat3 Rt = detail::rotation_series(w, S(1), S(-k.a), k.b);  // exp(-W)
    const Mat3 C =
        detail::rotation_q<S>(Vec3(-rho), Vec3(-w), k) + tau * (Rt * detail::galilean_dn(nu, w, k));
    return triangular(detail::rotation_dr_exp(w, k), Mat3(tau * detail::galilean_rt_n(w, k)), C,
                      detail::rotation_q<S>(Vec3(-nu), Vec3(-w), k),
                      Vec3(-(detail::galilean_n(Vec3(-w), k) * nu)), S(1));
  }
  static Jacobian dr_expinv(const Tangent& a, const Coeffs3& k) {
    const Jacobian J = dr_exp(a, k);
    const Mat3 A = detail::rotation_dr_expinv(Vec3(a.template segment<3>(kW)), k);
    const Mat3 B = J.template block<3, 3>(0, 3), C = J.template block<3, 3>(0, 6),
               F = J.template block<3, 3>(3, 6);
    const Mat3 AB = A * B, FA = F * A;
    const Mat3 X23 = -(A * FA);
    return triangular(A, Mat3(-(AB * A)), Mat3(-(AB * X23) - A * C * A), X23,
                      Vec3(-(A * J.template block<3, 1>(0, 9))), S(1));
  }
  static Jacobian dr_exp(const Tangent& a) {
    return dr_exp(a, Coeffs3::from_theta2(a.template segment<3>(kW).squaredNorm()));
  }
  static Jacobian dr_expinv(const Tangent& a) {
    return dr_expinv(a, Coeffs3::from_theta2(a.template segment<3>(kW).squaredNorm()));
  }

  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Coeffs c;
    for (int j = 0; j < kQ; ++j) c(j) = S(u(urbg));
    c.template tail<4>() = Rotation::random(urbg);
    return c;
  }
  static void normalize(Coeffs& x) { x.template tail<4>() /= x.template tail<4>().norm(); }
  // q and -q store the same element (detail/rotation.hpp).
  static void canonicalize(Coeffs& x) { detail::canonicalize_quaternion_tail(x); }
  template <class X, class Y, class Real>
  static bool is_approx(const X& x, const Y& y, const Real& tol) {
    return detail::is_approx_either_quaternion_sign(x, y, tol);
  }
};

template <class Derived>
class SGal3Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;
  using K = typename Base::Kernel;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix5 = Eigen::Matrix<Scalar, 5, 5>;
  using Quaternion = Eigen::Quaternion<Scalar>;

  // Views of the coefficients (p, v, t, q): writable through an owning element or a mutable Map.
  auto position() { return this->coeffs().template segment<3>(K::kP); }
  auto position() const { return this->coeffs().template segment<3>(K::kP); }
  auto velocity() { return this->coeffs().template segment<3>(K::kV); }
  auto velocity() const { return this->coeffs().template segment<3>(K::kV); }
  decltype(auto) time() { return this->coeffs()(K::kT); }
  Scalar time() const { return this->coeffs()(K::kT); }
  Quaternion quaternion() const { return Quaternion(this->coeffs().template tail<4>()); }
  S3<Scalar> s3() const {
    return S3<Scalar>::from_coeffs_unchecked(this->coeffs().template tail<4>());
  }
  SO3<Scalar> so3() const { return SO3<Scalar>::from_s3(s3()); }
  Matrix3 rotation_matrix() const { return quaternion().toRotationMatrix(); }
  // (R, p) as SE3 and (R, p, v) as SE_2(3): the time dropped.
  SE3<Scalar> pose() const { return SE3<Scalar>::from_parts(s3(), Vector3(position())); }
  SE23<Scalar> extended_pose() const {
    return SE23<Scalar>::from_parts(s3(), {Vector3(position()), Vector3(velocity())});
  }

  // From a rotation (S3 or SO3), a position, a velocity and a time (unchecked, as SE3's).
  template <class R>
  requires SameGroup<R, S3<Scalar>> || SameGroup<R, SO3<Scalar>>
  static Group from_parts(const LieGroupBase<R>& rotation, const Vector3& p, const Vector3& v,
                          const Scalar& t) {
    if constexpr (SameGroup<R, S3<Scalar>>) {
      return Group::from_coeffs_unchecked(K::pack(p, v, t, rotation.coeffs()));
    } else {
      return Group::from_coeffs_unchecked(K::pack(p, v, t, SO3<Scalar>(rotation).to_s3().coeffs()));
    }
  }
  // From an extended pose (R, p, v) and a time; throws std::invalid_argument on a non-finite t.
  static Group from_extended_pose(const SE23<Scalar>& x, const Scalar& t) {
    detail::require(Eigen::Matrix<Scalar, 1, 1>(t).allFinite(), "SGal3::from_extended_pose",
                    "the time is not finite");
    return from_parts(x.s3(), Vector3(x.position()), Vector3(x.velocity()), t);
  }
  // Checked factory from the 5 x 5 matrix [R v p; 0 1 t; 0 0 1] (rotation block a rotation,
  // last rows of that shape); throws std::invalid_argument otherwise.
  static Group from_matrix(const Matrix5& M, Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "SGal3::from_matrix", "the matrix is not finite");
    Eigen::Matrix<Scalar, 2, 5> bottom = Eigen::Matrix<Scalar, 2, 5>::Zero();
    bottom(0, 3) = bottom(1, 4) = Scalar(1);
    bottom(0, 4) = M(3, 4);  // the time
    detail::require((M.template bottomRows<2>() - bottom).cwiseAbs().maxCoeff() <= Scalar(tol),
                    "SGal3::from_matrix", "the last rows are not [0 1 t; 0 0 1]");
    return from_parts(SO3<Scalar>::from_matrix(M.template topLeftCorner<3, 3>(), tol),
                      Vector3(M.template block<3, 1>(0, 4)), Vector3(M.template block<3, 1>(0, 3)),
                      M(3, 4));
  }
  // Projecting twin: nearest rotation block, vectors and time kept, the rest of the last rows
  // ignored.
  static Group project(const Matrix5& M) {
    return from_parts(SO3<Scalar>::project(M.template topLeftCorner<3, 3>()),
                      Vector3(M.template block<3, 1>(0, 4)), Vector3(M.template block<3, 1>(0, 3)),
                      M(3, 4));
  }
};

template <class Scalar>
using SGal3 = LieGroup<SGal3Kernel<Scalar>>;
using SGal3d = SGal3<double>;
using SGal3f = SGal3<float>;

}  // namespace liekit

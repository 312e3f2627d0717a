// RxSO3: rotations times positive scales, the matrices s R (Strasdat, "Local accuracy and global
// consistency for efficient visual SLAM", PhD thesis, 2012, appendix A.5).  The group is the direct
// product SO3 x R_{>0}: the scale commutes with every rotation.
//
//   storage   (qx, qy, qz, qw, sigma): the unit quaternion q of R, then sigma = log s.
//             Sophus stores the non-unit quaternion with |q|^2 = s instead (4 scalars, no
//             constraint); the log then reads sigma = log |q|^2, which keeps only eps absolute
//             (a relative error eps / |sigma| as sigma -> 0: 1e-4 at |sigma| = 1e-12), and a
//             product's scale drifts by rounding with every composition.  Stored, sigma is
//             exact in log and composes by one rounded addition, any scale in e^[-700, 700] is
//             representable, and the Ceres manifold is S3's block beside a line (block diagonal).
//             q and -q are the same element: log takes the shortest, isApprox takes both.
//   tangent   [w, sigma] (rotation vector, log of the scale);  hat(w, sigma) = hat(w) + sigma I
//   matrix    s R  (3x3)
//   compose   (q, sigma) (q', sigma') = (q q', sigma + sigma'),  inverse (q^-1, -sigma)
//   exp       (exp_S3(w), sigma),     log (log_S3(q), sigma)
//   Ad        [R 0; 0 1],  ad(w, sigma) = [hat(w) 0; 0 0]
//   act       p -> s R p,  d/dx = [-s R hat(p)  s R p],  d/dp = s R
//   dr_exp    [Jr 0; 0 1],  dr_expinv [Jr^-1 0; 0 1],  Jr = dr_exp_SO3(w)            (11.18a)
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <numbers>
#include <string_view>

#include "detail/checks.hpp"
#include "detail/rotation.hpp"
#include "lie_group_base.hpp"
#include "s3.hpp"
#include "so3.hpp"

namespace liekit {

template <class Derived>
class RxSO3Interface;

namespace detail {
// Groups that store a unit quaternion at `offset`, then the log scale (RxSO3 at 0, Sim3 at 3):
// q and -q store the same element; qw >= 0 is the canonical one.
template <int Offset, class Coeffs>
void canonicalize_quaternion_at(Coeffs& x) {
  if (x(Offset + 3) < typename Coeffs::Scalar(0)) {
    x.template segment<4>(Offset) = -x.template segment<4>(Offset);
  }
}
template <int Offset, class X, class Y, class Real>
bool is_approx_either_quaternion_sign_at(const X& x, const Y& y, const Real& tol) {
  using S = typename X::Scalar;
  typename Y::PlainObject flipped = y;
  flipped.template segment<4>(Offset) = -flipped.template segment<4>(Offset);
  return x.isApprox(y, S(tol)) || x.isApprox(flipped, S(tol));
}
}  // namespace detail

template <class Scalar_>
struct RxSO3Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 4, RepSize = 5, Dim = 3, PointDim = 3;
  template <class T>
  using Rebind = RxSO3Kernel<T>;
  template <class Derived>
  using Interface = RxSO3Interface<Derived>;
  static constexpr std::string_view name = "RxSO3";
  static constexpr TangentBlock rotation{0, 3};
  // where sigma, the second variable of the similarity coefficients, sits in the tangent
  static constexpr TangentBlock scale{3, 1};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, 5, 1>;
  using Tangent = Eigen::Matrix<S, 4, 1>;
  using Jacobian = Eigen::Matrix<S, 4, 4>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Quat = Eigen::Quaternion<S>;
  using Rotation = S3Kernel<S>;

  template <class X>
  static Eigen::Map<const Quat> quat(const X& x) {
    return Eigen::Map<const Quat>(x.data());
  }
  static Coeffs pack(const Vec4& q, const S& sigma) {
    Coeffs c;
    for (int i = 0; i < 4; ++i) c(i) = q(i);
    c(4) = sigma;
    return c;
  }
  // The shortest of q and -q (log and the minus Jacobian read it).
  template <class X>
  static Vec4 shortest(const X& x) {
    return x(3) < S(0) ? Vec4(-x.template head<4>()) : Vec4(x.template head<4>());
  }

  static Coeffs identity() { return pack(Rotation::identity(), S(0)); }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    return pack((quat(x) * quat(y)).coeffs(), x(4) + y(4));
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    return pack(Vec4(-x(0), -x(1), -x(2), x(3)), -x(4));
  }

  static Coeffs exp(const Tangent& a, Jacobian* J) {
    const Vec3 w = a.template head<3>();
    const auto k = detail::RotationCoeffs<S>::from_theta2(w.squaredNorm());
    if (J) *J = diagonal(detail::rotation_dr_exp(w, k));
    return pack(detail::quaternion_exp(w, k), a(3));
  }
  template <class X>
  static Tangent log(const X& x, Jacobian* J) {
    Mat3 Jw;
    Tangent a;
    a.template head<3>() = Rotation::log(shortest(x), J ? &Jw : nullptr);
    a(3) = x(4);
    if (J) *J = diagonal(Jw);
    return a;
  }

  // [M 0; 0 1], the shape of Ad, dr_exp and dr_expinv.
  static Jacobian diagonal(const Mat3& M) {
    Jacobian J = Jacobian::Zero();
    J.template topLeftCorner<3, 3>() = M;
    J(3, 3) = S(1);
    return J;
  }
  template <class X>
  static Jacobian Ad(const X& x) {
    return diagonal(quat(x).toRotationMatrix());
  }
  static Jacobian ad(const Tangent& a) {
    Jacobian J = Jacobian::Zero();
    J.template topLeftCorner<3, 3>() = detail::skew(a.template head<3>());
    return J;
  }
  static Mat3 hat(const Tangent& a) {
    Mat3 A = detail::skew(a.template head<3>());
    A.diagonal().array() += a(3);
    return A;
  }
  // The skew part gives w, a third of the trace sigma (written around A(0, 0), so that
  // vee(hat(a)) = a exactly).
  static Tangent vee(const Mat3& A) {
    return Tangent(S(0.5) * (A(2, 1) - A(1, 2)), S(0.5) * (A(0, 2) - A(2, 0)),
                   S(0.5) * (A(1, 0) - A(0, 1)), third_of_trace(A));
  }
  template <class M>
  static S third_of_trace(const M& A) {
    return A(0, 0) + ((A(1, 1) - A(0, 0)) + (A(2, 2) - A(0, 0))) / S(3);
  }
  template <class X>
  static Mat3 matrix(const X& x) {
    using std::exp;
    return exp(x(4)) * quat(x).toRotationMatrix();
  }

  template <class X>
  static Vec3 act(const X& x, const Vec3& p, Eigen::Matrix<S, 3, 4>* J_x, Mat3* J_p) {
    using std::exp;
    const Mat3 sR = exp(x(4)) * quat(x).toRotationMatrix();
    const Vec3 y = sR * p;
    if (J_x) *J_x << -sR * detail::skew(p), y;
    if (J_p) *J_p = sR;
    return y;
  }

  // Ambient Jacobians: S3's blocks for the quaternion, 1 for sigma.
  template <class X>
  static Eigen::Matrix<S, 5, 4> plus_jacobian(const X& x) {
    Eigen::Matrix<S, 5, 4> J = Eigen::Matrix<S, 5, 4>::Zero();
    J.template topLeftCorner<4, 3>() = Rotation::plus_jacobian(x.template head<4>());
    J(4, 3) = S(1);
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, 4, 5> minus_jacobian(const X& x) {
    Eigen::Matrix<S, 4, 5> J = Eigen::Matrix<S, 4, 5>::Zero();
    J.template topLeftCorner<3, 4>() = Rotation::minus_jacobian(x.template head<4>());
    J(3, 4) = S(1);
    return J;
  }

  static Jacobian dr_exp(const Tangent& a) {
    return diagonal(Rotation::dr_exp(Vec3(a.template head<3>())));
  }
  static Jacobian dr_expinv(const Tangent& a) {
    return diagonal(Rotation::dr_expinv(Vec3(a.template head<3>())));
  }

  // A uniform rotation, sigma uniform in [-1, 1].
  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vec4 q = Rotation::random(urbg);
    return pack(q, S(u(urbg)));
  }
  static void normalize(Coeffs& x) { x.template head<4>() /= x.template head<4>().norm(); }
  static void canonicalize(Coeffs& x) { detail::canonicalize_quaternion_at<0>(x); }
  template <class X, class Y, class Real>
  static bool is_approx(const X& x, const Y& y, const Real& tol) {
    return detail::is_approx_either_quaternion_sign_at<0>(x, y, tol);
  }
};

template <class Derived>
class RxSO3Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Quaternion = Eigen::Quaternion<Scalar>;

  Quaternion quaternion() const { return Quaternion(this->coeffs().template head<4>()); }
  S3<Scalar> s3() const {
    return S3<Scalar>::from_coeffs_unchecked(this->coeffs().template head<4>());
  }
  SO3<Scalar> so3() const { return SO3<Scalar>::from_s3(s3()); }
  SO3<Scalar> rotation() const { return so3(); }
  Matrix3 rotation_matrix() const { return quaternion().toRotationMatrix(); }
  // sigma, the log of the scale (a view: writable through an owning element or a Map)
  decltype(auto) log_scale() { return this->coeffs()(4); }
  Scalar log_scale() const { return this->coeffs()(4); }
  Scalar scale() const {
    using std::exp;
    return exp(this->coeffs()(4));
  }

  // From a rotation (S3 or SO3) and a scale s > 0 (finite; throws std::invalid_argument else).
  template <class R>
  requires SameGroup<R, S3<Scalar>> || SameGroup<R, SO3<Scalar>>
  static Group from_rotation_scale(const LieGroupBase<R>& rotation, const Scalar& scale) {
    using std::isfinite;
    using std::log;
    detail::require(scale > Scalar(0) && isfinite(scale), "RxSO3::from_rotation_scale",
                    "the scale must be positive and finite, not ", scale);
    return from_rotation_log_scale(rotation, log(scale));
  }
  // From a rotation and sigma = log s, unchecked (any finite sigma is a scale).
  template <class R>
  requires SameGroup<R, S3<Scalar>> || SameGroup<R, SO3<Scalar>>
  static Group from_rotation_log_scale(const LieGroupBase<R>& rotation, const Scalar& sigma) {
    if constexpr (SameGroup<R, S3<Scalar>>) {
      return Group::from_coeffs_unchecked(RxSO3Kernel<Scalar>::pack(rotation.coeffs(), sigma));
    } else {
      return Group::from_coeffs_unchecked(
          RxSO3Kernel<Scalar>::pack(SO3<Scalar>(rotation).to_s3().coeffs(), sigma));
    }
  }
  // Checked factory from s R: the scale is det(M)^(1/3) > 0 and M / s must be a rotation to
  // tol (SO3::from_matrix); throws std::invalid_argument otherwise.
  static Group from_matrix(const Matrix3& M, Real tol = detail::factory_tolerance<Real>()) {
    using std::cbrt;
    detail::require(M.allFinite(), "RxSO3::from_matrix", "the matrix is not finite");
    const Scalar det = M.determinant();
    detail::require(det > Scalar(0), "RxSO3::from_matrix",
                    "the determinant is not positive: ", det);
    const Scalar s = cbrt(det);
    return from_rotation_scale(SO3<Scalar>::from_matrix(M / s, tol), s);
  }
  // Projecting twin (never throws): the nearest s R in the Frobenius norm, R the nearest rotation
  // (SO3::project) and s = tr(R^T M) / 3.  Where that s is not positive (M = 0, or a reflection
  // far from every scaled rotation) no element is nearest; the scale is then the smallest
  // positive normal number.
  static Group project(const Matrix3& M) {
    using std::log;
    const SO3<Scalar> R = SO3<Scalar>::project(M);
    const Scalar s = (R.rotation_matrix().transpose() * M).trace() / Scalar(3);
    const Scalar tiny(std::numeric_limits<Real>::min());
    return from_rotation_log_scale(R, log(s > tiny ? s : tiny));
  }
};

template <class Scalar>
using RxSO3 = LieGroup<RxSO3Kernel<Scalar>>;
using RxSO3d = RxSO3<double>;
using RxSO3f = RxSO3<float>;

}  // namespace liekit

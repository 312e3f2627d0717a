// SE3: 3D rigid motions (reference notes chapter 13).
//
//   storage   (x, y, z, qx, qy, qz, qw): translation t, then the unit quaternion q (the g2o
//             order).  q and -q are the same rotation: log takes the shortest one and
//             isApprox treats both signs as equal.
//   tangent   [v, w] (translation, rotation);  hat(v, w) = [hat(w)  v; 0 0]
//   with W = hat(w) and the rotation coefficients of detail/rotation.hpp:
//   exp(v, w) = (V v, exp_S3(w)),  V = dl_exp_SO3(w) = I + b W + c W^2             (13.25a)
//   log(t, q) = (V^-1 t, log_SO3(q)),  V^-1 = I - W/2 + d W^2
//   Ad(t, R)  = [R  hat(t) R; 0 R],     ad(v, w) = [W  hat(v); 0 W]           (13.20, 13.3)
//   act       p -> R p + t,  d/dx = [R  -R hat(p)],  d/dp = R
//   dr_exp(v, w)    = [Jr  Q(-v, -w); 0 Jr],  Jr = dr_exp_SO3(w)          (13.21a, 13.15)
//   dr_expinv(v, w) = [Jr^-1  -Jr^-1 Q(-v, -w) Jr^-1; 0 Jr^-1]
//   Q(v, w) = V/2 + c (W V + V W + W V W) + c2 (W^2 V + V W^2 - 3 W V W)
//             + c3 (W V W^2 + W^2 V W),   with V = hat(v) here,
//   c = (theta - sin)/theta^3, c2 = (theta^2/2 + cos - 1)/theta^4,
//   c3 = (2 theta - 3 sin + theta cos)/(2 theta^5)   (Barfoot, State Estimation
//   for Robotics, 2017, (7.86)); each coefficient has its Taylor branch in numerics.hpp.
#pragma once

#include <Eigen/Geometry>
#include <numbers>

#include "detail/checks.hpp"
#include "detail/rotation.hpp"
#include "detail/upper_block.hpp"
#include "lie_group_base.hpp"
#include "s3.hpp"
#include "so3.hpp"

namespace liekit {

template <class Derived>
class SE3Interface;

template <class Scalar_>
struct SE3Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 6, RepSize = 7, Dim = 4, PointDim = 3;
  template <class T>
  using Rebind = SE3Kernel<T>;
  template <class Derived>
  using Interface = SE3Interface<Derived>;
  static constexpr std::string_view name = "SE3";
  static constexpr TangentBlock rotation{3, 3};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, 7, 1>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec6 = Eigen::Matrix<S, 6, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Mat6 = Eigen::Matrix<S, 6, 6>;
  using Quat = Eigen::Quaternion<S>;
  using Rotation = S3Kernel<S>;
  using Coeffs3 = detail::RotationCoeffs<S>;
  // Every Jacobian below has the form [X Y; 0 X]; chains of them multiply faster in that form.
  using JacobianAlgebra = detail::UpperBlock3<S>;

  template <class X>
  static Eigen::Map<const Quat> quat(const X& x) {
    return Eigen::Map<const Quat>(x.data() + 3);
  }
  // Element by element: GCC 12 warns (-Warray-bounds) on Eigen's packet copy of a float
  // Vector3 into a 7-vector.
  static Coeffs pack(const Vec3& t, const Eigen::Matrix<S, 4, 1>& q) {
    Coeffs c;
    for (int i = 0; i < 3; ++i) c(i) = t(i);
    for (int i = 0; i < 4; ++i) c(3 + i) = q(i);
    return c;
  }

  static Coeffs identity() { return pack(Vec3::Zero(), Rotation::identity()); }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    const auto q = quat(x);
    return pack(x.template head<3>() +
                    detail::quaternion_rotate(x.template tail<4>(), y.template head<3>()),
                (q * quat(y)).coeffs());
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    const Quat qi = quat(x).conjugate();
    return pack(-(qi * Vec3(x.template head<3>())), qi.coeffs());
  }

  LIEKIT_ALWAYS_INLINE static Coeffs exp(const Vec6& a, Mat6* J) {
    const Vec3 v = a.template head<3>(), w = a.template tail<3>();
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    if (J) *J = dr_exp(v, w, k);
    return pack(detail::rotation_series(w, S(1), k.b, k.c) * v, detail::quaternion_exp(w, k));
  }
  template <class X>
  LIEKIT_ALWAYS_INLINE static Vec6 log(const X& x, Mat6* J) {
    // the shortest rotation: q and -q are the same element of SE3
    const Eigen::Matrix<S, 4, 1> q = x(6) < S(0) ? Eigen::Matrix<S, 4, 1>(-x.template tail<4>())
                                                 : Eigen::Matrix<S, 4, 1>(x.template tail<4>());
    const Vec3 w = Rotation::log(q, nullptr);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    const Vec3 v = detail::rotation_series(w, S(1), S(-0.5), k.cotc()) * x.template head<3>();
    if (J) *J = dr_expinv(v, w, k);
    Vec6 a;
    a.template head<3>() = v;
    a.template tail<3>() = w;
    return a;
  }

  template <class X>
  static Mat6 Ad(const X& x) {
    const Mat3 R = quat(x).toRotationMatrix();
    return upper(R, detail::skew(x.template head<3>()) * R);
  }
  static Mat6 ad(const Vec6& a) {
    return upper(detail::skew(a.template tail<3>()), detail::skew(a.template head<3>()));
  }
  // [X Y; 0 X], the shape of Ad, ad, dr_exp and dr_expinv, assigned by blocks: Eigen's comma
  // initializer is not inlined in the spline's Jacobian loops.
  static Mat6 upper(const Mat3& X, const Mat3& Y) { return JacobianAlgebra{X, Y}.dense(); }
  static Mat4 hat(const Vec6& a) {
    Mat4 A = Mat4::Zero();
    A.template topLeftCorner<3, 3>() = detail::skew(a.template tail<3>());
    A.template topRightCorner<3, 1>() = a.template head<3>();
    return A;
  }
  static Vec6 vee(const Mat4& A) {
    Vec6 a;
    a << A.template topRightCorner<3, 1>(), A(2, 1), A(0, 2), A(1, 0);
    return a;
  }
  template <class X>
  static Mat4 matrix(const X& x) {
    Mat4 M = Mat4::Identity();
    M.template topLeftCorner<3, 3>() = quat(x).toRotationMatrix();
    M.template topRightCorner<3, 1>() = x.template head<3>();
    return M;
  }

  // The value alone is small enough for GCC to inline; the Jacobians build R once.
  template <class X>
  static Vec3 act(const X& x, const Vec3& p, Eigen::Matrix<S, 3, 6>* J_x, Mat3* J_p) {
    if (J_x || J_p) return act_with_jacobians(x, p, J_x, J_p);
    // quaternion_rotate's R(q) p = p + w t + u x t, t = 2 u x p, plus the translation, on
    // scalars: its Vec3 temporaries count as a stack frame that kept GCC 12 from inlining the
    // caller into a loop (--param large-stack-frame-growth), a call per point.
    const S ux = x(3), uy = x(4), uz = x(5), w = x(6);
    const S tx = S(2) * (uy * p(2) - uz * p(1)), ty = S(2) * (uz * p(0) - ux * p(2)),
            tz = S(2) * (ux * p(1) - uy * p(0));
    return Vec3(p(0) + w * tx + (uy * tz - uz * ty) + x(0),
                p(1) + w * ty + (uz * tx - ux * tz) + x(1),
                p(2) + w * tz + (ux * ty - uy * tx) + x(2));
  }
  template <class X>
  static Vec3 act_with_jacobians(const X& x, const Vec3& p, Eigen::Matrix<S, 3, 6>* J_x,
                                 Mat3* J_p) {
    const Mat3 R = quat(x).toRotationMatrix();
    if (J_x) *J_x << R, -R * detail::skew(p);
    if (J_p) *J_p = R;
    return R * p + x.template head<3>();
  }

  // Ambient Jacobians: block diagonal, R (resp. R^T) for the translation and S3's blocks for the
  // quaternion (V(w) v and V(w)^-1 t have no w-derivative at v = 0, t = 0).
  template <class X>
  static Eigen::Matrix<S, 7, 6> plus_jacobian(const X& x) {
    Eigen::Matrix<S, 7, 6> J = Eigen::Matrix<S, 7, 6>::Zero();
    J.template topLeftCorner<3, 3>() = quat(x).toRotationMatrix();
    J.template bottomRightCorner<4, 3>() = Rotation::plus_jacobian(x.template tail<4>());
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, 6, 7> minus_jacobian(const X& x) {
    Eigen::Matrix<S, 6, 7> J = Eigen::Matrix<S, 6, 7>::Zero();
    J.template topLeftCorner<3, 3>() = quat(x).toRotationMatrix().transpose();
    J.template bottomRightCorner<3, 4>() = Rotation::minus_jacobian(x.template tail<4>());
    return J;
  }

  static Mat6 dr_exp(const Vec3& v, const Vec3& w, const Coeffs3& k) {
    return upper(detail::rotation_dr_exp(w, k), detail::rotation_q<S>(-v, -w, k));
  }
  static Mat6 dr_expinv(const Vec3& v, const Vec3& w, const Coeffs3& k) {
    const Mat3 Jinv = detail::rotation_dr_expinv(w, k);
    return upper(Jinv, -Jinv * detail::rotation_q<S>(-v, -w, k) * Jinv);
  }
  static Mat6 dr_exp(const Vec6& a) {
    const Vec3 w = a.template tail<3>();
    return dr_exp(a.template head<3>(), w, Coeffs3::from_theta2(w.squaredNorm()));
  }
  static Mat6 dr_expinv(const Vec6& a) {
    const Vec3 w = a.template tail<3>();
    return dr_expinv(a.template head<3>(), w, Coeffs3::from_theta2(w.squaredNorm()));
  }

  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double tx = u(urbg), ty = u(urbg), tz = u(urbg);
    return pack(Vec3(S(tx), S(ty), S(tz)), Rotation::random(urbg));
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
class SE3Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;
  using Quaternion = Eigen::Quaternion<Scalar>;

  // Views of the coefficients: writable through an owning element or a mutable Map.
  auto translation() { return this->coeffs().template head<3>(); }
  auto translation() const { return this->coeffs().template head<3>(); }
  Quaternion quaternion() const { return Quaternion(this->coeffs().template tail<4>()); }
  S3<Scalar> s3() const {
    return S3<Scalar>::from_coeffs_unchecked(this->coeffs().template tail<4>());
  }
  SO3<Scalar> so3() const { return SO3<Scalar>::from_s3(s3()); }
  Matrix3 rotation_matrix() const { return quaternion().toRotationMatrix(); }

  // From a rotation (S3 or SO3) and a translation.
  template <class R>
  requires SameGroup<R, S3<Scalar>> || SameGroup<R, SO3<Scalar>>
  static Group from_parts(const LieGroupBase<R>& rotation, const Vector3& t) {
    typename Base::Coeffs c;
    if constexpr (SameGroup<R, S3<Scalar>>) {
      c << t, rotation.coeffs();
    } else {
      c << t, SO3<Scalar>(rotation).to_s3().coeffs();
    }
    return Group::from_coeffs_unchecked(c);
  }
  // The g2o order x y z qx qy qz qw; the quaternion is normalized, and a zero or
  // non-finite one throws std::invalid_argument.
  static Group from_xyz_qxyzw(const Scalar& x, const Scalar& y, const Scalar& z, const Scalar& qx,
                              const Scalar& qy, const Scalar& qz, const Scalar& qw) {
    detail::require(Vector3(x, y, z).allFinite(), "SE3::from_xyz_qxyzw",
                    "the translation is not finite");
    return from_parts(S3<Scalar>::from_xyzw(qx, qy, qz, qw), Vector3(x, y, z));
  }
  // Checked factory from a 4x4 homogeneous matrix (last row (0 0 0 1), rotation block a
  // rotation); throws std::invalid_argument otherwise.
  static Group from_matrix(const Matrix4& M, Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "SE3::from_matrix", "the matrix is not finite");
    detail::require((M.template bottomRows<1>() -
                     Eigen::Matrix<Scalar, 1, 4>(Scalar(0), Scalar(0), Scalar(0), Scalar(1)))
                            .cwiseAbs()
                            .maxCoeff() <= Scalar(tol),
                    "SE3::from_matrix", "the last row is not (0, 0, 0, 1)");
    return from_parts(SO3<Scalar>::from_matrix(M.template topLeftCorner<3, 3>(), tol),
                      M.template topRightCorner<3, 1>());
  }
  // Projecting twin: nearest rotation block, translation kept, last row ignored.
  static Group project(const Matrix4& M) {
    return from_parts(SO3<Scalar>::project(M.template topLeftCorner<3, 3>()),
                      M.template topRightCorner<3, 1>());
  }
  static Group from_isometry(const Eigen::Transform<Scalar, 3, Eigen::Isometry>& T) {
    return from_matrix(T.matrix());
  }
  Eigen::Transform<Scalar, 3, Eigen::Isometry> isometry() const {
    return Eigen::Transform<Scalar, 3, Eigen::Isometry>(this->matrix());
  }
};

template <class Scalar>
using SE3 = LieGroup<SE3Kernel<Scalar>>;
using SE3d = SE3<double>;
using SE3f = SE3<float>;

}  // namespace liekit

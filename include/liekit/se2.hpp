// SE2: 2D rigid motions (reference notes chapter 12).
//
//   storage   (x, y, re, im): translation t, then the unit complex number z of U1
//   tangent   (vx, vy, w) = [v, w];  hat(v, w) = [w J  v; 0 0],  J = [0 -1; 1 0]
//   with a = sin w / w, b = (1 - cos w)/w^2, c = (w - sin w)/w^3, alpha = (w/2) cot(w/2):
//   exp(v, w) = (V v, exp_U1(w)),   V = a I + w b J                     (12.21a, 12.6)
//   log(t, z) = (V^-1 t, w),        V^-1 = alpha I - (w/2) J,  w = atan2(im, re)
//   Ad(t, R)  = [R  -J t; 0 1]
//   ad(v, w)  = [w J  -J v; 0 0]
//   act       p -> R p + t,  d/dx = [R  R J p],  d/dp = R
//   dr_exp(v, w)    = [a I - w b J   w c v + b J v; 0 1]     (series (5.31) in closed form)
//   dr_expinv(v, w) = [M^-1  -M^-1 u; 0 1]  for dr_exp = [M u; 0 1],  M^-1 = alpha I + (w/2) J
#pragma once

#include <numbers>

#include "detail/checks.hpp"
#include "detail/numerics.hpp"
#include "detail/planar.hpp"
#include "detail/simd.hpp"
#include "lie_group_base.hpp"
#include "so2.hpp"
#include "u1.hpp"

namespace liekit {

template <class Derived>
class SE2Interface;

template <class Scalar_>
struct SE2Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 3, RepSize = 4, Dim = 3, PointDim = 2;
  template <class T>
  using Rebind = SE2Kernel<T>;
  template <class Derived>
  using Interface = SE2Interface<Derived>;
  static constexpr std::string_view name = "SE2";
  static constexpr TangentBlock rotation{2, 1};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, 4, 1>;
  using Vec2 = Eigen::Matrix<S, 2, 1>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Mat2 = Eigen::Matrix<S, 2, 2>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Complex = U1Kernel<S>;
  using Coeffs3 = detail::RotationCoeffs<S>;

  template <class X>
  static Vec2 rotate(const X& x, const Vec2& p) {
    return Vec2(x(2) * p(0) - x(3) * p(1), x(3) * p(0) + x(2) * p(1));
  }
  template <class X>
  static Mat2 rot(const X& x) {
    return detail::planar_matrix(x(2), x(3));
  }
  static Coeffs pack(const Vec2& t, const Vec2& z) { return Coeffs(t(0), t(1), z(0), z(1)); }

  static Coeffs identity() { return Coeffs(S(0), S(0), S(1), S(0)); }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    return pack(x.template head<2>() + rotate(x, y.template head<2>()),
                Complex::compose(x.template tail<2>(), y.template tail<2>()));
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    const Vec2 zi = Complex::inverse(x.template tail<2>());
    return pack(-Vec2(zi(0) * x(0) - zi(1) * x(1), zi(1) * x(0) + zi(0) * x(1)), zi);
  }

  // a I + w b J applied to v, and the same coefficients reused for the Jacobian.
  static Coeffs exp(const Vec3& a, Mat3* J) {
    const S w = a(2);
    const Coeffs3 k = Coeffs3::from_theta2(w * w);
    const Vec2 v = a.template head<2>();
    const Vec2 Vv = k.a * v + (w * k.b) * detail::perp(v);
    if (J) *J = dr_exp(a, k);
    return pack(Vv, detail::unit_complex(w, k));
  }
  // V^-1 from the stored cos w, sin w; the Jacobian needs the coefficients of w as well.
  template <class X>
  static Vec3 log(const X& x, Mat3* J) {
    const S w = Complex::log(x.template tail<2>(), nullptr)(0);
    const S alpha = detail::half_cot_half(w, x(2), x(3));
    const S hw = S(0.5) * w;
    const Vec3 a(alpha * x(0) + hw * x(1), alpha * x(1) - hw * x(0), w);
    if (J) *J = dr_expinv(a, Coeffs3::from_theta2(w * w));
    return a;
  }

  template <class X>
  static Mat3 Ad(const X& x) {  // entry by entry, straight into the result
    Mat3 A;
    // in 16-byte pairs where SSE2 is there: GCC 12 stores the nine entries one by one
    if constexpr (detail::packed_doubles_v<X>) {
      if (detail::se2_ad_to(x.data(), A.data())) return A;
    }
    A(0, 0) = x(2), A(1, 0) = x(3), A(2, 0) = S(0);
    A(0, 1) = -x(3), A(1, 1) = x(2), A(2, 1) = S(0);
    A(0, 2) = x(1), A(1, 2) = -x(0), A(2, 2) = S(1);
    return A;
  }
  static Mat3 ad(const Vec3& a) {
    Mat3 A = Mat3::Zero();
    A(0, 1) = -a(2);
    A(1, 0) = a(2);
    A(0, 2) = a(1);
    A(1, 2) = -a(0);
    return A;
  }
  static Mat3 hat(const Vec3& a) {
    Mat3 A = Mat3::Zero();
    A.template topLeftCorner<2, 2>() = Complex::hat(a.template tail<1>());
    A.template topRightCorner<2, 1>() = a.template head<2>();
    return A;
  }
  static Vec3 vee(const Mat3& A) { return Vec3(A(0, 2), A(1, 2), A(1, 0)); }
  template <class X>
  static Mat3 matrix(const X& x) {
    Mat3 M = Mat3::Identity();
    M.template topLeftCorner<2, 2>() = rot(x);
    M.template topRightCorner<2, 1>() = x.template head<2>();
    return M;
  }

  template <class X>
  static Vec2 act(const X& x, const Vec2& p, Eigen::Matrix<S, 2, 3>* J_x, Mat2* J_p) {
    const Vec2 Rp = rotate(x, p);
    if (J_x) {
      J_x->template leftCols<2>() = rot(x);
      J_x->col(2) = detail::perp(Rp);
    }
    if (J_p) *J_p = rot(x);
    // entry by entry: a Vec2 sum of Rp and x.head<2>() goes through the stack in GCC 12
    return Vec2(Rp(0) + x(0), Rp(1) + x(1));
  }

  static Mat3 dr_exp(const Vec3& a, const Coeffs3& k) {
    const S w = a(2);
    const Vec2 v = a.template head<2>();
    Mat3 J = Mat3::Identity();
    J.template topLeftCorner<2, 2>() = detail::planar_matrix(k.a, S(-w * k.b));
    J.template topRightCorner<2, 1>() = (w * k.c) * v + k.b * detail::perp(v);
    return J;
  }
  static Mat3 dr_expinv(const Vec3& a, const Coeffs3& k) {
    const S w = a(2);
    const Vec2 v = a.template head<2>();
    const Mat2 Minv = detail::planar_matrix(detail::half_cot_half(k), S(0.5) * w);
    Mat3 J = Mat3::Identity();
    J.template topLeftCorner<2, 2>() = Minv;
    J.template topRightCorner<2, 1>() = -Minv * ((w * k.c) * v + k.b * detail::perp(v));
    return J;
  }
  // Ambient Jacobians: block diagonal, R for the translation (V(w) v has no w-derivative at
  // v = 0) and U1's for the rotation.
  template <class X>
  static Eigen::Matrix<S, 4, 3> plus_jacobian(const X& x) {
    Eigen::Matrix<S, 4, 3> J = Eigen::Matrix<S, 4, 3>::Zero();
    J.template topLeftCorner<2, 2>() = rot(x);
    J.template block<2, 1>(2, 2) = Complex::plus_jacobian(x.template tail<2>());
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, 3, 4> minus_jacobian(const X& x) {
    Eigen::Matrix<S, 3, 4> J = Eigen::Matrix<S, 3, 4>::Zero();
    J.template topLeftCorner<2, 2>() = rot(x).transpose();
    J.template block<1, 2>(2, 2) = Complex::minus_jacobian(x.template tail<2>());
    return J;
  }

  static Mat3 dr_exp(const Vec3& a) { return dr_exp(a, Coeffs3::from_theta2(a(2) * a(2))); }
  static Mat3 dr_expinv(const Vec3& a) { return dr_expinv(a, Coeffs3::from_theta2(a(2) * a(2))); }

  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double tx = u(urbg), ty = u(urbg);
    return pack(Vec2(S(tx), S(ty)), Complex::random(urbg));
  }
  static void normalize(Coeffs& x) { x.template tail<2>() /= x.template tail<2>().norm(); }
};

template <class Derived>
class SE2Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;

  // Views of the coefficients: writable through an owning element or a mutable Map.
  auto translation() { return this->coeffs().template head<2>(); }
  auto translation() const { return this->coeffs().template head<2>(); }
  U1<Scalar> u1() const {
    return U1<Scalar>::from_coeffs_unchecked(this->coeffs().template tail<2>());
  }
  SO2<Scalar> so2() const { return SO2<Scalar>::from_u1(u1()); }
  Scalar angle() const { return u1().angle(); }
  Matrix2 rotation_matrix() const { return SE2Kernel<Scalar>::rot(this->coeffs()); }

  static Group from_xy_theta(const Scalar& x, const Scalar& y, const Scalar& theta) {
    return from_parts(U1<Scalar>::from_angle(theta), Vector2(x, y));
  }
  template <class R>
  requires SameGroup<R, U1<Scalar>> || SameGroup<R, SO2<Scalar>>
  static Group from_parts(const LieGroupBase<R>& rotation, const Vector2& t) {
    typename Base::Coeffs c;
    if constexpr (SameGroup<R, U1<Scalar>>) {
      c << t, rotation.coeffs();
    } else {
      c << t, rotation.coeffs().template head<2>();
    }
    return Group::from_coeffs_unchecked(c);
  }
  // Checked factory from a 3x3 homogeneous matrix: the last row must be (0, 0, 1) and the
  // rotation block a rotation (SO2::from_matrix); throws std::invalid_argument otherwise.
  static Group from_matrix(const Matrix3& M, Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "SE2::from_matrix", "the matrix is not finite");
    detail::require(
        (M.template bottomRows<1>() - Eigen::Matrix<Scalar, 1, 3>(Scalar(0), Scalar(0), Scalar(1)))
                .cwiseAbs()
                .maxCoeff() <= Scalar(tol),
        "SE2::from_matrix", "the last row is not (0, 0, 1)");
    return from_parts(SO2<Scalar>::from_matrix(M.template topLeftCorner<2, 2>(), tol),
                      M.template topRightCorner<2, 1>());
  }
  // Projecting twin: nearest rotation block, translation kept, last row ignored.
  static Group project(const Matrix3& M) {
    return from_parts(SO2<Scalar>::project(M.template topLeftCorner<2, 2>()),
                      M.template topRightCorner<2, 1>());
  }
};

template <class Scalar>
using SE2 = LieGroup<SE2Kernel<Scalar>>;
using SE2d = SE2<double>;
using SE2f = SE2<float>;

}  // namespace liekit

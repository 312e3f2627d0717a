// SO2: 2D rotation matrices (reference notes 10.1).  Isomorphic to U1 (u1.hpp).
//
//   storage   R = [c -s; s c], 2x2 column-major: (c, s, -s, c)
//   tangent   theta in R (1 x 1),  hat(theta) = theta J,  J = [0 -1; 1 0]
//   exp(theta) = [cos -sin; sin cos],  log(R) = atan2(R10, R00) in (-pi, pi]
//   Ad = 1,  ad = 0,  dr_exp = dr_expinv = 1
//   act       R . p = R p,  d/dR = J R p,  d/dp = R
#pragma once

#include <Eigen/SVD>
#include <numbers>

#include "detail/checks.hpp"
#include "detail/planar.hpp"
#include "lie_group_base.hpp"
#include "u1.hpp"

namespace liekit {

template <class Derived>
class SO2Interface;

template <class Scalar_>
struct SO2Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 1, RepSize = 4, Dim = 2, PointDim = 2;
  template <class T>
  using Rebind = SO2Kernel<T>;
  template <class Derived>
  using Interface = SO2Interface<Derived>;
  static constexpr std::string_view name = "SO2";
  static constexpr TangentBlock rotation{0, 1};
  static constexpr bool commutative = true;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, 4, 1>;
  using Vec1 = Eigen::Matrix<S, 1, 1>;
  using Mat1 = Eigen::Matrix<S, 1, 1>;
  using Vec2 = Eigen::Matrix<S, 2, 1>;
  using Mat2 = Eigen::Matrix<S, 2, 2>;
  using Complex = U1Kernel<S>;  // the same formulas on (c, s)

  template <class X>
  static Eigen::Map<const Mat2> rot(const X& x) {
    return Eigen::Map<const Mat2>(x.data());
  }
  static Coeffs pack(const Mat2& R) { return Eigen::Map<const Coeffs>(R.data()); }
  static Coeffs from_complex(const Vec2& z) { return Coeffs(z(0), z(1), -z(1), z(0)); }
  template <class X>
  static Vec2 to_complex(const X& x) {
    return Vec2(x(0), x(1));
  }

  static Coeffs identity() { return pack(Mat2::Identity()); }
  // the product of the first columns as complex numbers (half the work of R_x R_y)
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    return from_complex(Vec2(x(0) * y(0) - x(1) * y(1), x(1) * y(0) + x(0) * y(1)));
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    return Coeffs(x(0), x(2), x(1), x(3));  // the transpose
  }
  static Coeffs exp(const Vec1& theta, Mat1* J) { return from_complex(Complex::exp(theta, J)); }
  template <class X>
  static Vec1 log(const X& x, Mat1* J) {
    return Complex::log(to_complex(x), J);
  }
  template <class X>
  static Mat1 Ad(const X&) {
    return Mat1::Identity();
  }
  static Mat1 ad(const Vec1& a) { return Complex::ad(a); }
  static Mat2 hat(const Vec1& theta) { return Complex::hat(theta); }
  static Vec1 vee(const Mat2& A) { return Complex::vee(A); }
  template <class X>
  static Mat2 matrix(const X& x) {
    return rot(x);
  }
  template <class X>
  static Vec2 act(const X& x, const Vec2& p, Vec2* J_x, Mat2* J_p) {
    const Vec2 y = rot(x) * p;
    if (J_x) *J_x = detail::perp(y);
    if (J_p) *J_p = rot(x);
    return y;
  }
  // Ambient Jacobians: vec(R J); log reads (R00, R10), so only they enter the Minus row.
  template <class X>
  static Coeffs plus_jacobian(const X& x) {
    return Coeffs(-x(1), x(0), -x(0), -x(1));
  }
  template <class X>
  static Eigen::Matrix<S, 1, 4> minus_jacobian(const X& x) {
    return Eigen::Matrix<S, 1, 4>(-x(1), x(0), S(0), S(0));
  }

  static Mat1 dr_exp(const Vec1&) { return Mat1::Identity(); }
  static Mat1 dr_expinv(const Vec1&) { return Mat1::Identity(); }
  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    return from_complex(Complex::random(urbg));
  }
  // Nearest rotation of the stored 2x2 matrix: the angle of (R00 + R11, R10 - R01).
  static void normalize(Coeffs& x) {
    Vec2 z(x(0) + x(3), x(1) - x(2));
    x = from_complex(z / z.norm());
  }
};

template <class Derived>
class SO2Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  using Matrix2 = Eigen::Matrix<Scalar, 2, 2>;

  Eigen::Map<const Matrix2> rotation_matrix() const {
    return Eigen::Map<const Matrix2>(this->data());
  }
  Scalar angle() const { return this->log()(0); }

  static Group from_angle(const Scalar& theta) { return Base::exp(typename Base::Tangent(theta)); }
  // Checked factory: throws std::invalid_argument unless M is finite, |M^T M - I| <= tol and
  // det M > 0; returns M made exactly orthonormal.
  static Group from_matrix(const Matrix2& M, Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "SO2::from_matrix", "the matrix is not finite");
    const Scalar err = (M.transpose() * M - Matrix2::Identity()).cwiseAbs().maxCoeff();
    detail::require(err <= Scalar(tol), "SO2::from_matrix",
                    "the matrix is not orthonormal: max |R^T R - I| = ", err, " > ", tol);
    detail::require(M.determinant() > Scalar(0), "SO2::from_matrix",
                    "the matrix is a reflection (det < 0)");
    return project(M);
  }
  // Projecting twin: the nearest rotation (Frobenius norm) to a finite matrix; it is the
  // rotation by atan2(M10 - M01, M00 + M11), and the identity when every rotation is equally
  // near (M00 + M11 = M10 - M01 = 0, e.g. a reflection).
  static Group project(const Matrix2& M) {
    if (M(0, 0) + M(1, 1) == Scalar(0) && M(1, 0) - M(0, 1) == Scalar(0)) return Group();
    typename Base::Coeffs c = SO2Kernel<Scalar>::pack(M);
    SO2Kernel<Scalar>::normalize(c);
    return Group::from_coeffs_unchecked(c);
  }
  template <class Other>
  requires SameGroup<Other, U1<Scalar>>
  static Group from_u1(const LieGroupBase<Other>& z) {
    return Group::from_coeffs_unchecked(SO2Kernel<Scalar>::from_complex(z.coeffs()));
  }
  U1<Scalar> to_u1() const {
    return U1<Scalar>::from_coeffs_unchecked(SO2Kernel<Scalar>::to_complex(this->coeffs()));
  }
  static Group from_rotation2d(const Eigen::Rotation2D<Scalar>& r) { return from_angle(r.angle()); }
  Eigen::Rotation2D<Scalar> rotation2d() const { return Eigen::Rotation2D<Scalar>(angle()); }
};

template <class Scalar>
using SO2 = LieGroup<SO2Kernel<Scalar>>;
using SO2d = SO2<double>;
using SO2f = SO2<float>;

}  // namespace liekit

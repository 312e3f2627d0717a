// Sim3: 3D similarities p -> s R p + t, the drift-aware poses of monocular SLAM (Strasdat,
// Montiel and Davison, "Scale drift-aware large scale monocular SLAM", RSS 2010; Strasdat's
// PhD thesis, 2012, appendix A.5; Eade, "Lie groups for 2D and 3D transformations", notes,
// 2013, the Sim(3) section).
//
//   storage   (x, y, z, qx, qy, qz, qw, sigma): the translation t, then the RxSO3 part (the unit
//             quaternion of R and sigma = log s; rxso3.hpp says why sigma is stored).
//             q and -q are the same element: log takes the shortest, isApprox takes both.
//   tangent   [v, w, sigma] (7);  hat = [hat(w) + sigma I  v; 0 0]
//   matrix    [s R  t; 0 1]
//   compose   (t, sR) (t', s'R') = (t + s R t', s s' R R'),  inverse (-R^T t / s, R^T / s)
//   with X = hat(w) + sigma I, W = hat(w), theta = |w| and the two-variable coefficients of
//   detail/similarity.hpp:
//   exp       (V v, exp_S3(w), sigma),  V = phi_1(X) = A I + B W + C W^2         (thesis A.5)
//   log       (V^-1 t, log_S3(q), sigma),  V^-1 = alpha I + beta W + gamma W^2
//   Ad        [s R  hat(t) R  -t; 0 R 0; 0 0 1]
//   ad        [X  hat(v)  -v; 0 W 0; 0 0 0]
//   act       p -> s R p + t,  d/dx = [s R  -s R hat(p)  s R p],  d/dp = s R
//   dr_exp    [Jv  Jw  Js; 0 Jr 0; 0 0 1], Jr = dr_exp_SO3(w), and the first block row
//             (s R)^-1 d(V v)/d(v, w, sigma) (exp(a + d) = exp(a) exp(dr_exp d) read on the
//             translation), that is, with e^-X = R^T / s:
//               Jv = R^T V / s = phi_1(-X)
//               Jw = R^T / s (2 (B_t hat(w) v + C_t W^2 v) w^T - B hat(v)
//                             + C (w v^T + (w . v) I - 2 v w^T))
//               Js = R^T / s (A_s v + B_s W v + C_s W^2 v)
//   dr_expinv [Jv^-1  -Jv^-1 [Jw Js] diag(Jr^-1, 1); 0 diag(Jr^-1, 1)],  Jv^-1 = s V^-1 R
#pragma once

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <limits>
#include <numbers>
#include <string_view>
#include <type_traits>

#include "detail/checks.hpp"
#include "detail/rotation.hpp"
#include "detail/similarity.hpp"
#include "lie_group_base.hpp"
#include "rxso3.hpp"
#include "s3.hpp"
#include "se3.hpp"
#include "so3.hpp"

namespace liekit {

template <class Derived>
class Sim3Interface;

template <class Scalar_>
struct Sim3Kernel {
  using Scalar = Scalar_;
  static constexpr int Dof = 7, RepSize = 8, Dim = 4, PointDim = 3;
  template <class T>
  using Rebind = Sim3Kernel<T>;
  template <class Derived>
  using Interface = Sim3Interface<Derived>;
  static constexpr std::string_view name = "Sim3";
  static constexpr TangentBlock rotation{3, 3};
  // where sigma, the second variable of detail/similarity.hpp's coefficients, sits in the tangent
  static constexpr TangentBlock scale{6, 1};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, 8, 1>;
  using Tangent = Eigen::Matrix<S, 7, 1>;
  using Jacobian = Eigen::Matrix<S, 7, 7>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Quat = Eigen::Quaternion<S>;
  using Rotation = S3Kernel<S>;
  using Coeffs3 = detail::RotationCoeffs<S>;
  using Coeffs2 = detail::SimilarityCoeffs<S>;

  template <class X>
  static Eigen::Map<const Quat> quat(const X& x) {
    return Eigen::Map<const Quat>(x.data() + 3);
  }
  // Element by element, as SE3's pack (GCC 12's -Warray-bounds on packet copies).
  static Coeffs pack(const Vec3& t, const Vec4& q, const S& sigma) {
    Coeffs c;
    for (int i = 0; i < 3; ++i) c(i) = t(i);
    for (int i = 0; i < 4; ++i) c(3 + i) = q(i);
    c(7) = sigma;
    return c;
  }
  template <class X>
  static Mat3 scaled_rotation(const X& x) {
    using std::exp;
    return exp(x(7)) * quat(x).toRotationMatrix();
  }

  static Coeffs identity() { return pack(Vec3::Zero(), Rotation::identity(), S(0)); }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    using std::exp;
    const Vec3 t =
        x.template head<3>() +
        exp(x(7)) * detail::quaternion_rotate(x.template segment<4>(3), Vec3(y.template head<3>()));
    return pack(t, (quat(x) * quat(y)).coeffs(), x(7) + y(7));
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    using std::exp;
    const Quat qi = quat(x).conjugate();
    return pack(-exp(-x(7)) * (qi * Vec3(x.template head<3>())), qi.coeffs(), -x(7));
  }

  static Coeffs exp(const Tangent& a, Jacobian* J) {
    const Vec3 v = a.template head<3>(), w = a.template segment<3>(3);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    const Coeffs2 m = Coeffs2::from(a(6), k, J != nullptr);
    if (J) *J = dr_exp(v, w, k, m);
    return pack(detail::rotation_series(w, m.A, m.B, m.C) * v, detail::quaternion_exp(w, k), a(6));
  }
  template <class X>
  static Tangent log(const X& x, Jacobian* J) {
    const Vec4 q = x(6) < S(0) ? Vec4(-x.template segment<4>(3)) : Vec4(x.template segment<4>(3));
    const Vec3 w = Rotation::log(q, nullptr);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    const Coeffs2 m = Coeffs2::from(x(7), k, J != nullptr);
    S alpha, beta, gamma;
    m.inverse(alpha, beta, gamma);
    Tangent a;
    a.template head<3>() = detail::rotation_series(w, alpha, beta, gamma) * x.template head<3>();
    a.template segment<3>(3) = w;
    a(6) = x(7);
    if (J) *J = dr_expinv(a.template head<3>(), w, k, m);
    return a;
  }

  template <class X>
  static Jacobian Ad(const X& x) {
    using std::exp;
    const Mat3 R = quat(x).toRotationMatrix();
    const Vec3 t = x.template head<3>();
    Jacobian J = Jacobian::Zero();
    J.template block<3, 3>(0, 0) = exp(x(7)) * R;
    J.template block<3, 3>(0, 3) = detail::skew(t) * R;
    J.template block<3, 1>(0, 6) = -t;
    J.template block<3, 3>(3, 3) = R;
    J(6, 6) = S(1);
    return J;
  }
  static Jacobian ad(const Tangent& a) {
    const Vec3 v = a.template head<3>();
    const Mat3 W = detail::skew(a.template segment<3>(3));
    Jacobian J = Jacobian::Zero();
    J.template block<3, 3>(0, 0) = W;
    J.template block<3, 3>(0, 0).diagonal().array() += a(6);
    J.template block<3, 3>(0, 3) = detail::skew(v);
    J.template block<3, 1>(0, 6) = -v;
    J.template block<3, 3>(3, 3) = W;
    return J;
  }
  static Mat4 hat(const Tangent& a) {
    Mat4 A = Mat4::Zero();
    A.template topLeftCorner<3, 3>() = detail::skew(a.template segment<3>(3));
    A.template topLeftCorner<3, 3>().diagonal().array() += a(6);
    A.template topRightCorner<3, 1>() = a.template head<3>();
    return A;
  }
  // The skew part of the top-left block gives w, a third of its trace sigma (RxSO3's vee).
  static Tangent vee(const Mat4& A) {
    Tangent a;
    a << A.template topRightCorner<3, 1>(), S(0.5) * (A(2, 1) - A(1, 2)),
        S(0.5) * (A(0, 2) - A(2, 0)), S(0.5) * (A(1, 0) - A(0, 1)),
        RxSO3Kernel<S>::third_of_trace(A);
    return a;
  }
  template <class X>
  static Mat4 matrix(const X& x) {
    Mat4 M = Mat4::Identity();
    M.template topLeftCorner<3, 3>() = scaled_rotation(x);
    M.template topRightCorner<3, 1>() = x.template head<3>();
    return M;
  }

  template <class X>
  static Vec3 act(const X& x, const Vec3& p, Eigen::Matrix<S, 3, 7>* J_x, Mat3* J_p) {
    const Mat3 sR = scaled_rotation(x);
    const Vec3 y = sR * p;
    if (J_x) *J_x << sR, -sR * detail::skew(p), y;
    if (J_p) *J_p = sR;
    return y + x.template head<3>();
  }

  // Ambient Jacobians: s R (resp. R^T / s) for the translation, S3's blocks for the quaternion,
  // 1 for sigma (V v and V^-1 t have no (w, sigma)-derivative at v = 0, t = 0).
  template <class X>
  static Eigen::Matrix<S, 8, 7> plus_jacobian(const X& x) {
    Eigen::Matrix<S, 8, 7> J = Eigen::Matrix<S, 8, 7>::Zero();
    J.template topLeftCorner<3, 3>() = scaled_rotation(x);
    J.template block<4, 3>(3, 3) = Rotation::plus_jacobian(x.template segment<4>(3));
    J(7, 6) = S(1);
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, 7, 8> minus_jacobian(const X& x) {
    using std::exp;
    Eigen::Matrix<S, 7, 8> J = Eigen::Matrix<S, 7, 8>::Zero();
    J.template topLeftCorner<3, 3>() = exp(-x(7)) * quat(x).toRotationMatrix().transpose();
    J.template block<3, 4>(3, 3) = Rotation::minus_jacobian(x.template segment<4>(3));
    J(6, 7) = S(1);
    return J;
  }

  // The first block row of dr_exp, [Jv Jw Js] (see the formula sheet), and the rotation block.
  static Eigen::Matrix<S, 3, 7> translation_row(const Vec3& v, const Vec3& w, const Coeffs3& k,
                                                const Coeffs2& m) {
    const Mat3 Rt_s = (S(1) / m.scale) * detail::rotation_exp(Vec3(-w), k);
    const Vec3 wv = w.cross(v), wwv = w.cross(wv);
    Mat3 Dw = (S(2) * (m.B_t * wv + m.C_t * wwv)) * w.transpose() - m.B * detail::skew(v) +
              m.C * (w * v.transpose() - S(2) * v * w.transpose());
    Dw.diagonal().array() += m.C * w.dot(v);
    Eigen::Matrix<S, 3, 7> row;
    row.template leftCols<3>() = Rt_s * detail::rotation_series(w, m.A, m.B, m.C);
    row.template block<3, 3>(0, 3) = Rt_s * Dw;
    row.col(6) = Rt_s * (m.A_s * v + m.B_s * wv + m.C_s * wwv);
    return row;
  }
  static Jacobian dr_exp(const Vec3& v, const Vec3& w, const Coeffs3& k, const Coeffs2& m) {
    Jacobian J = Jacobian::Zero();
    J.template topRows<3>() = translation_row(v, w, k, m);
    J.template block<3, 3>(3, 3) = detail::rotation_dr_exp(w, k);
    J(6, 6) = S(1);
    return J;
  }
  static Jacobian dr_expinv(const Vec3& v, const Vec3& w, const Coeffs3& k, const Coeffs2& m) {
    const Eigen::Matrix<S, 3, 7> row = translation_row(v, w, k, m);
    S alpha, beta, gamma;
    m.inverse(alpha, beta, gamma);
    const Mat3 Jv_inv =
        m.scale * detail::rotation_series(w, alpha, beta, gamma) * detail::rotation_exp(w, k);
    Jacobian J = Jacobian::Zero();
    J.template block<3, 3>(3, 3) = detail::rotation_dr_expinv(w, k);
    J(6, 6) = S(1);
    J.template leftCols<3>().template topRows<3>() = Jv_inv;
    J.template block<3, 4>(0, 3) =
        -Jv_inv * row.template rightCols<4>() * J.template bottomRightCorner<4, 4>();
    return J;
  }
  static Jacobian dr_exp(const Tangent& a) {
    const Vec3 w = a.template segment<3>(3);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    return dr_exp(a.template head<3>(), w, k, Coeffs2::from(a(6), k, true));
  }
  static Jacobian dr_expinv(const Tangent& a) {
    const Vec3 w = a.template segment<3>(3);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    return dr_expinv(a.template head<3>(), w, k, Coeffs2::from(a(6), k, true));
  }

  // Translations in [-1, 1]^3, a uniform rotation, sigma in [-1, 1].
  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double tx = u(urbg), ty = u(urbg), tz = u(urbg);
    const Vec4 q = Rotation::random(urbg);
    return pack(Vec3(S(tx), S(ty), S(tz)), q, S(u(urbg)));
  }
  static void normalize(Coeffs& x) { x.template segment<4>(3) /= x.template segment<4>(3).norm(); }
  static void canonicalize(Coeffs& x) { detail::canonicalize_quaternion_at<3>(x); }
  template <class X, class Y, class Real>
  static bool is_approx(const X& x, const Y& y, const Real& tol) {
    return detail::is_approx_either_quaternion_sign_at<3>(x, y, tol);
  }
};

template <class Derived>
class Sim3Interface : public LieGroupBase<Derived> {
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
  Quaternion quaternion() const { return Quaternion(this->coeffs().template segment<4>(3)); }
  S3<Scalar> s3() const {
    return S3<Scalar>::from_coeffs_unchecked(this->coeffs().template segment<4>(3));
  }
  SO3<Scalar> so3() const { return SO3<Scalar>::from_s3(s3()); }
  SO3<Scalar> rotation() const { return so3(); }
  Matrix3 rotation_matrix() const { return quaternion().toRotationMatrix(); }
  Scalar log_scale() const { return this->coeffs()(7); }
  Scalar scale() const {
    using std::exp;
    return exp(this->coeffs()(7));
  }
  RxSO3<Scalar> rxso3() const {
    return RxSO3<Scalar>::from_coeffs_unchecked(this->coeffs().template tail<5>());
  }
  // The rigid motion (R, t), the scale dropped.
  SE3<Scalar> pose() const { return SE3<Scalar>::from_parts(s3(), Vector3(translation())); }

  // From the scaled rotation and the translation.
  template <class Other>
  requires SameGroup<Other, RxSO3<Scalar>>
  static Group from_parts(const LieGroupBase<Other>& rxso3, const Vector3& t) {
    typename Base::Coeffs c;
    for (int i = 0; i < 3; ++i) c(i) = t(i);
    for (int i = 0; i < 5; ++i) c(3 + i) = rxso3.coeffs()(i);
    return Group::from_coeffs_unchecked(c);
  }
  // The similarity p -> s R p + t of a pose (R, t) and a scale s > 0 (finite; throws
  // std::invalid_argument else).
  static Group from_pose_scale(const SE3<Scalar>& pose, const Scalar& scale) {
    detail::require(pose.coeffs().allFinite(), "Sim3::from_pose_scale", "the pose is not finite");
    return from_parts(RxSO3<Scalar>::from_rotation_scale(pose.s3(), scale),
                      Vector3(pose.translation()));
  }
  // Checked factory from a 4x4 matrix [s R t; 0 1] (RxSO3::from_matrix on the block); throws
  // std::invalid_argument otherwise.
  static Group from_matrix(const Matrix4& M, Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "Sim3::from_matrix", "the matrix is not finite");
    detail::require((M.template bottomRows<1>() -
                     Eigen::Matrix<Scalar, 1, 4>(Scalar(0), Scalar(0), Scalar(0), Scalar(1)))
                            .cwiseAbs()
                            .maxCoeff() <= Scalar(tol),
                    "Sim3::from_matrix", "the last row is not (0, 0, 0, 1)");
    return from_parts(RxSO3<Scalar>::from_matrix(M.template topLeftCorner<3, 3>(), tol),
                      M.template topRightCorner<3, 1>());
  }
  // Projecting twin: RxSO3::project of the block, translation kept, last row ignored.
  static Group project(const Matrix4& M) {
    return from_parts(RxSO3<Scalar>::project(M.template topLeftCorner<3, 3>()),
                      M.template topRightCorner<3, 1>());
  }

  // The similarity x with to_i ~ x.act(from_i) in least squares, sum |to_i - (s R from_i + t)|^2
  // over the paired columns (Umeyama, "Least-squares estimation of transformation parameters
  // between two point patterns", IEEE TPAMI 13(4), 1991: the SVD of the cross-covariance, its
  // sign fixed so that R is a rotation; computed by Eigen::umeyama).  Throws
  // std::invalid_argument for fewer than 3 pairs, unequal counts, non-finite points, and when the
  // answer is not unique: `from` on a line or `to` on a line or a point (rank of the
  // cross-covariance below 2, relative to 10 sqrt(eps) of its largest singular value).
  static Group align(const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& from,
                     const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& to) requires
      std::is_floating_point_v<Scalar> {
    detail::require(from.cols() == to.cols(), "Sim3::align", "the point sets differ in size (",
                    from.cols(), " and ", to.cols(), ")");
    detail::require(from.cols() >= 3, "Sim3::align", "need at least 3 pairs of points, got ",
                    from.cols());
    detail::require(from.allFinite() && to.allFinite(), "Sim3::align", "a point is not finite");
    const auto centered = [](const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>& p) {
      return Eigen::Matrix<Scalar, 3, Eigen::Dynamic>(p.colwise() - p.rowwise().mean());
    };
    const Matrix3 cross = centered(to) * centered(from).transpose();
    const Vector3 d = Eigen::JacobiSVD<Matrix3>(cross).singularValues();
    using std::sqrt;
    const Scalar floor = Scalar(10) * sqrt(std::numeric_limits<Scalar>::epsilon()) * d(0);
    detail::require(d(1) > floor, "Sim3::align",
                    "the points are collinear or coincide: the similarity is not unique");
    return from_matrix(Eigen::umeyama(from, to, true));
  }
};

template <class Scalar>
using Sim3 = LieGroup<Sim3Kernel<Scalar>>;
using Sim3d = Sim3<double>;
using Sim3f = Sim3<float>;

}  // namespace liekit

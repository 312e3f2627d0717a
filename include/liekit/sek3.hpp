// SE_K(3): a rotation and K vectors of R^3, the extended poses of invariant filtering (Barrau and
// Bonnabel, "The invariant extended Kalman filter as a stable observer", IEEE TAC 2017); SE_2(3)
// (K = 2: position and velocity) is the state of inertial navigation.
//
//   storage   (t_1, ..., t_K, qx, qy, qz, qw): the K vectors, then the unit quaternion q, as
//             SE3.  q and -q are the same rotation: log takes the shortest, isApprox takes both.
//   tangent   [u_1, ..., u_K, w] (3 each);  hat = [hat(w)  u_1 ... u_K; 0  0_K]  ((3+K) x (3+K))
//   matrix    [R  t_1 ... t_K; 0  I_K]
//   Every vector moves as SE3's translation does, each beside the others (the group is a
//   semidirect product of SO3 with (R^3)^K), so with W = hat(w) and the coefficients of
//   detail/rotation.hpp:
//   compose   (t_i, R) (s_i, Q) = (t_i + R s_i, R Q),   inverse (t_i, R)^-1 = (-R^T t_i, R^T)
//   exp       (V u_i, exp_S3(w)),  V = dl_exp_SO3(w) = I + b W + c W^2              (13.25a)
//   log       (V^-1 t_i, log_SO3(q))
//   Ad        block (i, i) = R, block (i, K+1) = hat(t_i) R, block (K+1, K+1) = R
//   ad        block (i, i) = W, block (i, K+1) = hat(u_i),   block (K+1, K+1) = W
//   act       p -> R p + t_1 (the first vector is the position),  d/dx = [R 0 ... -R hat(p)]
//   dr_exp    block (i, i) = Jr, block (i, K+1) = Q(-u_i, -w), block (K+1, K+1) = Jr   (13.21a)
//   dr_expinv block (i, i) = Jr^-1, block (i, K+1) = -Jr^-1 Q(-u_i, -w) Jr^-1, (K+1, K+1) = Jr^-1
//   with Jr = dr_exp_SO3(w) and SE3's Q (se3.hpp, Barfoot (7.86)).  SEK3<S, 1> is SE3 itself.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <numbers>
#include <string_view>
#include <type_traits>

#include "detail/checks.hpp"
#include "detail/rotation.hpp"
#include "lie_group_base.hpp"
#include "s3.hpp"
#include "se3.hpp"
#include "so3.hpp"

namespace liekit {

template <class Derived>
class SEK3Interface;

namespace detail {
// "SE23" for K = 2: the name tests and messages print.
template <int K>
inline constexpr std::array<char, 4> sek3_name{'S', 'E', static_cast<char>('0' + K), '3'};
}  // namespace detail

template <class Scalar_, int K_>
struct SEK3Kernel {
  static_assert(K_ >= 1 && K_ <= 9, "SE_K(3) is defined here for 1 <= K <= 9");
  using Scalar = Scalar_;
  static constexpr int K = K_;
  static constexpr int Dof = 3 * K + 3, RepSize = 3 * K + 4, Dim = 3 + K, PointDim = 3;
  template <class T>
  using Rebind = SEK3Kernel<T, K>;
  template <class Derived>
  using Interface = SEK3Interface<Derived>;
  static constexpr std::string_view name{detail::sek3_name<K>.data(), 4};
  static constexpr TangentBlock rotation{3 * K, 3};
  static constexpr bool commutative = false;
  static constexpr double log_radius = std::numbers::pi;

  using S = Scalar;
  using Coeffs = Eigen::Matrix<S, RepSize, 1>;
  using Tangent = Eigen::Matrix<S, Dof, 1>;
  using Jacobian = Eigen::Matrix<S, Dof, Dof>;
  using MatrixType = Eigen::Matrix<S, Dim, Dim>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Quat = Eigen::Quaternion<S>;
  using Rotation = S3Kernel<S>;
  using Coeffs3 = detail::RotationCoeffs<S>;
  static constexpr int kQ = 3 * K;  // where the quaternion (and the rotation's tangent) starts

  template <class X>
  static Eigen::Map<const Quat> quat(const X& x) {
    return Eigen::Map<const Quat>(x.data() + kQ);
  }
  // Element by element, as SE3's pack (GCC 12's -Warray-bounds on packet copies).
  static void set_vector(Coeffs& c, int i, const Vec3& t) {
    for (int j = 0; j < 3; ++j) c(3 * i + j) = t(j);
  }
  static void set_quaternion(Coeffs& c, const Vec4& q) {
    for (int j = 0; j < 4; ++j) c(kQ + j) = q(j);
  }

  static Coeffs identity() {
    Coeffs c = Coeffs::Zero();
    c(RepSize - 1) = S(1);
    return c;
  }
  template <class X, class Y>
  static Coeffs compose(const X& x, const Y& y) {
    const Mat3 R = quat(x).toRotationMatrix();
    Coeffs c;
    for (int i = 0; i < K; ++i) {
      set_vector(c, i, x.template segment<3>(3 * i) + R * y.template segment<3>(3 * i));
    }
    set_quaternion(c, (quat(x) * quat(y)).coeffs());
    return c;
  }
  template <class X>
  static Coeffs inverse(const X& x) {
    const Quat qi = quat(x).conjugate();
    const Mat3 Rt = qi.toRotationMatrix();
    Coeffs c;
    for (int i = 0; i < K; ++i) set_vector(c, i, -(Rt * x.template segment<3>(3 * i)));
    set_quaternion(c, qi.coeffs());
    return c;
  }

  static Coeffs exp(const Tangent& a, Jacobian* J) {
    const Vec3 w = a.template tail<3>();
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    if (J) *J = dr_exp(a, k);
    const Mat3 V = detail::rotation_series(w, S(1), k.b, k.c);
    Coeffs c;
    for (int i = 0; i < K; ++i) set_vector(c, i, V * a.template segment<3>(3 * i));
    set_quaternion(c, detail::quaternion_exp(w, k));
    return c;
  }
  template <class X>
  static Tangent log(const X& x, Jacobian* J) {
    const Vec4 q = x(RepSize - 1) < S(0) ? Vec4(-x.template tail<4>()) : Vec4(x.template tail<4>());
    const Vec3 w = Rotation::log(q, nullptr);
    const Coeffs3 k = Coeffs3::from_theta2(w.squaredNorm());
    const Mat3 Vinv = detail::rotation_series(w, S(1), S(-0.5), k.cotc());
    Tangent a;
    for (int i = 0; i < K; ++i) a.template segment<3>(3 * i) = Vinv * x.template segment<3>(3 * i);
    a.template tail<3>() = w;
    if (J) *J = dr_expinv(a, k);
    return a;
  }

  // The shape every Jacobian below has: a diagonal block D repeated K + 1 times and a last
  // column of blocks C_i, written by column(i, C_i) in place.
  template <class Column>
  static Jacobian arrow(const Mat3& D, Column&& column) {
    Jacobian M = Jacobian::Zero();
    for (int i = 0; i <= K; ++i) M.template block<3, 3>(3 * i, 3 * i) = D;
    for (int i = 0; i < K; ++i) column(i, M.template block<3, 3>(3 * i, kQ));
    return M;
  }
  template <class X>
  static Jacobian Ad(const X& x) {
    const Mat3 R = quat(x).toRotationMatrix();
    return arrow(
        R, [&](int i, auto&& C) { C = detail::skew_times(Vec3(x.template segment<3>(3 * i)), R); });
  }
  static Jacobian ad(const Tangent& a) {
    return arrow(detail::skew(a.template tail<3>()),
                 [&](int i, auto&& C) { C = detail::skew(a.template segment<3>(3 * i)); });
  }
  static MatrixType hat(const Tangent& a) {
    MatrixType A = MatrixType::Zero();
    A.template topLeftCorner<3, 3>() = detail::skew(a.template tail<3>());
    for (int i = 0; i < K; ++i) A.template block<3, 1>(0, 3 + i) = a.template segment<3>(3 * i);
    return A;
  }
  static Tangent vee(const MatrixType& A) {
    Tangent a;
    for (int i = 0; i < K; ++i) a.template segment<3>(3 * i) = A.template block<3, 1>(0, 3 + i);
    a.template tail<3>() = Vec3(A(2, 1), A(0, 2), A(1, 0));
    return a;
  }
  template <class X>
  static MatrixType matrix(const X& x) {
    MatrixType M = MatrixType::Identity();
    M.template topLeftCorner<3, 3>() = quat(x).toRotationMatrix();
    for (int i = 0; i < K; ++i) M.template block<3, 1>(0, 3 + i) = x.template segment<3>(3 * i);
    return M;
  }

  template <class X>
  static Vec3 act(const X& x, const Vec3& p, Eigen::Matrix<S, 3, Dof>* J_x, Mat3* J_p) {
    if (!J_x && !J_p) {  // one point: rotating by q is cheaper than forming R
      return detail::quaternion_rotate(x.template tail<4>(), p) + x.template head<3>();
    }
    const Mat3 R = quat(x).toRotationMatrix();
    if (J_x) {
      J_x->template leftCols<3>() = R;
      if constexpr (K > 1) J_x->template middleCols<3 * K - 3>(3).setZero();
      // -R hat(p), column j = R (e_j x p): two scaled columns of R each.
      J_x->col(kQ) = p(1) * R.col(2) - p(2) * R.col(1);
      J_x->col(kQ + 1) = p(2) * R.col(0) - p(0) * R.col(2);
      J_x->col(kQ + 2) = p(0) * R.col(1) - p(1) * R.col(0);
    }
    if (J_p) *J_p = R;
    return R * p + x.template head<3>();
  }

  // Ambient Jacobians: R (resp. R^T) for each vector and S3's blocks for the quaternion, as SE3.
  template <class X>
  static Eigen::Matrix<S, RepSize, Dof> plus_jacobian(const X& x) {
    Eigen::Matrix<S, RepSize, Dof> J = Eigen::Matrix<S, RepSize, Dof>::Zero();
    const Mat3 R = quat(x).toRotationMatrix();
    for (int i = 0; i < K; ++i) J.template block<3, 3>(3 * i, 3 * i) = R;
    J.template bottomRightCorner<4, 3>() = Rotation::plus_jacobian(x.template tail<4>());
    return J;
  }
  template <class X>
  static Eigen::Matrix<S, Dof, RepSize> minus_jacobian(const X& x) {
    Eigen::Matrix<S, Dof, RepSize> J = Eigen::Matrix<S, Dof, RepSize>::Zero();
    const Mat3 R = quat(x).toRotationMatrix();
    for (int i = 0; i < K; ++i) J.template block<3, 3>(3 * i, 3 * i) = R.transpose();
    J.template bottomRightCorner<3, 4>() = Rotation::minus_jacobian(x.template tail<4>());
    return J;
  }

  static Jacobian dr_exp(const Tangent& a, const Coeffs3& k) {
    const Vec3 w = a.template tail<3>();
    return arrow(detail::rotation_dr_exp(w, k), [&](int i, auto&& C) {
      C = detail::rotation_q<S>(Vec3(-a.template segment<3>(3 * i)), Vec3(-w), k);
    });
  }
  static Jacobian dr_expinv(const Tangent& a, const Coeffs3& k) {
    const Vec3 w = a.template tail<3>();
    const Mat3 Jinv = detail::rotation_dr_expinv(w, k);
    return arrow(Jinv, [&](int i, auto&& C) {
      C.noalias() =
          -Jinv * detail::rotation_q<S>(Vec3(-a.template segment<3>(3 * i)), Vec3(-w), k) * Jinv;
    });
  }
  static Jacobian dr_exp(const Tangent& a) {
    return dr_exp(a, Coeffs3::from_theta2(a.template tail<3>().squaredNorm()));
  }
  static Jacobian dr_expinv(const Tangent& a) {
    return dr_expinv(a, Coeffs3::from_theta2(a.template tail<3>().squaredNorm()));
  }

  template <class Urbg>
  static Coeffs random(Urbg& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Coeffs c;
    for (int j = 0; j < 3 * K; ++j) c(j) = S(u(urbg));
    set_quaternion(c, Rotation::random(urbg));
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
class SEK3Interface : public LieGroupBase<Derived> {
  using Base = LieGroupBase<Derived>;

 public:
  using typename Base::Group;
  using typename Base::Scalar;
  using Real = detail::real_scalar_t<Scalar>;
  static constexpr int K = Base::Kernel::K;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Quaternion = Eigen::Quaternion<Scalar>;

  // Views of the coefficients: writable through an owning element or a mutable Map.
  auto vector(int i) { return this->coeffs().template segment<3>(3 * i); }
  auto vector(int i) const { return this->coeffs().template segment<3>(3 * i); }
  auto position() { return vector(0); }  // the vector act() adds
  auto position() const { return vector(0); }
  auto velocity() requires(K >= 2) { return vector(1); }
  auto velocity() const requires(K >= 2) { return vector(1); }
  Quaternion quaternion() const { return Quaternion(this->coeffs().template tail<4>()); }
  S3<Scalar> s3() const {
    return S3<Scalar>::from_coeffs_unchecked(this->coeffs().template tail<4>());
  }
  SO3<Scalar> so3() const { return SO3<Scalar>::from_s3(s3()); }
  Matrix3 rotation_matrix() const { return quaternion().toRotationMatrix(); }
  // The pose (R, t_1) as SE3.
  SE3<Scalar> pose() const { return SE3<Scalar>::from_parts(s3(), Vector3(position())); }

  // From a rotation (S3 or SO3) and the K vectors, in the order of the tangent.
  template <class R>
  requires SameGroup<R, S3<Scalar>> || SameGroup<R, SO3<Scalar>>
  static Group from_parts(const LieGroupBase<R>& rotation, const std::array<Vector3, K>& t) {
    typename Base::Coeffs c;
    for (int i = 0; i < K; ++i) {
      for (int j = 0; j < 3; ++j) c(3 * i + j) = t[static_cast<std::size_t>(i)](j);
    }
    if constexpr (SameGroup<R, S3<Scalar>>) {
      c.template tail<4>() = rotation.coeffs();
    } else {
      c.template tail<4>() = SO3<Scalar>(rotation).to_s3().coeffs();
    }
    return Group::from_coeffs_unchecked(c);
  }
  // SE_2(3) from a pose and a velocity (both in the world frame).
  static Group from_pose_velocity(const SE3<Scalar>& pose,
                                  const Vector3& velocity) requires(K == 2) {
    detail::require(velocity.allFinite(), "SE23::from_pose_velocity", "the velocity is not finite");
    return from_parts(pose.s3(), {Vector3(pose.translation()), velocity});
  }
  // Checked factory from the (3+K) x (3+K) matrix (last K rows [0 I_K], rotation block a
  // rotation); throws std::invalid_argument otherwise.
  static Group from_matrix(const typename Base::MatrixType& M,
                           Real tol = detail::factory_tolerance<Real>()) {
    detail::require(M.allFinite(), "SEK3::from_matrix", "the matrix is not finite");
    typename Base::MatrixType bottom = Base::MatrixType::Identity();
    bottom.template topRows<3>().setZero();
    detail::require(
        (M.template bottomRows<K>() - bottom.template bottomRows<K>()).cwiseAbs().maxCoeff() <=
            Scalar(tol),
        "SEK3::from_matrix", "the last rows are not [0 I]");
    return from_parts(SO3<Scalar>::from_matrix(M.template topLeftCorner<3, 3>(), tol), columns(M));
  }
  // Projecting twin: nearest rotation block, vectors kept, last rows ignored.
  static Group project(const typename Base::MatrixType& M) {
    return from_parts(SO3<Scalar>::project(M.template topLeftCorner<3, 3>()), columns(M));
  }

 private:
  static std::array<Vector3, K> columns(const typename Base::MatrixType& M) {
    std::array<Vector3, K> t;
    for (int i = 0; i < K; ++i) t[static_cast<std::size_t>(i)] = M.template block<3, 1>(0, 3 + i);
    return t;
  }
};

// SE_K(3); for K = 1 the group is SE3 itself (its kernel is the same formula sheet, written
// for one vector).
template <class Scalar, int K>
using SEK3 = std::conditional_t<K == 1, SE3<Scalar>, LieGroup<SEK3Kernel<Scalar, K>>>;
template <class Scalar>
using SE23 = SEK3<Scalar, 2>;
using SE23d = SE23<double>;
using SE23f = SE23<float>;

}  // namespace liekit

// Rotation formulas shared by SO3, S3 and SE3 (reference notes chapter 11).  With
// W = hat(w), theta = |w| and the coefficients a, b, c, cotc() of RotationCoeffs:
//   exp(w)       = I + a W + b W^2                 (Rodrigues, 11.16a)
//   dr_exp(w)    = I - b W + c W^2                 (11.18a)
//   dl_exp(w)    = I + b W + c W^2  = V of SE3
//   dr_expinv(w) = I + W/2 + d W^2,  d = (1 - (theta/2) cot(theta/2)) / theta^2   (11.18c)
// W^2 = w w^T - theta^2 I is used instead of a matrix product (see rotation_series).
#pragma once

#include <Eigen/Core>
#include <numbers>

#include "numerics.hpp"

namespace liekit::detail {

template <class S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;

// hat(w) for w in R^3: the skew matrix with hat(w) v = w x v.
template <class Derived>
LIEKIT_ALWAYS_INLINE Matrix3<typename Derived::Scalar> skew(const Eigen::MatrixBase<Derived>& w) {
  using S = typename Derived::Scalar;
  Matrix3<S> W;
  W << S(0), -w(2), w(1),  //
      w(2), S(0), -w(0),   //
      -w(1), w(0), S(0);
  return W;
}

// alpha I + beta hat(w) + gamma hat(w)^2, the shape of every rotation formula above, entry
// by entry into M (any 3x3 Eigen lvalue, e.g. a Map of a group's coefficients, so that no
// temporary is copied): hat(w)^2 = w w^T - |w|^2 I has the diagonal -(w_j^2 + w_k^2), a sum of
// squares (no cancellation, and no |w|^2 needed).  A quarter faster than the same sum through
// Eigen temporaries.
template <class S, class Out>
LIEKIT_ALWAYS_INLINE void rotation_series_to(const Vector3<S>& w, const S& alpha, const S& beta,
                                             const S& gamma, Out&& M) {
  const S gx = gamma * w(0), gy = gamma * w(1), gz = gamma * w(2);
  const S gxx = gx * w(0), gyy = gy * w(1), gzz = gz * w(2);
  const S gxy = gx * w(1), gxz = gx * w(2), gyz = gy * w(2);
  const S bx = beta * w(0), by = beta * w(1), bz = beta * w(2);
  // column by column, the storage order
  M(0, 0) = alpha - (gyy + gzz), M(1, 0) = gxy + bz, M(2, 0) = gxz - by;
  M(0, 1) = gxy - bz, M(1, 1) = alpha - (gxx + gzz), M(2, 1) = gyz + bx;
  M(0, 2) = gxz + by, M(1, 2) = gyz - bx, M(2, 2) = alpha - (gxx + gyy);
}
template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> rotation_series(const Vector3<S>& w, const S& alpha, const S& beta,
                                                const S& gamma) {
  Matrix3<S> M;
  rotation_series_to(w, alpha, beta, gamma, M);
  return M;
}

// exp on S3: (sin(theta/2) w/theta, cos(theta/2)) in (x, y, z, w) order (11.27).
template <class S>
LIEKIT_ALWAYS_INLINE Eigen::Matrix<S, 4, 1> quaternion_exp(const Vector3<S>& w,
                                                           const RotationCoeffs<S>& k) {
  return Eigen::Matrix<S, 4, 1>(k.half_sin_over * w(0), k.half_sin_over * w(1),
                                k.half_sin_over * w(2), k.half_cos);
}

// Groups that store a unit quaternion in their last four coefficients (SE3, SE_K(3)): q and -q
// store the same element.  qw >= 0 is the canonical one (what Ceres sees); two coefficient
// vectors are close when they are with either sign of the second's quaternion.
template <class Coeffs>
void canonicalize_quaternion_tail(Coeffs& x) {
  if (x(x.size() - 1) < typename Coeffs::Scalar(0)) x.template tail<4>() = -x.template tail<4>();
}
template <class X, class Y, class Real>
bool is_approx_either_quaternion_sign(const X& x, const Y& y, const Real& tol) {
  using S = typename X::Scalar;
  typename Y::PlainObject flipped = y;
  flipped.template tail<4>() = -flipped.template tail<4>();
  return x.isApprox(y, S(tol)) || x.isApprox(flipped, S(tol));
}

// hat(u) M column by column, u x M.col(j): two thirds of the multiplications of the product.
template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> skew_times(const Vector3<S>& u, const Matrix3<S>& M) {
  Matrix3<S> P;
  for (int j = 0; j < 3; ++j) P.col(j) = u.cross(M.col(j));
  return P;
}

// R(q) p for a unit quaternion stored (x, y, z, w):  p + w t + u x t,  t = 2 u x p (u the
// vector part).  Written on the loaded scalars: faster than Eigen's operator* through a Map,
// whose unaligned quaternion loads the compiler does not fold.
template <class Q>
LIEKIT_ALWAYS_INLINE Vector3<typename Q::Scalar> quaternion_rotate(
    const Eigen::MatrixBase<Q>& q, const Vector3<typename Q::Scalar>& p) {
  using S = typename Q::Scalar;
  const Vector3<S> u(q(0), q(1), q(2));
  const Vector3<S> t = S(2) * u.cross(p);
  return p + q(3) * t + u.cross(t);
}

template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> rotation_exp(const Vector3<S>& w, const RotationCoeffs<S>& k) {
  return rotation_series(w, S(1), k.a, k.b);
}
template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> rotation_dr_exp(const Vector3<S>& w, const RotationCoeffs<S>& k) {
  return rotation_series(w, S(1), S(-k.b), k.c);
}
template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> rotation_dr_expinv(const Vector3<S>& w,
                                                   const RotationCoeffs<S>& k) {
  return rotation_series(w, S(1), S(0.5), k.cotc());
}

// Q(v, w) of SE3's left Jacobian [Jl Q; 0 Jl] (Barfoot, State Estimation for Robotics, 2017,
// (7.86)), shared by every group with a translation beside an SO3 rotation (SE3 once, an
// extended pose once per vector).  Its products of skew matrices expanded through
// hat(a) hat(b) = b a^T - (a . b) I, s = w . v:
//   Q = c (v w^T + w v^T) - 2 c3 s w w^T + 2 s (c3 theta^2 - c) I
//       + hat((1/2 - c2 theta^2) v + (2 c2 - c) s w)
// with c2 = cosc4(), c3 = se3_q3() (no product of matrices; checked against the series (5.31)
// in tests/test_accuracy.cpp).
template <class S>
LIEKIT_ALWAYS_INLINE Matrix3<S> rotation_q(const Vector3<S>& v, const Vector3<S>& w,
                                           const RotationCoeffs<S>& k) {
  const S s = w.dot(v), c2 = k.cosc4(), c3 = k.se3_q3();
  Matrix3<S> M =
      k.c * (v * w.transpose() + w * v.transpose()) - (S(2) * c3 * s) * (w * w.transpose());
  M.diagonal().array() += S(2) * s * (c3 * k.t - k.c);
  return M + skew((S(0.5) - c2 * k.t) * v + ((S(2) * c2 - k.c) * s) * w);
}

// The rotation vector of a rotation matrix, accurate over [0, pi] (reference notes 11.11,
// made robust), from s = vee(R - R^T)/2 = sin(theta) n and c = (tr R - 1)/2.  While
// cos(theta) > -0.9 (|s| > 0.43, so s keeps its relative precision to 2.3 eps): the axis from
// s and the angle from the half-angle tangent, theta = 2 atan(|s| / (1 + c)) (1 + c > 0.1
// there; glibc's atan costs half its atan2), as pi - 2 atan((1 + c) / |s|) past pi/2 (c < 0),
// so that atan's argument stays in [0, 1].  Beyond, up to and at pi: the angle from
// atan2(|s|, c), the axis from the symmetric part (R + R^T)/2 - c I = (1 - c) n n^T.
// half_cot, when given, receives (theta/2) cot(theta/2) from the same trigonometry (for
// dr_expinv; 1 where cotc() takes its series): (theta/2) (1 + c) / |s| = atan(u)/u with
// u = |s| / (1 + c), beyond (theta/2) |s| / (1 - c); neither cancels.
template <class S>
LIEKIT_ALWAYS_INLINE Vector3<S> rotation_log(const Matrix3<S>& R, S* half_cot = nullptr) {
  using std::atan;
  using std::atan2;
  using std::sqrt;
  const Vector3<S> s(S(0.5) * (R(2, 1) - R(1, 2)), S(0.5) * (R(0, 2) - R(2, 0)),
                     S(0.5) * (R(1, 0) - R(0, 1)));
  const S c = S(0.5) * (R.trace() - S(1));
  const S s2 = s.squaredNorm();
  if (c > S(-0.9)) {
    // theta / sin(theta) = asin(|s|)/|s| near the identity (c > 0 there), smooth at it
    if (s2 < S(kInverseTrigLimit<S>) && c > S(0)) {
      if (half_cot) *half_cot = S(1);
      return horner(s2, kAsinc) * s;
    }
    // No division waits for atan: 1 / (1 + c) needs the trace alone and 1 / |s| overlaps
    // atan.  atan's argument stays in [0, 1], where glibc's is quickest: tan(theta/2) while
    // c >= 0, cot(theta/2) = (1 + c) / |s| beyond, with theta/2 = pi/2 - atan(cot(theta/2))
    // (above pi/4 there: no cancellation).  1 ulp more than the quotients.
    const S inv_1c = S(1) / (S(1) + c);
    const S sn = sqrt(s2);
    const S inv_sn = S(1) / sn;
    const bool past_half_pi = c < S(0);  // one atan call, its argument and result selected
    const S a = atan(past_half_pi ? (S(1) + c) * inv_sn : sn * inv_1c);
    const S half_theta = past_half_pi ? S(std::numbers::pi / 2) - a : a;
    if (half_cot) *half_cot = half_theta * (S(1) + c) * inv_sn;
    return (S(2) * half_theta * inv_sn) * s;
  }
  const S sn = sqrt(s2);
  const S theta = atan2(sn, c);
  const S one_minus_c = S(1) - c;
  if (half_cot) *half_cot = S(0.5) * theta * sn / one_minus_c;
  Vector3<S> diag((R(0, 0) - c) / one_minus_c, (R(1, 1) - c) / one_minus_c,
                  (R(2, 2) - c) / one_minus_c);  // n_i^2
  int i = 0;
  if (diag(1) > diag(i)) i = 1;
  if (diag(2) > diag(i)) i = 2;
  const int j = (i + 1) % 3;
  const int l = (i + 2) % 3;
  Vector3<S> n;
  n(i) = sqrt(diag(i));
  // off-diagonal symmetric entries are (1 - c) n_i n_j
  n(j) = S(0.5) * (R(i, j) + R(j, i)) / (one_minus_c * n(i));
  n(l) = S(0.5) * (R(i, l) + R(l, i)) / (one_minus_c * n(i));
  if (n.dot(s) < S(0)) n = -n;
  return theta * n;
}

}  // namespace liekit::detail

// Coefficients of the Galilean group SGal(3) (sgal3.hpp) beyond the rotation ones of
// numerics.hpp and rotation.hpp.  With W = hat(w), theta^2 = t and RotationCoeffs b, c, cosc4():
//   N(w)     = sum_k W^k / (k+2)!   = I/2 + c W + cosc4 W^2          (the time block of exp)
//   N(-w)    = I/2 - c W + cosc4 W^2
//   R^T N(w) = sum_k (k+1) (-W)^k / (k+2)! = I/2 - (b - c) W + (c - cosc4) W^2
//   D(v, w)  = d(N(w) v)/dw, the only new derivative of dr_exp; it needs the derivatives in t of
//              c and cosc4: dc/dt = -se3_q3() and e = d cosc4/dt (below).
// b - c -> 1/3 and c - cosc4 -> 1/8 at 0, and neither difference cancels on [0, pi]
// (they are the sums of positive series written out in the function comments).
#pragma once

#include <array>

#include "numerics.hpp"
#include "rotation.hpp"

namespace liekit::detail {

// e(t) = d/dt (t/2 + cos theta - 1)/t^2 = (4 b - a - 1) / (2 t^2)
//      = sum_{j>=0} (-1)^(j+1) (j+1) t^j / (2j+6)!                 (e(0) = -1/720)
// The closed form cancels as 2160 eps / t^2 relative (its numerator is -t^2/360 + O(t^3) from
// terms of order 1), 1.1e-15 at t = 16; the 15-term polynomial truncates below 5e-19 relative
// there (mpmath, 50 digits), so it covers the whole principal range theta <= pi and the closed
// form serves theta > 4 only.
inline constexpr auto kCosc4Derivative =
    series<15>([](int j) { return sign_of_power(j + 1) * (j + 1.0) / factorial(2 * j + 6); });
template <class S>
inline constexpr double kCosc4DerivativeLimit = per_type<S>(16.0, 16.0);

// The thresholds of this header, in the shape of numerics.hpp's kAngleThresholds (on theta^2),
// for the tests that sample both sides of each.
template <class S>
inline constexpr std::array<Threshold, 1> kGalileanThresholds = {{
    {"d/dt (x^2/2 + cos x - 1)/x^4", kCosc4DerivativeLimit<S>},
}};

template <class S>
S cosc4_derivative(const RotationCoeffs<S>& k) {
  if (k.t < S(kCosc4DerivativeLimit<S>)) return horner(k.t, kCosc4Derivative);
  return (S(4) * k.b - k.a - S(1)) / (S(2) * k.t * k.t);
}

// N(w) = I/2 + c W + cosc4 W^2 (its sign-flipped twin N(-w) is the same call with -w).
template <class S>
Matrix3<S> galilean_n(const Vector3<S>& w, const RotationCoeffs<S>& k) {
  return rotation_series(w, S(0.5), k.c, k.cosc4());
}

// R^T N(w) = I/2 - (b - c) W + (c - cosc4) W^2: b - c = sum (-1)^m t^m (2m+2)/(2m+3)! and
// c - cosc4 = sum (-1)^m t^m (2m+3)/(2m+4)!, each a difference of accurate coefficients that is
// at least half of the larger one on [0, pi]: no cancellation, no branch of its own.
template <class S>
Matrix3<S> galilean_rt_n(const Vector3<S>& w, const RotationCoeffs<S>& k) {
  return rotation_series(w, S(0.5), S(k.c - k.b), S(k.c - k.cosc4()));
}

// D(v, w) = d(N(w) v)/dw for N(w) v = v/2 + c (w x v) + cosc4 (w x (w x v)):
//   D = -c hat(v) + 2 c' (w x v) w^T + cosc4 ((w . v) I + w v^T - 2 v w^T)
//       + 2 e (w x (w x v)) w^T,      c' = dc/dt = -se3_q3(), e = cosc4_derivative().
template <class S>
Matrix3<S> galilean_dn(const Vector3<S>& v, const Vector3<S>& w, const RotationCoeffs<S>& k) {
  const S d4 = k.cosc4(), dc = -k.se3_q3(), e = cosc4_derivative(k);
  const Vector3<S> wxv = w.cross(v);
  const Vector3<S> wxwxv = w.cross(wxv);
  Matrix3<S> D = -k.c * skew(v) + d4 * (w * v.transpose() - S(2) * v * w.transpose()) +
                 (S(2) * dc * wxv + S(2) * e * wxwxv) * w.transpose();
  D.diagonal().array() += d4 * w.dot(v);
  return D;
}

}  // namespace liekit::detail

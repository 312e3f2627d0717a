// Geometric PD tracking for second-order systems on a group (reference notes 15.1).
//
//   plant        d^r X = v,  dv/dt = u                                              (15.1)
//   reference    X_d(t) with body velocity v_d = d^r X_d and its derivative a_d = dv_d/dt
//                (what a liekit spline returns from eval(t, &vel, &acc))
//   errors       e_X = X_d (-) X = log(X^-1 X_d),   e_v = Ad_exp(e_X) v_d - v          (15.2)
//   input        u = [e_v, Ad_exp(e_X) v_d] + Ad_exp(e_X) a_d + dl_expinv(e_X)^T K_p e_X
//                    + K_d e_v                                                      (15.6)
//
// With this u the error system is  de_X/dt = dl_expinv(e_X) e_v,  de_v/dt = -dl_expinv^T K_p e_X
// - K_d e_v.  The notes write k_p (dl_exp e_X)^-T e_X for a scalar gain; with a matrix gain the
// transpose must sit outside K_p so that V = e_X.K_p e_X / 2 + |e_v|^2 / 2 + c <e_v, e_X> (15.7)
// keeps the cancellation of its cross terms; for K_p = k_p I the two agree.
//
// Throttling.  The eigenvalues of dl_expinv(e) have real parts (l/2) cot(l/2) (15.8), which fall
// to 0 as an angle l of e nears pi: the P term then fades and convergence crawls.  As the notes
// advise, the angular part of e_X is limited to max_angle (pi/2 by default) in the P term, by
// scaling the whole error of that group part (its direction is kept).  The angular part is the
// block the group's kernel declares as its `rotation` (the last three coordinates of SE3, none
// for Rn), part by part in a Bundle.
//
// Gain condition (15.10), corrected.  For scalar gains (15.9) bounds dV/dt by minus the quadratic
// form of  M = [c k_p (1 - eps), -c k_d / 2; -c k_d / 2, k_d - c]  in (|e_X|, |e_v|), where
// eps = lambda_max(dl_expinv(e_X)^T - I) over the region of interest (0 on SO3 and SO2, where
// dl_expinv(e)^T e = e).  M is positive semidefinite iff both diagonal entries and det M are
// >= 0:  c k_p (1 - eps) >= 0,  k_d - c >= 0  and  c k_p (1 - eps)(k_d - c) - c^2 k_d^2 / 4 >= 0.
// The notes' (15.10) asks for the trace and for c k_p (1 - eps) - c^2 k_d^2 / 4 >= 0, which is the
// determinant only when k_d - c = 1.  V itself is positive definite iff k_p - c^2 > 0 (15.7).
// (15.9) also takes c <e_v, dl_expinv(e_X) e_v> <= c |e_v|^2, which holds on SO2 and SO3
// (dl_expinv normal, its symmetric part <= I) but not on SE2 and SE3, where the symmetric part
// exceeds I by some mu growing with the translation error: k_d - c (1 + mu) is the corner there.
// Both, and the throttle's effect, are exercised by tests/test_pd_control.cpp.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "../bundle.hpp"
#include "../lie_group_base.hpp"

namespace liekit::control {

namespace detail {

// Scales e so that its angular part has norm at most max_angle (part by part in a Bundle).
template <class G, class V, class S>
void throttle_angle(V&& e, const S& max_angle) {
  using Kernel = typename G::Kernel;
  if constexpr (is_bundle_v<G>) {
    Kernel::for_each_part([&](auto i) {
      using Part = typename Kernel::template Part<i()>;
      throttle_angle<Part>(e.template segment<Part::Dof>(Kernel::dof_offset[i()]), max_angle);
    });
  } else if constexpr (Kernel::rotation.size > 0) {
    constexpr TangentBlock r = Kernel::rotation;
    using std::sqrt;
    const S angle = sqrt(e.template segment<r.size>(r.offset).squaredNorm());
    if (angle > max_angle) e *= max_angle / angle;
  }
}

}  // namespace detail

// The state of a second-order system, a reference sample, and the errors of (15.2).
template <class G>
struct PdReference {
  G x;
  typename G::Tangent v, a;  // body velocity d^r X_d and its time derivative
};
template <class G>
struct PdErrors {
  typename G::Tangent e_x, e_v;
};

template <class G>
class GeometricPd {
 public:
  using Scalar = typename G::Scalar;
  using Tangent = typename G::Tangent;
  using Gain = typename G::Jacobian;

  GeometricPd(const Gain& kp, const Gain& kd) : kp_(kp), kd_(kd) {}
  GeometricPd(const Scalar& kp, const Scalar& kd)
      : kp_(kp * Gain::Identity()), kd_(kd * Gain::Identity()) {}

  // The angular error the P term sees is limited to this (pi/2 as the notes advise; infinity
  // turns the throttle off).
  GeometricPd& max_angle(const Scalar& angle) {
    max_angle_ = angle;
    return *this;
  }

  // The errors (15.2) of the state (x, v) against the reference.
  static PdErrors<G> errors(const G& x, const Tangent& v, const PdReference<G>& ref) {
    PdErrors<G> e;
    const G d = x.inverse() * ref.x;  // = exp(e_X)
    e.e_x = d.log();
    e.e_v = d.Ad() * ref.v - v;
    return e;
  }

  // The input u for the state (x, v).
  Tangent operator()(const G& x, const Tangent& v, const PdReference<G>& ref,
                     PdErrors<G>* out = nullptr) const {
    const G d = x.inverse() * ref.x;  // = exp(e_X)
    const Tangent e_x = d.log();
    const typename G::Jacobian Ad = d.Ad();
    const Tangent v_d = Ad * ref.v;
    const Tangent e_v = v_d - v;
    Tangent e_p = e_x;
    detail::throttle_angle<G>(e_p, max_angle_);
    if (out) *out = {e_x, e_v};
    return G::bracket(e_v, v_d) + Ad * ref.a + G::dl_expinv(e_p).transpose() * (kp_ * e_p) +
           kd_ * e_v;
  }

  const Gain& kp() const { return kp_; }
  const Gain& kd() const { return kd_; }

 private:
  Gain kp_, kd_;
  Scalar max_angle_ = Scalar(std::numbers::pi / 2);
};

// The Lyapunov candidate (15.7) for scalar gains: k_p |e_X|^2 / 2 + |e_v|^2 / 2 + c <e_v, e_X>.
template <class Tangent, class S>
S pd_lyapunov(const Tangent& e_x, const Tangent& e_v, const S& kp, const S& c) {
  return S(0.5) * kp * e_x.squaredNorm() + S(0.5) * e_v.squaredNorm() + c * e_v.dot(e_x);
}

// The conditions under which (15.9) makes V decrease: V positive definite (k_p > c^2) and the
// matrix of (15.9) positive semidefinite (the corrected (15.10) of the header).
inline bool pd_gains_stable(double kp, double kd, double c, double eps = 0) {
  const double a = c * kp * (1 - eps), b = c * kd / 2, d = kd - c;
  return c > 0 && kp - c * c > 0 && a >= 0 && d >= 0 && a * d - b * b >= 0;
}

}  // namespace liekit::control

// Robust losses for residual blocks: a block r with a loss rho costs 0.5 rho(|r|^2) instead of
// 0.5 |r|^2 (rho(s) = s near 0, growing slower for large s, so outliers weigh less).
//
//   int k = add_relative_pose(problem, a, b, z, L);
//   problem.set_loss(k, std::make_shared<liekit::optim::HuberLoss>(1.0));
//
// The solvers see a plain least-squares block: r is replaced by r~ = sqrt(rho(s) / s) r, whose
// squared norm is rho(s) exactly, with its exact Jacobian
//     J~ = w J + 2 w'(s) r (r^T J),   w = sqrt(rho(s) / s).
// So the cost, the gradient and the minimizers are those of the robust problem, and both
// solvers (and the covariance) need no change; the Gauss-Newton model J~^T J~ stays positive
// semi-definite.  (Ceres instead keeps r and applies Triggs' second-order correction to J; both
// have the same objective and stationary points.)
#pragma once

#include <cmath>

#include "../detail/checks.hpp"

namespace liekit::optim {

class Loss {
 public:
  virtual ~Loss() = default;
  // rho(s), rho'(s), rho''(s) for s = |r|^2 >= 0 (as Ceres' LossFunction::Evaluate).
  virtual void evaluate(double s, double rho[3]) const = 0;
};

// rho(s) = s for s <= delta^2, 2 delta sqrt(s) - delta^2 beyond: quadratic inside, linear in |r|
// outside.
class HuberLoss final : public Loss {
 public:
  explicit HuberLoss(double delta) : delta_(delta) {
    liekit::detail::require(delta > 0 && std::isfinite(delta), "HuberLoss",
                            "delta must be finite and > 0, got ", delta);
  }
  void evaluate(double s, double rho[3]) const override {
    const double d2 = delta_ * delta_;
    if (s <= d2) {
      rho[0] = s;
      rho[1] = 1;
      rho[2] = 0;
    } else {
      const double r = std::sqrt(s);
      rho[0] = 2 * delta_ * r - d2;
      rho[1] = delta_ / r;
      rho[2] = -0.5 * rho[1] / s;
    }
  }

 private:
  double delta_;
};

// rho(s) = c^2 log(1 + s / c^2).
class CauchyLoss final : public Loss {
 public:
  explicit CauchyLoss(double c) : c2_(c * c) {
    liekit::detail::require(c > 0 && std::isfinite(c), "CauchyLoss",
                            "c must be finite and > 0, got ", c);
  }
  void evaluate(double s, double rho[3]) const override {
    const double u = s / c2_;
    const double inv = 1 / (1 + u);
    rho[0] = c2_ * std::log1p(u);
    rho[1] = inv;
    rho[2] = -inv * inv / c2_;
  }

 private:
  double c2_;
};

namespace detail {

// w = sqrt(rho(s)/s) and dw/ds, the factors of r~ = w r (see the top of the file).  The
// cancellation in (rho' s - rho) / s^2 costs at most ~eps/s in dw, which the product with s in
// J~ brings back to rounding level; only s ~ 0, where s^2 would underflow, takes the limits
// w = sqrt(rho'(0)), dw = rho''(0) / (4 w).
inline void weight(const Loss& loss, double s, double& w, double& dw) {
  double rho[3];
  loss.evaluate(s, rho);
  if (!(s > 1e-150)) {
    w = std::sqrt(rho[1]);
    dw = 0.25 * rho[2] / w;
    return;
  }
  w = std::sqrt(rho[0] / s);
  dw = (rho[1] * s - rho[0]) / (s * s) / (2 * w);
}

}  // namespace detail

}  // namespace liekit::optim

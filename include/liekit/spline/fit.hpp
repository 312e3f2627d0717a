// Least-squares fit of a uniform B-spline on a group to timestamped samples of the group (and of
// its body velocity), solved by the sparse Levenberg-Marquardt of liekit/optim (the normal
// equations are banded: a sample reads K + 1 consecutive control points).
//
//   minimize  sum_s |log(z_s^-1 x(t_s))|^2 / sigma_x^2  +  sum_v |vel(t_v) - w_v|^2 / sigma_v^2
//             + smoothness * sum_segments dt |acc(t_mid)|^2
//
// A sample that carries its own information matrix Omega (the inverse covariance of its tangent
// error, e.g. a pose graph's marginal) is weighted by r^T Omega r instead of |r|^2 / sigma^2.
//
// The last term is a midpoint rule for smoothness * int |acc|^2 dt; it also regularizes segments
// without samples.  The control points start at the samples nearest to their Greville abscissae
// (tau_{i+1} + ... + tau_{i+K}) / K, a start from which LM converges for samples that move less
// than pi per K segments.  Residual Jacobians are the analytic ones of BSpline::eval_segment.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "../detail/checks.hpp"
#include "../optim/lm_sparse.hpp"
#include "bspline.hpp"

namespace liekit::spline {

template <LieGroupType G>
struct Sample {
  double t = 0;
  G value;
  // Of the tangent error log(value^-1 x(t)); symmetric positive definite.  Unset: the options'
  // value_sigma for every coordinate.
  std::optional<typename G::Jacobian> information = std::nullopt;
};

template <LieGroupType G>
struct VelocitySample {
  double t = 0;
  typename G::Tangent velocity;  // body frame, as BSpline::eval returns it
  std::optional<typename G::Jacobian> information = std::nullopt;  // unset: velocity_sigma
};

struct FitOptions {
  double value_sigma = 1.0;     // of each tangent coordinate of log(z^-1 x(t))
  double velocity_sigma = 1.0;  // of each coordinate of a velocity sample
  double smoothness = 0.0;      // weight of int |acc|^2 dt (0: none)
  optim::SparseOptions solver = [] {
    optim::SparseOptions o;
    o.ftol = 1e-12;
    o.gtol = 1e-12;
    o.xtol = 1e-12;
    return o;
  }();
};

template <int K, LieGroupType G>
struct FitResult {
  BSpline<K, G> spline;
  optim::SparseSummary summary;
};

namespace detail {

// One residual over the K + 1 control points of a segment: what = 0 value L log(z^-1 x(t)),
// 1 velocity L (vel(t) - w), 2 acceleration L acc(t), with L^T L the information.
template <int K, class G>
class SegmentResidual final : public optim::ResidualFunction {
  using Tangent = typename G::Tangent;
  using Jacobian = typename G::Jacobian;

 public:
  SegmentResidual(int what, double u, double dt, const G& z, const Tangent& w, const Jacobian& L)
      : ResidualFunction(G::Dof, std::vector<int>(K + 1, G::Dof)),
        what_(what),
        u_(u),
        dt_(dt),
        z_inv_(z.inverse()),
        w_(w),
        L_(L) {}

  bool evaluate(const double* const* x, double* r, double* const* J) const override {
    std::array<G, K + 1> ctrl;
    for (int a = 0; a <= K; ++a) ctrl[a] = Eigen::Map<const G>(x[a]);
    bool want = false;
    for (int a = 0; a <= K; ++a) want = want || J[a] != nullptr;
    typename BSpline<K, G>::Jacobians jac;
    Tangent vel, acc;
    const G xt = BSpline<K, G>::eval_segment(ctrl, u_, dt_, what_ >= 1 ? &vel : nullptr,
                                             what_ == 2 ? &acc : nullptr, want ? &jac : nullptr);
    Eigen::Map<Tangent> res(r);
    Jacobian dlog;
    if (what_ == 0) {
      res = L_ * (z_inv_ * xt).log(want ? &dlog : nullptr);
    } else {
      res = L_ * (what_ == 1 ? Tangent(vel - w_) : acc);
    }
    if (want && what_ == 0) dlog = L_ * dlog;
    if (!want) return true;
    for (int a = 0; a <= K; ++a) {
      if (J[a] == nullptr) continue;
      Eigen::Map<optim::JacobianBlock<G::Dof, G::Dof>> out(J[a]);
      out.noalias() = what_ == 0   ? Jacobian(dlog * jac.value[a])
                      : what_ == 1 ? Jacobian(L_ * jac.vel[a])
                                   : Jacobian(L_ * jac.acc[a]);
    }
    return true;
  }

 private:
  int what_;
  double u_, dt_;
  G z_inv_;
  Tangent w_;
  Jacobian L_;
};

// L with L^T L = information (upper Cholesky factor), or I / sigma without one.  Throws, naming
// the sample, for an information matrix that is not symmetric positive definite.
template <class Jacobian>
Jacobian whitening(const std::optional<Jacobian>& information, double sigma, const char* what,
                   std::size_t k) {
  if (!information) return Jacobian::Identity() / sigma;
  const Jacobian& omega = *information;
  const double scale = omega.cwiseAbs().maxCoeff();
  const bool symmetric =
      omega.allFinite() && (omega - omega.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
  Eigen::LLT<Jacobian> llt(omega);
  liekit::detail::require(symmetric && scale > 0 && llt.info() == Eigen::Success,
                          "spline::fit_bspline", what, " ", k,
                          ": the information matrix is not symmetric positive definite");
  return llt.matrixU();
}

// The uniform knots of a fit: n control points, segment s on [t0 + s dt, t0 + (s + 1) dt].
template <int K>
struct UniformGrid {
  double t0, dt;
  int n;

  double t_end() const { return t0 + (n - K) * dt; }
  // The segment and u of t (the last segment holds t_end).
  int locate(double t, double& u) const {
    const int s = std::min(static_cast<int>(std::floor((t - t0) / dt)), n - K - 1);
    u = (t - t0) / dt - s;
    return s;
  }
};

template <int K, class G>
void check_fit_input(const std::vector<Sample<G>>& samples,
                     const std::vector<VelocitySample<G>>& velocities, const UniformGrid<K>& grid,
                     const FitOptions& options) {
  using liekit::detail::require;
  constexpr const char* where = "spline::fit_bspline";
  const double t0 = grid.t0, dt = grid.dt, t_end = grid.t_end();
  require(grid.n > K && std::isfinite(t0) && dt > 0 && std::isfinite(dt), where,
          "needs more than K = ", K, " control points, finite t0 and dt > 0, got ", grid.n,
          " control points, t0 = ", t0, ", dt = ", dt);
  require(!samples.empty(), where, "no samples");
  require(options.value_sigma > 0 && options.velocity_sigma > 0 && options.smoothness >= 0, where,
          "sigmas must be > 0 and smoothness >= 0, got value_sigma = ", options.value_sigma,
          ", velocity_sigma = ", options.velocity_sigma, ", smoothness = ", options.smoothness);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    require(samples[k].t >= t0 && samples[k].t <= t_end, where, "sample ", k,
            " at t = ", samples[k].t, " is outside [", t0, ", ", t_end, "]");
  }
  for (std::size_t k = 0; k < velocities.size(); ++k) {
    require(velocities[k].t >= t0 && velocities[k].t <= t_end, where, "velocity sample ", k,
            " is outside [", t0, ", ", t_end, "]");
  }
}

// The start: the sample nearest to each Greville abscissa t0 + dt (i - (K - 1) / 2).
template <int K, class G, class SampleG>
std::vector<G> greville_start(const std::vector<Sample<SampleG>>& samples,
                              const UniformGrid<K>& grid) {
  std::vector<G> ctrl(static_cast<std::size_t>(grid.n));
  for (int i = 0; i < grid.n; ++i) {
    const double xi = grid.t0 + grid.dt * (i - 0.5 * (K - 1));
    std::size_t best = 0;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (std::abs(samples[k].t - xi) < std::abs(samples[best].t - xi)) best = k;
    }
    ctrl[static_cast<std::size_t>(i)] = samples[best].value;
  }
  return ctrl;
}

// One SegmentResidual per value and velocity sample and, with smoothness, one per segment at its
// midpoint; vars are the problem's indices of the control points.
template <int K, class G, class SampleG>
void add_fit_residuals(optim::Problem& problem, const std::vector<int>& vars,
                       const UniformGrid<K>& grid, const std::vector<Sample<SampleG>>& samples,
                       const std::vector<VelocitySample<SampleG>>& velocities,
                       const FitOptions& options) {
  using Residual = SegmentResidual<K, G>;
  const double dt = grid.dt;
  const auto window = [&](int s) {
    return std::vector<int>(vars.begin() + s, vars.begin() + s + K + 1);
  };
  const typename G::Tangent zero = G::Tangent::Zero();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    double u;
    const int s = grid.locate(samples[k].t, u);
    const auto L = whitening(samples[k].information, options.value_sigma, "sample", k);
    problem.add_residual(std::make_unique<Residual>(0, u, dt, G(samples[k].value), zero, L),
                         window(s));
  }
  for (std::size_t k = 0; k < velocities.size(); ++k) {
    double u;
    const int s = grid.locate(velocities[k].t, u);
    const auto L =
        whitening(velocities[k].information, options.velocity_sigma, "velocity sample", k);
    problem.add_residual(
        std::make_unique<Residual>(1, u, dt, G::Identity(), velocities[k].velocity, L), window(s));
  }
  if (options.smoothness > 0) {
    const typename G::Jacobian L = G::Jacobian::Identity() * std::sqrt(options.smoothness * dt);
    for (int s = 0; s < grid.n - K; ++s) {
      problem.add_residual(std::make_unique<Residual>(2, 0.5, dt, G::Identity(), zero, L),
                           window(s));
    }
  }
}

}  // namespace detail

// Fits BSpline<K, G>(t0, dt, n control points) to the samples (all in [t0, t0 + (n - K) dt]).
// Throws std::invalid_argument for bad sizes, times outside the interval, non-positive sigmas or an
// information matrix that is not symmetric positive definite (naming the sample).
template <int K, LieGroupType G_>
FitResult<K, typename G_::Group> fit_bspline(
    const std::vector<Sample<G_>>& samples, double t0, double dt, int num_control_points,
    const FitOptions& options = FitOptions(),
    const std::vector<VelocitySample<G_>>& velocities = {}) {
  using G = typename G_::Group;
  const detail::UniformGrid<K> grid{t0, dt, num_control_points};
  detail::check_fit_input(samples, velocities, grid, options);
  std::vector<G> ctrl = detail::greville_start<K, G>(samples, grid);
  optim::Problem problem;
  std::vector<int> vars;
  for (G& c : ctrl) vars.push_back(problem.add_variable(c).index);
  detail::add_fit_residuals<K, G>(problem, vars, grid, samples, velocities, options);
  optim::SparseSummary summary = optim::solve_sparse(problem, options.solver);
  return {BSpline<K, G>(t0, dt, ctrl), std::move(summary)};
}

}  // namespace liekit::spline

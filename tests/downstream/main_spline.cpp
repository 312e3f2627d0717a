// Downstream smoke test of the spline component: fit a cubic SO3 B-spline to samples of a
// known one with an installed liekit and check that the fit reproduces it.
#include <cmath>
#include <cstdio>
#include <liekit/liekit.hpp>
#include <liekit/spline.hpp>
#include <vector>

int main() {
  using liekit::SO3d;
  std::vector<SO3d> ctrl;
  for (int i = 0; i < 8; ++i) ctrl.push_back(SO3d::exp(Eigen::Vector3d(0.3 * i, 0.1 * i, -0.2)));
  const liekit::spline::BSpline<3, SO3d> truth(0.0, 1.0, ctrl);
  std::vector<liekit::spline::Sample<SO3d>> samples;
  for (double t = truth.t_min(); t <= truth.t_max(); t += 0.1) samples.push_back({t, truth(t)});
  const auto fit = liekit::spline::fit_bspline<3>(samples, 0.0, 1.0, static_cast<int>(ctrl.size()));
  double err = 0.0;
  for (const auto& s : samples) err = std::max(err, fit.spline(s.t).rminus(s.value).norm());
  if (!(err < 1e-6)) {
    std::fprintf(stderr, "downstream spline FAILED: error %g\n", err);
    return 1;
  }
  std::printf("downstream ok: spline fit error %.1e\n", err);
  return 0;
}

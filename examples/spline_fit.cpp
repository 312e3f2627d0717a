// Fits a cubic B-spline on SE3 to noisy samples of a known trajectory (a climbing, banking
// figure-eight) and reports the fit's position, rotation and body-velocity errors.
//
// Usage: spline_fit [output.csv]   (with a path, writes per time: truth, samples and fit
// positions, and the velocity error, for scripts/plot.py)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/spline.hpp"

namespace {

using liekit::SE3d;
using liekit::SO3d;
using Vec3 = Eigen::Vector3d;

// The true trajectory: position on a figure-eight, heading along the path, banked into turns.
SE3d truth(double t) {
  const double w = 2 * std::numbers::pi / 10.0;  // one figure-eight in 10 s
  const Vec3 p(4 * std::sin(w * t), 2 * std::sin(2 * w * t), 0.2 * t);
  const Vec3 dp(4 * w * std::cos(w * t), 4 * w * std::cos(2 * w * t), 0.2);
  const double yaw = std::atan2(dp.y(), dp.x()), roll = 0.3 * std::sin(2 * w * t);
  const SO3d R = SO3d::exp(Vec3(0, 0, yaw)) * SO3d::exp(Vec3(roll, 0, 0));
  return SE3d::from_parts(R, p);
}

// Body velocity of truth by a central difference of log(x(t - h)^-1 x(t + h)) (h^2 accurate).
SE3d::Tangent truth_velocity(double t) {
  const double h = 1e-5;
  return truth(t + h).rminus(truth(t - h)) / (2 * h);
}

}  // namespace

int main(int argc, char** argv) {
  const double t0 = 0.0, t1 = 10.0, dt = 0.5;
  const int n = static_cast<int>(std::round((t1 - t0) / dt)) + 3;  // cubic: n - 3 segments
  const double sigma_p = 0.05, sigma_r = 0.02;                     // metres, radians

  std::mt19937_64 urbg(7);
  std::normal_distribution<double> normal;
  std::vector<liekit::spline::Sample<SE3d>> samples;
  for (int k = 0; k <= 200; ++k) {
    const double t = t0 + k * (t1 - t0) / 200;  // every 0.05 s
    SE3d::Tangent e;
    for (int k = 0; k < 3; ++k) e(k) = sigma_p * normal(urbg);
    for (int k = 3; k < 6; ++k) e(k) = sigma_r * normal(urbg);
    samples.push_back({t, truth(t).rplus(e)});
  }

  liekit::spline::FitOptions options;
  options.value_sigma = sigma_p;  // one sigma for all coordinates: positions dominate
  options.smoothness = 1e-4;
  const auto fit = liekit::spline::fit_bspline<3>(samples, t0, dt, n, options);
  const auto& s = fit.spline;

  double pos = 0, rot = 0, vel = 0, pos_samples = 0;
  int count = 0;
  for (; count <= 1000; ++count) {
    const double t = t0 + count * (t1 - t0) / 1000;
    SE3d::Tangent v;
    const SE3d x = s.eval(t, &v);
    const SE3d y = truth(t);
    pos += (x.translation() - y.translation()).squaredNorm();
    rot += (y.so3().inverse() * x.so3()).log().squaredNorm();
    vel += (v - truth_velocity(t)).squaredNorm();
  }
  for (const auto& smp : samples) {
    pos_samples += (smp.value.translation() - truth(smp.t).translation()).squaredNorm();
  }
  std::printf(
      "fit of %zu noisy SE3 samples (sigma %.2f m, %.2f rad) by a cubic B-spline with %d "
      "control points: %s after %d iterations (%.1f ms)\n",
      samples.size(), sigma_p, sigma_r, n, liekit::optim::to_string(fit.summary.termination),
      fit.summary.iterations, 1e3 * fit.summary.elapsed_seconds);
  std::printf("rms error: samples %.4f m; fit %.4f m, %.4f rad, body velocity %.4f\n",
              std::sqrt(pos_samples / samples.size()), std::sqrt(pos / count),
              std::sqrt(rot / count), std::sqrt(vel / count));

  if (argc > 1) {
    std::ofstream csv(argv[1]);
    if (!csv) {
      std::cerr << "spline_fit: cannot write " << argv[1] << "\n";
      return 1;
    }
    csv << "t,truth_x,truth_y,truth_z,fit_x,fit_y,fit_z,sample_x,sample_y,sample_z,"
           "vel_error,rot_error\n";
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double t = samples[k].t;
      SE3d::Tangent v;
      const SE3d x = s.eval(t, &v);
      const Vec3 a = truth(t).translation(), b = x.translation(),
                 c = samples[k].value.translation();
      csv << t << ',' << a(0) << ',' << a(1) << ',' << a(2) << ',' << b(0) << ',' << b(1) << ','
          << b(2) << ',' << c(0) << ',' << c(1) << ',' << c(2) << ','
          << (v - truth_velocity(t)).norm() << ','
          << (truth(t).so3().inverse() * x.so3()).log().norm() << '\n';
    }
    std::printf("wrote %s\n", argv[1]);
  }
  const bool ok = fit.summary.converged() && std::sqrt(pos / count) < sigma_p;
  return ok ? 0 : 1;
}

// A tour of liekit on three small real tasks:
//  1. register two 3D point clouds (find the SE3 pose) by Gauss-Newton on the manifold,
//     using the analytic Jacobian of the group action;
//  2. average noisy orientation measurements on SO3 (the Karcher mean) and check that S3
//     gives the same rotation;
//  3. dead-reckon a unicycle on SE2 from body velocities and check it closes its circle.
// Exits non-zero if any task misses its stated accuracy, so the demo doubles as a check.
#include <cstdio>
#include <liekit/liekit.hpp>
#include <numbers>
#include <random>
#include <vector>

using liekit::S3d;
using liekit::SE2d;
using liekit::SE3d;
using liekit::SO3d;

namespace {

// Task 1: minimise sum |T p_i - q_i|^2 over T in SE3 with steps T <- T (+) delta.
bool register_point_clouds(std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 1e-3);
  const SE3d truth = SE3d::exp((SE3d::Tangent() << 0.5, -0.2, 0.3, 0.4, -1.1, 0.8).finished());
  std::vector<Eigen::Vector3d> p(200), q(200);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p[i] = Eigen::Vector3d::Random();
    q[i] = truth * p[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  SE3d T;  // start at the identity, about 85 degrees away
  std::printf("1. point-cloud registration on SE3 (200 points, noise 1 mm)\n");
  for (int iter = 0; iter < 10; ++iter) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    SE3d::Tangent g = SE3d::Tangent::Zero();
    double cost = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      SE3d::PointJacobian J;
      const Eigen::Vector3d r = T.act(p[i], &J) - q[i];
      H += J.transpose() * J;
      g += J.transpose() * r;
      cost += 0.5 * r.squaredNorm();
    }
    const SE3d::Tangent delta = -H.ldlt().solve(g);
    T += delta;
    std::printf("   iteration %d  cost %.3e  |step| %.2e\n", iter, cost, delta.norm());
    if (delta.norm() < 1e-12) break;
  }
  const double err = (T - truth).norm();
  std::printf("   distance to the true pose |T (-) T_true| = %.2e (expected ~1e-4 from noise)\n",
              err);
  return err < 1e-3;
}

// Task 2: Karcher mean: m <- m (+) mean_i (R_i (-) m) until the step vanishes.
bool average_rotations(std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.1);  // about 6 degrees per axis
  const SO3d truth = SO3d::Random(rng);
  std::vector<SO3d> samples;
  for (int i = 0; i < 1000; ++i) {
    samples.push_back(truth + SO3d::Tangent(noise(rng), noise(rng), noise(rng)));
  }
  SO3d mean = samples.front();
  S3d mean_q = samples.front().to_s3();
  for (int iter = 0; iter < 20; ++iter) {
    SO3d::Tangent step = SO3d::Tangent::Zero();
    S3d::Tangent step_q = S3d::Tangent::Zero();
    for (const SO3d& R : samples) {
      step += (R - mean) / double(samples.size());
      // the sample's quaternion closest to the mean (q and -q are the same rotation)
      S3d q = R.to_s3();
      if (q.coeffs().dot(mean_q.coeffs()) < 0) q.coeffs() = -q.coeffs();
      step_q += (q - mean_q) / double(samples.size());
    }
    mean += step;
    mean_q += step_q;
    if (step.norm() < 1e-14) break;
  }
  const double err = (mean - truth).norm();
  const double so3_vs_s3 = (SO3d::from_s3(mean_q) - mean).norm();
  std::printf("2. Karcher mean of 1000 noisy rotations on SO3\n");
  std::printf("   error %.2e rad (expected ~0.1/sqrt(1000) = 3e-3), SO3 vs S3 %.1e\n", err,
              so3_vs_s3);
  return err < 1.5e-2 && so3_vs_s3 < 1e-12;
}

// Task 3: a unicycle at 1 m/s turning at 2 pi / 10 rad/s closes its circle after 10 s.
bool dead_reckoning() {
  const double dt = 0.01, v = 1.0, w = 2 * std::numbers::pi / 10;
  SE2d pose;
  double max_radius = 0;
  for (int k = 0; k < 1000; ++k) {
    pose += SE2d::Tangent(v * dt, 0.0, w * dt);  // exact for constant body velocity
    max_radius = std::max(max_radius, pose.translation().norm());
  }
  const double closure = pose.log().norm();
  std::printf("3. unicycle dead reckoning on SE2 (1000 steps of exp)\n");
  std::printf("   closure error %.2e, widest point %.4f m (diameter v/w = %.4f m)\n", closure,
              max_radius, 2 * v / w);
  return closure < 1e-9 && std::abs(max_radius - 2 * v / w) < 1e-3;
}

}  // namespace

int main() {
  std::mt19937_64 rng(2026);
  const bool ok1 = register_point_clouds(rng);
  const bool ok2 = average_rotations(rng);
  const bool ok3 = dead_reckoning();
  const bool ok = ok1 && ok2 && ok3;
  std::printf("tour: %s\n", ok ? "all tasks met their accuracy" : "a task FAILED");
  return ok ? 0 : 1;
}

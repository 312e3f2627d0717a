// bench_spline_peers: see common.hpp.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "common.hpp"

namespace spline_peers {

// A random walk of rotations (steps of 0.5 rad per axis, standard deviation) and query times
// spread over the valid interval of a degree-K spline, from one seed.
const Inputs& inputs(int K) {
  static const auto make = [](int k) {
    Inputs in;
    std::mt19937_64 urbg(42);
    std::normal_distribution<double> normal;
    Eigen::Quaterniond q(normal(urbg), normal(urbg), normal(urbg), normal(urbg));
    q.normalize();
    for (int i = 0; i < kControlPoints; ++i) {
      in.ctrl.push_back(q.coeffs());
      Eigen::Vector3d a(normal(urbg), normal(urbg), normal(urbg));
      a *= 0.5;
      q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(a.norm(), a.normalized()))).normalized();
    }
    std::uniform_int_distribution<std::int64_t> ut(0, (kControlPoints - k) * kDtNs - 1);
    for (int s = 0; s < kSamples; ++s) {
      in.t_ns[s] = ut(urbg);
      for (int c = 0; c < 3; ++c) in.tangents[s](c) = normal(urbg);
    }
    return in;
  };
  static const Inputs k3 = make(3), k5 = make(5);
  return K == 3 ? k3 : k5;
}

namespace {

double max_diff(const Outputs& a, const Outputs& b) {
  double e = std::max({(a.value - b.value).cwiseAbs().maxCoeff(),
                       (a.vel - b.vel).cwiseAbs().maxCoeff() / (1 + b.vel.norm()),
                       (a.acc - b.acc).cwiseAbs().maxCoeff() / (1 + b.acc.norm())});
  const auto jac = [&e](const auto& x, const auto& y) {
    if (x.size() != y.size()) e = INFINITY;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
      e = std::max(e, (x[i] - y[i]).cwiseAbs().maxCoeff() / (1 + y[i].norm()));
  };
  jac(a.J_value, b.J_value);
  jac(a.J_vel, b.J_vel);
  jac(a.J_acc, b.J_acc);
  return e;
}

// Every liekit variant against basalt at every query time: the benchmarks time the same work.
// Relative to the size of each output (vel, acc and their Jacobians grow with 1/dt^2).
bool check() {
  constexpr double kTol = 1e-9;
  double worst = 0;
  for (int K : {3, 5}) {
    for (int s = 0; s < kSamples; ++s) {
      const Outputs ref = basalt_outputs(K, s);
      for (bool cached : {false, true}) {
        for (bool s3 : {false, true}) {
          const double e = max_diff(liekit_outputs(K, cached, s3, s), ref);
          worst = std::max(worst, e);
          if (!(e <= kTol)) {
            std::fprintf(stderr,
                         "bench_spline_peers: liekit %s %s differs from basalt by %.3g at K = %d, "
                         "sample %d\n",
                         s3 ? "S3" : "SO3", cached ? "cached" : "raw", e, K, s);
            return false;
          }
        }
      }
    }
  }
  std::fprintf(stderr,
               "bench_spline_peers: liekit (SO3, S3; raw, cached) and basalt agree to %.2g\n",
               worst);
  return true;
}

}  // namespace
}  // namespace spline_peers

int main(int argc, char** argv) {
  if (!spline_peers::check()) return 2;
  spline_peers::register_liekit();
  spline_peers::register_basalt();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// The inputs of bench_core and bench_peers: seeded, so runs and libraries see the same values.
//
// Tangents: the rotation part (the last 3 coordinates in space, the last 1 in the plane) has
// its angle uniform in [0, pi) about a uniform axis (sign +-1 in the plane); the translation
// part is uniform in [-1, 1].  Elements are exp of such tangents (xa, ya), built by each
// library's own exp; points are uniform in [-1, 1]^d.  Both sides of every small-angle branch
// are hit in proportion to the angle range they cover, in an unpredictable order.
#pragma once

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstddef>
#include <numbers>
#include <random>
#include <vector>

namespace liekit_bench {

constexpr std::size_t kN = 1024;  // a power of two: the index wraps with a mask

// Keeps every value alive (stores it to memory, as a caller would).  benchmark::DoNotOptimize's
// "memory" clobber also stops the compiler from hoisting loads of the inputs out of the loop.
template <class... T>
void keep(T&&... values) {
  (benchmark::DoNotOptimize(values), ...);
}

// The rotation block of a tangent: by default its tail (3 angles with points of R^3, else 1);
// groups with more after it (Sim3's sigma, SGal3's time) name theirs (Kernel::rotation).
template <int Dof, int PointDim>
inline constexpr int kDefaultRotDim = PointDim == 3 ? 3 : 1;

template <int Dof, int PointDim, int RotOffset = Dof - kDefaultRotDim<Dof, PointDim>,
          int RotDim = kDefaultRotDim<Dof, PointDim>>
struct Samples {
  using Tangent = Eigen::Matrix<double, Dof, 1>;
  using Point = Eigen::Matrix<double, PointDim, 1>;

  std::vector<Tangent> a, xa, ya;
  std::vector<Point> p;

  Samples() {
    std::mt19937_64 urbg(0x6c69656b6974ULL);  // one seed: S3 and SO3 share rotations
    std::uniform_real_distribution<double> unit(-1.0, 1.0), angle(0.0, std::numbers::pi);
    std::normal_distribution<double> normal;
    const auto tangent = [&] {
      Tangent t;
      for (int k = 0; k < Dof; ++k) {
        if (k < RotOffset || k >= RotOffset + RotDim) t(k) = unit(urbg);
      }
      Eigen::Matrix<double, RotDim, 1> axis;
      do {
        for (int k = 0; k < RotDim; ++k) axis(k) = normal(urbg);
      } while (axis.squaredNorm() < 1e-6);
      t.template segment<RotDim>(RotOffset) = angle(urbg) * axis.normalized();
      return t;
    };
    for (std::size_t k = 0; k < kN; ++k) {
      a.push_back(tangent());
      xa.push_back(tangent());
      ya.push_back(tangent());
      p.push_back(Point::NullaryExpr([&] { return unit(urbg); }));
    }
  }
};

template <int Dof, int PointDim, int RotOffset = Dof - kDefaultRotDim<Dof, PointDim>,
          int RotDim = kDefaultRotDim<Dof, PointDim>>
const Samples<Dof, PointDim, RotOffset, RotDim>& samples() {
  static const Samples<Dof, PointDim, RotOffset, RotDim> s;
  return s;
}

}  // namespace liekit_bench

// bench_peers: liekit and the peer libraries (Sophus, manif, smooth) on the same inputs, in one
// run.  Each library's translation unit describes each group by an adapter, a struct of static
// functions named after the operations; register_adapter() registers a benchmark
// "<group>/<op>/<library>" for every operation the adapter has, so a library is compared only
// on what it offers.  benchmarks/peer_ratios.py reads the run.
//
// The inputs are those of bench_core (bench_inputs.hpp): every library gets the same tangents,
// points and elements x = exp(a) built from the same tangents by its own exp, so the inputs
// agree to rounding.  The loop cycles through kN of them and keeps each result alive with
// benchmark::DoNotOptimize: throughput of independent calls, as in bench_core.
#pragma once

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "../bench_inputs.hpp"

namespace liekit_bench {

// The tangent and point sizes of the compared groups, by name, and where the rotation sits in
// the tangent (bench_inputs.hpp's Samples).
template <int Dof_, int PointDim_, int RotOffset_ = Dof_ - kDefaultRotDim<Dof_, PointDim_>,
          int RotDim_ = kDefaultRotDim<Dof_, PointDim_>>
struct Shape {
  static constexpr int Dof = Dof_, PointDim = PointDim_, RotOffset = RotOffset_, RotDim = RotDim_;
};
using ShapeSO2 = Shape<1, 2>;
using ShapeSO3 = Shape<3, 3>;
using ShapeSE2 = Shape<3, 2>;
using ShapeSE3 = Shape<6, 3>;
using ShapeSE23 = Shape<9, 3>;
using ShapeSim3 = Shape<7, 3, 3, 3>;
using ShapeRxSO3 = Shape<4, 3, 0, 3>;
using ShapeSGal3 = Shape<10, 3, 6, 3>;  // points of R^3: the peers' act (liekit's is on events)

// One library's inputs for one group, converted once from the shared samples.
template <class A>
struct AdapterInputs {
  using Group = typename A::Group;
  using Tangent = typename A::Tangent;
  using Point = Eigen::Matrix<double, A::Shape::PointDim, 1>;
  std::vector<Group> x, y;
  std::vector<Tangent> a;
  std::vector<Point> p;

  AdapterInputs() {
    using Sh = typename A::Shape;
    const auto& s = samples<Sh::Dof, Sh::PointDim, Sh::RotOffset, Sh::RotDim>();
    for (std::size_t k = 0; k < kN; ++k) {
      x.push_back(A::exp(A::tangent(s.xa[k])));
      y.push_back(A::exp(A::tangent(s.ya[k])));
      a.push_back(A::tangent(s.a[k]));
      p.push_back(s.p[k]);
    }
  }
};

// What an operation with Jacobians returns: filled in place (no copies of the matrices).
template <class R, class J1, class J2>
struct WithJacobians {
  R value;
  J1 J1_;
  J2 J2_;
};

template <class A, class Op>
void add_op(const std::string& group, const char* op, Op body) {
  const std::string name = group + "/" + op + "/" + A::library;
  benchmark::RegisterBenchmark(name.c_str(), [body](benchmark::State& state) {
    static const AdapterInputs<A> in;
    std::size_t i = 0;
    for (auto _ : state) {
      body(in, i);
      i = (i + 1) & (kN - 1);
    }
  });
}

// Registers every operation adapter A offers.  Jacobian outputs are the adapter's own
// locals, kept alive with the result.
template <class A>
void register_adapter(const std::string& group) {
  using In = AdapterInputs<A>;
  // clang-format off
  if constexpr (requires(const In& in) { A::exp(in.a[0]); })
    add_op<A>(group, "exp", [](const In& in, std::size_t i) { keep(A::exp(in.a[i])); });
  if constexpr (requires(const In& in) { A::log(in.x[0]); })
    add_op<A>(group, "log", [](const In& in, std::size_t i) { keep(A::log(in.x[i])); });
  if constexpr (requires(const In& in) { A::compose(in.x[0], in.y[0]); })
    add_op<A>(group, "compose", [](const In& in, std::size_t i) { keep(A::compose(in.x[i], in.y[i])); });
  if constexpr (requires(const In& in) { A::inverse(in.x[0]); })
    add_op<A>(group, "inverse", [](const In& in, std::size_t i) { keep(A::inverse(in.x[i])); });
  if constexpr (requires(const In& in) { A::act(in.x[0], in.p[0]); })
    add_op<A>(group, "act", [](const In& in, std::size_t i) { keep(A::act(in.x[i], in.p[i])); });
  if constexpr (requires(const In& in) { A::Ad(in.x[0]); })
    add_op<A>(group, "Ad", [](const In& in, std::size_t i) { keep(A::Ad(in.x[i])); });
  if constexpr (requires(const In& in) { A::dr_exp(in.a[0]); })
    add_op<A>(group, "dr_exp", [](const In& in, std::size_t i) { keep(A::dr_exp(in.a[i])); });
  if constexpr (requires(const In& in) { A::dr_expinv(in.a[0]); })
    add_op<A>(group, "dr_expinv", [](const In& in, std::size_t i) { keep(A::dr_expinv(in.a[i])); });
  if constexpr (requires(const In& in) { A::compose_jac(in.x[0], in.y[0]); })
    add_op<A>(group, "compose_jac", [](const In& in, std::size_t i) { keep(A::compose_jac(in.x[i], in.y[i])); });
  if constexpr (requires(const In& in) { A::act_jac(in.x[0], in.p[0]); })
    add_op<A>(group, "act_jac", [](const In& in, std::size_t i) { keep(A::act_jac(in.x[i], in.p[i])); });
  if constexpr (requires(const In& in) { A::rplus(in.x[0], in.a[0]); })
    add_op<A>(group, "rplus", [](const In& in, std::size_t i) { keep(A::rplus(in.x[i], in.a[i])); });
  if constexpr (requires(const In& in) { A::rplus_jac(in.x[0], in.a[0]); })
    add_op<A>(group, "rplus_jac", [](const In& in, std::size_t i) { keep(A::rplus_jac(in.x[i], in.a[i])); });
  if constexpr (requires(const In& in) { A::rminus(in.x[0], in.y[0]); })
    add_op<A>(group, "rminus", [](const In& in, std::size_t i) { keep(A::rminus(in.x[i], in.y[i])); });
  if constexpr (requires(const In& in) { A::rminus_jac(in.x[0], in.y[0]); })
    add_op<A>(group, "rminus_jac", [](const In& in, std::size_t i) { keep(A::rminus_jac(in.x[i], in.y[i])); });
  // clang-format on
}

void register_liekit();
void register_liekit_new();
void register_sophus();
void register_sophus_new();
void register_manif();
void register_manif_new();
void register_smooth();

}  // namespace liekit_bench

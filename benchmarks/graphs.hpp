// The synthetic SE3 pose graphs the pose-graph benchmarks share: 500 poses, 25 per lap, seed 3.
// Graph 0: a loop closure at every pose one lap back (974 residual blocks, more fill-in in the
// factorization); graph 1: closures at 20 % of the poses (593 blocks), closer to recorded data
// such as sphere2500, where the linear solver weighs less.
#pragma once

#include <benchmark/benchmark.h>

#include "liekit/posegraph/synthetic.hpp"
#include "liekit/se3.hpp"

namespace liekit_bench {

inline const liekit::posegraph::Graph<liekit::SE3d>& graph(int which = 0) {
  static const auto make = [](double fraction) {
    liekit::posegraph::SyntheticOptions opt;
    opt.num_poses = 500;
    opt.poses_per_lap = 25;
    opt.loop_closure_fraction = fraction;
    opt.seed = 3;
    return liekit::posegraph::make_synthetic_graph<liekit::SE3d>(opt);
  };
  static const liekit::posegraph::Graph<liekit::SE3d> graphs[] = {make(1.0), make(0.2)};
  return graphs[which];
}

// The arguments of a solve benchmark: both graphs, wall time (the sparse Cholesky may run BLAS
// threads, which the CPU time of this thread misses), milliseconds.
inline void solve_arguments(benchmark::internal::Benchmark* b) {
  b->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
}

}  // namespace liekit_bench

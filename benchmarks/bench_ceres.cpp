// The Ceres plug-in on a synthetic SE3 pose graph, against what a Ceres user writes today, in the
// same run:
//   ceres  Ceres's ProductManifold<EuclideanManifold<3>, EigenQuaternionManifold> with the
//          relative-pose residual under ceres::AutoDiffCostFunction (liekit's Jet functor
//          RelativePoseResidual, so both sides minimize the same function);
//   liekit CeresManifold<SE3d> with the analytic RelativePoseCost.
// Measured: one residual block's Evaluate with Jacobians, the Jacobian of the whole problem
// (Problem::Evaluate, manifolds included), and a full solve from the dead-reckoning guess.  The
// solves report their final cost and, for the liekit side, its relative difference to the Ceres
// side's ("cost_rel_diff"), which should stay below 1e-9.
//
// Run: build/default/benchmarks/bench_ceres [--benchmark_filter=...]; arguments after the
// benchmark flags are none.  The graphs have 500 poses, 25 per lap (see graph()).
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>
#include <ceres/product_manifold.h>

#include <cmath>
#include <memory>
#include <vector>

#include "graphs.hpp"
#include "liekit/ceres.hpp"

namespace {

using liekit::SE3d;
using Block = Eigen::Matrix<double, 7, 1>;

using liekit_bench::graph;

enum class Path { kCeres, kLiekit };

// One problem of either kind over its own copy of the initial blocks.
struct PoseGraphProblem {
  std::vector<Block> blocks;
  liekit::CeresManifold<SE3d> se3;
  ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::EigenQuaternionManifold> product;
  std::unique_ptr<ceres::Problem> problem;

  int which;

  explicit PoseGraphProblem(Path path, int which_graph = 0) : which(which_graph) {
    const auto& g = graph(which);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    reset();
    for (const auto& e : g.edges) {
      double* bi = blocks[static_cast<std::size_t>(e.i)].data();
      double* bj = blocks[static_cast<std::size_t>(e.j)].data();
      if (path == Path::kLiekit) {
        problem->AddResidualBlock(
            new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information), nullptr, bi, bj);
      } else {
        problem->AddResidualBlock(
            liekit::RelativePoseResidual<SE3d>::create(e.measurement, e.sqrt_information), nullptr,
            bi, bj);
      }
    }
    for (auto& b : blocks) {
      if (path == Path::kLiekit) {
        problem->SetManifold(b.data(), &se3);
      } else {
        problem->SetManifold(b.data(), &product);
      }
    }
    problem->SetParameterBlockConstant(blocks.front().data());
  }
  void reset() {
    const auto& g = graph(which);
    blocks.resize(g.initial.size());
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      SE3d x = g.initial[k];
      blocks[k] = x.canonicalize().coeffs();  // the qw >= 0 representative Plus keeps
    }
  }
};

ceres::Solver::Options solver_options() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = 100;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

// A single residual block, cycling over the graph's edges.
void residual_block(benchmark::State& state, Path path) {
  const auto& g = graph();
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  for (const auto& e : g.edges) {
    if (path == Path::kLiekit) {
      costs.emplace_back(new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information));
    } else {
      costs.emplace_back(
          liekit::RelativePoseResidual<SE3d>::create(e.measurement, e.sqrt_information));
    }
  }
  PoseGraphProblem p(path);  // only for the blocks
  Eigen::Matrix<double, 6, 1> r;
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> Ji, Jj;
  double* jacobians[] = {Ji.data(), Jj.data()};
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& e = g.edges[k];
    const double* params[] = {p.blocks[static_cast<std::size_t>(e.i)].data(),
                              p.blocks[static_cast<std::size_t>(e.j)].data()};
    costs[k]->Evaluate(params, r.data(), jacobians);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(Ji);
    benchmark::DoNotOptimize(Jj);
    k = (k + 1 == costs.size()) ? 0 : k + 1;
  }
}

// The Jacobian of the whole problem in the tangent spaces (what one LM iteration linearizes).
void problem_jacobian(benchmark::State& state, Path path) {
  PoseGraphProblem p(path);
  ceres::Problem::EvaluateOptions options;
  options.num_threads = 1;
  double cost = 0;
  ceres::CRSMatrix jacobian;
  for (auto _ : state) {
    p.problem->Evaluate(options, &cost, nullptr, nullptr, &jacobian);
    benchmark::DoNotOptimize(jacobian.values.data());
  }
  state.counters["residual_blocks"] = static_cast<double>(p.problem->NumResidualBlocks());
}

double solved_cost(Path path, int which) {
  PoseGraphProblem p(path, which);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(), p.problem.get(), &summary);
  return summary.final_cost;
}

void solve(benchmark::State& state, Path path) {
  const int which = static_cast<int>(state.range(0));
  PoseGraphProblem p(path, which);
  const ceres::Solver::Options options = solver_options();
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    state.PauseTiming();
    p.reset();
    state.ResumeTiming();
    ceres::Solve(options, p.problem.get(), &summary);
  }
  state.counters["final_cost"] = summary.final_cost;
  state.counters["iterations"] = static_cast<double>(summary.iterations.size());
  state.counters["residual_blocks"] = static_cast<double>(p.problem->NumResidualBlocks());
  if (path == Path::kLiekit) {
    const double reference = solved_cost(Path::kCeres, which);
    state.counters["cost_rel_diff"] = std::abs(summary.final_cost - reference) / reference;
  }
}

BENCHMARK_CAPTURE(residual_block, ceres, Path::kCeres);
BENCHMARK_CAPTURE(residual_block, liekit, Path::kLiekit);
BENCHMARK_CAPTURE(problem_jacobian, ceres, Path::kCeres)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(problem_jacobian, liekit, Path::kLiekit)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(solve, ceres, Path::kCeres)->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(solve, liekit, Path::kLiekit)->Apply(liekit_bench::solve_arguments);

}  // namespace

BENCHMARK_MAIN();

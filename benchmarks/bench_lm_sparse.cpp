// liekit's sparse Levenberg-Marquardt (optim/lm_sparse.hpp) against Ceres' on the same synthetic
// SE3 pose graphs, in the same run:
//   ceres            ceres::Solve, LEVENBERG_MARQUARDT + SPARSE_NORMAL_CHOLESKY (SuiteSparse),
//                    CeresManifold<SE3d> and the analytic RelativePoseCost (the fastest Ceres
//                    path liekit offers, see bench_ceres);
//   liekit/<backend> optim::solve_sparse with the analytic RelativePose residual, and
//                    CHOLMOD's own choice (Auto, the default), supernodal with AMD or METIS,
//                    simplicial, Eigen SimplicialLDLT.
// Same tolerances on both sides (1e-14, at most 100 iterations), one thread; each timed solve
// includes building its problem (both sides).  Counters: the
// final cost, the iterations (liekit: accepted steps; Ceres: iterations incl. rejected) and
// cost_rel_diff, the relative difference of the final cost to Ceres' (both reach the minimum:
// it should stay below 1e-9).  Report times as ratios to the ceres line of the same graph.
//
// Graphs: benchmarks/graphs.hpp (bench_ceres' two: 500 poses, 25 per lap; 0: a closure at every
// pose one lap back, 1: closures at 20 % of the poses).
//
// assemble/N/T and residuals/N/T time one assembly of J^T J and J^T r (what each accepted step
// costs besides the factorization) and one evaluation of the residuals alone (each trial step)
// on a synthetic SE3 graph of N poses (closures at 20 %), on T threads started whatever N: where
// a second thread pays for its start (SparseOptions::min_blocks_per_thread).
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cmath>
#include <memory>
#include <vector>

#include "graphs.hpp"
#include "liekit/ceres.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/normal_equations.hpp"
#include "liekit/optim/residuals.hpp"

namespace {

using liekit::SE3d;
namespace optim = liekit::optim;

using liekit_bench::graph;

constexpr double kTolerance = 1e-14;
constexpr int kMaxIterations = 100;

struct CeresRun {
  double cost = 0;
  int iterations = 0;
};

CeresRun solve_ceres(const liekit::posegraph::Graph<SE3d>& g) {
  std::vector<SE3d> x = g.initial;
  liekit::CeresManifold<SE3d> manifold;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const auto& e : g.edges) {
    problem.AddResidualBlock(new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information),
                             nullptr, x[static_cast<std::size_t>(e.i)].data(),
                             x[static_cast<std::size_t>(e.j)].data());
  }
  for (SE3d& xi : x) problem.SetManifold(xi.data(), &manifold);
  problem.SetParameterBlockConstant(x[0].data());
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = kMaxIterations;
  o.function_tolerance = o.gradient_tolerance = o.parameter_tolerance = kTolerance;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  return {summary.final_cost, static_cast<int>(summary.iterations.size()) - 1};
}

// The graph as an optim::Problem over x (set to its initial poses), the first pose constant.
optim::Problem pose_problem(const liekit::posegraph::Graph<SE3d>& g, std::vector<SE3d>& x) {
  x = g.initial;
  optim::Problem problem;
  std::vector<optim::Var<SE3d>> v;
  for (SE3d& xi : x) v.push_back(problem.add_variable(xi));
  for (const auto& e : g.edges) {
    optim::add_relative_pose(problem, v[static_cast<std::size_t>(e.i)],
                             v[static_cast<std::size_t>(e.j)], e.measurement, e.sqrt_information);
  }
  problem.set_constant(v[0]);
  return problem;
}

optim::SparseSummary solve_liekit(const liekit::posegraph::Graph<SE3d>& g,
                                  const optim::SparseOptions& options) {
  std::vector<SE3d> x;
  optim::Problem problem = pose_problem(g, x);
  return optim::solve_sparse(problem, options);
}

void ceres_lm(benchmark::State& state) {
  const auto& g = graph(static_cast<int>(state.range(0)));
  CeresRun run;
  for (auto _ : state) run = solve_ceres(g);
  state.counters["final_cost"] = run.cost;
  state.counters["iterations"] = run.iterations;
}

enum class Backend { CholmodAuto, CholmodAmd, CholmodMetis, CholmodSimplicial, Eigen };

void liekit_lm(benchmark::State& state, Backend backend) {
  const auto& g = graph(static_cast<int>(state.range(0)));
  optim::SparseOptions o;
  o.ftol = o.gtol = o.xtol = kTolerance;
  o.max_iterations = kMaxIterations;
  if (backend == Backend::Eigen) {
    o.linear_solver = optim::SparseLinearSolver::EigenLDLT;
  } else if (!optim::has_cholmod()) {
    state.SkipWithError("built without CHOLMOD");
    return;
  } else {
    o.linear_solver = optim::SparseLinearSolver::Cholmod;
    o.ordering = backend == Backend::CholmodMetis ? optim::SparseOrdering::Metis
                                                  : optim::SparseOrdering::Amd;
    o.factorization = backend == Backend::CholmodSimplicial
                          ? optim::CholmodFactorization::Simplicial
                      : backend == Backend::CholmodAuto ? optim::CholmodFactorization::Auto
                                                        : optim::CholmodFactorization::Supernodal;
  }
  optim::SparseSummary s;
  for (auto _ : state) s = solve_liekit(g, o);
  const double reference = solve_ceres(g).cost;
  state.counters["final_cost"] = s.final_cost;
  state.counters["iterations"] = s.iterations;
  state.counters["cost_rel_diff"] = std::abs(s.final_cost - reference) / reference;
  state.SetLabel(s.linear_solver);
}

// A synthetic graph of `poses` poses as an optim::Problem over `x`.
optim::Problem synthetic_problem(int poses, std::vector<SE3d>& x) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = poses;
  opt.poses_per_lap = 25;
  opt.loop_closure_fraction = 0.2;
  opt.seed = 3;
  return pose_problem(liekit::posegraph::make_synthetic_graph<SE3d>(opt), x);
}

void assemble(benchmark::State& state) {
  std::vector<SE3d> poses;
  const optim::Problem problem = synthetic_problem(static_cast<int>(state.range(0)), poses);
  optim::Evaluator e(problem);
  optim::detail::NormalEquations normal(e);
  const Eigen::VectorXd x = e.gather();
  Eigen::VectorXd r;
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    if (!normal.assemble(e, x, r, threads)) state.SkipWithError("a block failed");
    benchmark::DoNotOptimize(normal.values().data());
  }
  state.counters["blocks"] = problem.num_residual_blocks();
}

void residuals(benchmark::State& state) {
  std::vector<SE3d> poses;
  const optim::Problem problem = synthetic_problem(static_cast<int>(state.range(0)), poses);
  optim::Evaluator e(problem);
  const Eigen::VectorXd x = e.gather();
  Eigen::VectorXd r;
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    if (!e.evaluate_parallel(x, r, threads, nullptr)) state.SkipWithError("a block failed");
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["blocks"] = problem.num_residual_blocks();
}

void sizes_and_threads(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{8, 32, 64, 128, 256, 1024, 4096}, {1, 2}})
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

BENCHMARK(assemble)->Apply(sizes_and_threads);
BENCHMARK(residuals)->Apply(sizes_and_threads);
BENCHMARK(ceres_lm)->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(liekit_lm, cholmod_auto, Backend::CholmodAuto)
    ->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(liekit_lm, cholmod_amd, Backend::CholmodAmd)
    ->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(liekit_lm, cholmod_metis, Backend::CholmodMetis)
    ->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(liekit_lm, cholmod_simplicial, Backend::CholmodSimplicial)
    ->Apply(liekit_bench::solve_arguments);
BENCHMARK_CAPTURE(liekit_lm, eigen_ldlt, Backend::Eigen)->Apply(liekit_bench::solve_arguments);

}  // namespace

BENCHMARK_MAIN();

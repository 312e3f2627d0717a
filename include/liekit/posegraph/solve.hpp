// Solving a pose graph in one call: the start, the objective, the gauge and the sparse LM.
//
//   const auto [poses, summary] = liekit::posegraph::solve(graph);        // the defaults
//
// Start.  Initialization::Chordal (the default) starts LM from chordal_initial(graph)
// (initialization.hpp), which needs no initial guess; Initialization::GraphInitial from
// graph.initial (a file's VERTEX poses).  Why chordal by default: LM is local, and from an
// odometry guess it can stop in a local minimum far above the global one (a 3D torus graph
// under the SE-Sync objective stops at 2.2x the certified optimum from its file's guess, and
// reaches it from the chordal start; tests/test_posegraph_init.cpp has graphs where the odometry
// start ends hundreds of times higher), while the chordal start costs two sparse linear solves.
// The rule: chordal unless asked otherwise; it needs a connected graph (std::invalid_argument
// naming the first unreachable pose otherwise: pass GraphInitial to solve such a graph).
//
// Gauge.  The poses of graph.fixed are held constant at their graph.initial values, or pose 0
// when graph.fixed is empty; the chordal start keeps that anchor (graph.fixed[0] or pose 0)
// where graph.initial has it, so both starts share the gauge.
//
// Objective.  Objective::Liekit: one RelativePose block per edge, 0.5 sum r^T Omega r with
// r = log(Z^-1 X_i^-1 X_j) (graph.hpp); Objective::Sesync: one SesyncRelative block per edge,
// SE-Sync's objective (sesync.hpp), whose certified optima can be compared with.  An optional
// robust loss is set on every block.
//
// Solver.  PoseGraphOptions::solver is optim::SparseOptions with initial_radius = 1e8 (Ceres'
// 1e4 elsewhere): chosen on generated graphs, not on the shared files it is scored on.
//
// add_pose_graph is the set-up solve uses, for callers that hand the Problem to another solver
// (benchmarks/posegraph gives it to Ceres through optim::to_ceres).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "../detail/checks.hpp"
#include "../lie_group_base.hpp"
#include "../optim/lm_sparse.hpp"
#include "../optim/loss.hpp"
#include "../optim/problem.hpp"
#include "../optim/residuals.hpp"
#include "graph.hpp"
#include "initialization.hpp"
#include "sesync.hpp"

namespace liekit::posegraph {

enum class Objective {
  Liekit,  // 0.5 sum r^T Omega r, r = log(Z^-1 X_i^-1 X_j)
  Sesync,  // sum kappa |R_j - R_i R_ij|_F^2 + tau |t_j - t_i - R_i t_ij|^2
};

enum class Initialization {
  Chordal,       // chordal_initial(graph): the default, see the top of the file
  GraphInitial,  // graph.initial as it is (a file's VERTEX poses)
};

struct PoseGraphOptions {
  Objective objective = Objective::Liekit;
  Initialization initialization = Initialization::Chordal;
  std::shared_ptr<const optim::Loss> loss;  // on every edge; null: least squares
  // Ceres' defaults but for the initial trust region: from the chordal start (or a file's
  // odometry) the quadratic model of a pose graph is good far out, and a small first radius
  // only costs iterations (docs/posegraph.md: the rule and every trial).
  optim::SparseOptions solver{.initial_radius = 1e8};
};

template <LieGroupType G>
struct PoseGraphSolution {
  std::vector<G> poses;  // one per pose of the graph
  optim::SparseSummary summary;
};

// The start the options ask for: chordal_initial(graph) with the poses of graph.fixed put back
// at their graph.initial values, or graph.initial.
template <LieGroupType G>
std::vector<G> initial_poses(const Graph<G>& graph, Initialization initialization) {
  if (initialization == Initialization::GraphInitial) return graph.initial;
  for (const int f : graph.fixed) {
    liekit::detail::require(f >= 0 && f < graph.num_poses(), "posegraph::initial_poses",
                            "fixed pose ", f, " is outside 0..", graph.num_poses() - 1);
  }
  std::vector<G> poses = chordal_initial(graph);
  for (const int f : graph.fixed) {
    poses[static_cast<std::size_t>(f)] = graph.initial[static_cast<std::size_t>(f)];
  }
  return poses;
}

// One variable per element of poses (which must outlive problem), the gauge, and one block of
// the objective per edge, with the loss when not null.  Throws std::invalid_argument when
// poses does not have one element per pose or an edge or fixed pose is out of range.
template <LieGroupType G>
std::vector<optim::Var<G>> add_pose_graph(
    optim::Problem& problem, const Graph<G>& graph, std::vector<G>& poses, Objective objective,
    const std::shared_ptr<const optim::Loss>& loss = nullptr) {
  constexpr const char* where = "posegraph::add_pose_graph";
  const int n = graph.num_poses();
  liekit::detail::require(n > 0 && static_cast<int>(poses.size()) == n, where, "given ",
                          poses.size(), " poses for a graph of ", n);
  std::vector<optim::Var<G>> vars;
  vars.reserve(poses.size());
  for (G& x : poses) vars.push_back(problem.add_variable(x));
  if (graph.fixed.empty()) problem.set_constant(vars.front());
  for (const int f : graph.fixed) {
    liekit::detail::require(f >= 0 && f < n, where, "fixed pose ", f, " is outside 0..", n - 1);
    problem.set_constant(vars[static_cast<std::size_t>(f)]);
  }
  const int first_block = problem.num_residual_blocks();
  if (objective == Objective::Sesync) {
    add_sesync_residuals(problem, graph, vars);
  } else {
    for (const Edge<G>& e : graph.edges) {
      detail::check_edge(e, n, where);
      optim::add_relative_pose(problem, vars[static_cast<std::size_t>(e.i)],
                               vars[static_cast<std::size_t>(e.j)], e.measurement,
                               e.sqrt_information);
    }
  }
  if (loss) {
    for (int k = first_block; k < problem.num_residual_blocks(); ++k) problem.set_loss(k, loss);
  }
  return vars;
}

// Solves graph with the options (see the top of the file): the poses at the solver's end and
// its summary.  Throws std::invalid_argument for an inconsistent graph, invalid solver options,
// or, with the chordal start, a disconnected graph.
template <LieGroupType G>
PoseGraphSolution<G> solve(const Graph<G>& graph, const PoseGraphOptions& options = {}) {
  static_assert(detail::is_rigid_motion<G>(), "posegraph::solve needs SE2d or SE3d");
  PoseGraphSolution<G> out;
  out.poses = initial_poses(graph, options.initialization);
  optim::Problem problem;
  add_pose_graph(problem, graph, out.poses, options.objective, options.loss);
  out.summary = optim::solve_sparse(problem, options.solver);
  return out;
}

}  // namespace liekit::posegraph

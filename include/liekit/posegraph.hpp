// liekit posegraph component (CMake: find_package(liekit COMPONENTS posegraph), liekit::posegraph):
// pose graphs on SE2 and SE3, built on the optim component (reference notes chapter 18).
//
//   posegraph/graph.hpp           the graph every tool shares: poses, edges, information
//   posegraph/g2o.hpp             reading and writing the g2o text format
//   posegraph/synthetic.hpp       reproducible synthetic graphs (helix, sphere, torus, grid)
//   posegraph/spanning_tree.hpp   an initial guess along a spanning tree of the measurements
//   posegraph/initialization.hpp  the chordal initialization (rotations, then translations)
//   posegraph/sesync.hpp          the SE-Sync objective and its residual blocks
//   posegraph/solve.hpp           solve(graph, options): chordal start, objective, sparse LM
//   posegraph/report.hpp          costs and the chi^2 outlier report
//   posegraph/factors.hpp         the stereo landmark factor
//   posegraph/fixed_lag.hpp       a fixed-lag smoother with marginal priors
#pragma once

#include "posegraph/factors.hpp"
#include "posegraph/fixed_lag.hpp"
#include "posegraph/g2o.hpp"
#include "posegraph/graph.hpp"
#include "posegraph/initialization.hpp"
#include "posegraph/report.hpp"
#include "posegraph/sesync.hpp"
#include "posegraph/solve.hpp"
#include "posegraph/spanning_tree.hpp"
#include "posegraph/synthetic.hpp"

// liekit for Ceres Solver (component `ceres`, target liekit::ceres; Ceres 2.1 and newer): the one
// include for everything under liekit/ceres/.
//
//   ceres/manifold.hpp          CeresManifold<G>: a ceres::Manifold for every group G over double,
//                               Plus(x, d) = x exp(d), Minus(y, x) = log(x^-1 y), analytic ambient
//                               Jacobians (reference notes 5.6.1); CeresLocalParameterization<G>,
//                               the same for the deprecated API (Ceres < 2.2 only)
//   ceres/costs.hpp             RelativePoseCost<G>, AbsolutePoseCost<G> (analytic Jacobians) and
//                               RelativePoseResidual<G>, the same residual templated on the scalar
//                               for ceres::AutoDiffCostFunction
//   ceres/tangent_autodiff.hpp  TangentAutoDiffCost<F, M, G...>: autodiff with Jets over the
//                               blocks' tangents (Dof each) instead of their coefficients (RepSize)
//   ceres/tangent_jet.hpp       the tangent-Jet seeding both autodiff adaptors share
//   ceres/problem_autodiff.hpp  optim::add_autodiff_residual: Jet residuals for optim::Problem
//   ceres/residual.hpp          optim::CeresResidual, optim::to_ceres: optim's residual blocks and
//                               whole problems in a ceres::Problem
//   ceres/linearization.hpp     linearize_autodiff: the linearization of dynamics.hpp by Jets
//
// Everything works in place on the raw parameter blocks through Eigen::Map<G>.  A cost functor
// templated on T reads its blocks as Eigen::Map<const G<T>> and runs under
// ceres::AutoDiffCostFunction unchanged (see examples/ceres_pose_graph.cpp).
#pragma once

#include "ceres/costs.hpp"
#include "ceres/linearization.hpp"
#include "ceres/manifold.hpp"
#include "ceres/problem_autodiff.hpp"
#include "ceres/residual.hpp"
#include "ceres/tangent_autodiff.hpp"
#include "ceres/tangent_jet.hpp"

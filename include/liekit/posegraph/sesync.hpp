// The SE-Sync objective (Rosen, Carlone, Bandeira, Leonard, "SE-Sync: a certifiably correct
// algorithm for synchronization over the special Euclidean group", IJRR 2019):
//
//   f(X) = sum_edges  kappa ||R_j - R_i R_ij||_F^2  +  tau ||t_j - t_i - R_i t_ij||^2
//
// (no 1/2), with X_k = (t_k, R_k) world from body and the measurement Z_ij = (t_ij, R_ij) ~
// X_i^-1 X_j.  The scalar weights are read from the edge's information matrix Omega (liekit's
// tangent order: translation block Omega_tt first, then rotation Omega_rr) as SE-Sync's g2o
// reader computes them:
//
//   tau   = d / trace(Omega_tt^-1)
//   kappa = Omega_rr                          d = 2 (the 1x1 rotation information)
//   kappa = 3 / (2 trace(Omega_rr^-1))        d = 3
//
// SE-Sync reads these blocks from the file as written, so each weight reads the block of
// Edge::information_in_file when the g2o reader repaired the matrix (graph.hpp): a matrix
// indefinite only through its cross terms Omega_tr keeps SE-Sync's weights, and so SE-Sync's
// objective and its certified optimum.  A block of the file that is itself not positive definite
// (SE-Sync's formula would give a weight <= 0 or infinite) is read from the repaired
// Edge::information instead, about which the reader has warned.
//
// SesyncRelative is f's residual block for optim::Problem on (X_i, X_j), d^2 + d entries:
//
//   r = [ sqrt(2 kappa) vec(R_i R_ij - R_j) ;  sqrt(2 tau) (t_i + R_i t_ij - t_j) ]
//
// (vec stacks columns), so the Problem's cost 0.5 sum |r|^2 equals f exactly.  Its right
// Jacobians (X (+) delta = X exp(delta), delta = [v; w]: to first order R -> R (I + hat(w)),
// t -> t + R v, hat(w) = sum_k w_k G_k with the generators G_k of so(d)):
//
//   d r_R / d w_i,k =  sqrt(2 kappa) vec(R_i G_k R_ij)     d r_R / d v_i = 0
//   d r_t / d w_i,k =  sqrt(2 tau) R_i G_k t_ij            d r_t / d v_i = sqrt(2 tau) R_i
//   d r_R / d w_j,k = -sqrt(2 kappa) vec(R_j G_k)          d r_R / d v_j = 0
//   d r_t / d w_j   =  0                                   d r_t / d v_j = -sqrt(2 tau) R_j
//
// These are the exact first derivatives: r is affine in each of R_i, t_i, R_j, t_j, and
// X exp([v; w]) = (t + R v + O(|v||w|), R (I + hat(w) + O(|w|^2))).  G = SE2d or SE3d.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <type_traits>
#include <vector>

#include "../detail/checks.hpp"
#include "../lie_group_base.hpp"
#include "../optim/problem.hpp"
#include "graph.hpp"

namespace liekit::posegraph {

struct SesyncWeights {
  double kappa = 0.0;  // rotation weight
  double tau = 0.0;    // translation weight
};

namespace detail {

template <class G>
constexpr bool is_rigid_motion() {
  constexpr int d = G::PointDim;
  return std::is_same_v<typename G::Scalar, double> && (d == 2 || d == 3) &&
         G::Dof == d + d * (d - 1) / 2 && G::Dim == d + 1;
}

template <class G>
using Rotation = Eigen::Matrix<double, G::PointDim, G::PointDim>;
template <class G>
using Translation = Eigen::Matrix<double, G::PointDim, 1>;

template <class G>
Rotation<G> rotation_of(const G& x) {
  return x.matrix().template topLeftCorner<G::PointDim, G::PointDim>();
}
template <class G>
Translation<G> translation_of(const G& x) {
  return x.matrix().template topRightCorner<G::PointDim, 1>();
}

// The generator G_k of so(d) for tangent rotation coordinate k: the rotation block of
// hat(e_{d + k}), so the library's own hat fixes the convention.
template <class G>
Rotation<G> generator(int k) {
  typename G::Tangent e = G::Tangent::Zero();
  e(G::PointDim + k) = 1.0;
  return G::hat(e).template topLeftCorner<G::PointDim, G::PointDim>();
}

// trace(A^-1) for a symmetric positive-definite A; nothing when A is not.
template <class Derived>
std::optional<double> trace_of_inverse(const Eigen::MatrixBase<Derived>& A) {
  using Mat = typename Derived::PlainObject;
  const Mat sym = 0.5 * (A + A.transpose());
  const Eigen::LLT<Mat> llt(sym);
  if (!sym.allFinite() || llt.info() != Eigen::Success) return std::nullopt;
  const Mat inv = llt.solve(Mat::Identity());
  return inv.trace();
}

// trace(B^-1) of the block B = block(Omega) a weight reads: the file's Omega when it is kept
// and its block is positive definite, else Edge::information (see the top of the file); throws
// naming the block when that one is not positive definite either.
template <class G, class Block>
double block_trace_of_inverse(const Edge<G>& e, const Block& block, const char* where,
                              const char* what) {
  if (e.information_in_file) {
    if (const std::optional<double> t = trace_of_inverse(block(*e.information_in_file))) return *t;
  }
  const std::optional<double> t = trace_of_inverse(block(e.information));
  liekit::detail::require(t.has_value(), where, what,
                          " of the information matrix is not positive definite");
  return *t;
}

// tau = d / trace(Omega_tt^-1).
template <class G>
double tau_of(const Edge<G>& e, const char* where) {
  constexpr int d = G::PointDim;
  const auto block = [](const typename G::Jacobian& omega) {
    return omega.template topLeftCorner<d, d>();
  };
  return d / block_trace_of_inverse(e, block, where, "the translation block");
}

// kappa = Omega_rr (d = 2) or 3 / (2 trace(Omega_rr^-1)) (d = 3).
template <class G>
double kappa_of(const Edge<G>& e, const char* where) {
  constexpr int d = G::PointDim;
  if constexpr (d == 2) {
    const auto positive = [](double k) { return std::isfinite(k) && k > 0; };
    if (e.information_in_file && positive((*e.information_in_file)(d, d))) {
      return (*e.information_in_file)(d, d);
    }
    const double k = e.information(d, d);
    liekit::detail::require(positive(k), where,
                            "the rotation information of an edge is not positive");
    return k;
  } else {
    constexpr int r = G::Dof - d;
    const auto block = [](const typename G::Jacobian& omega) {
      return omega.template bottomRightCorner<r, r>();
    };
    return 3.0 / (2.0 * block_trace_of_inverse(e, block, where, "the rotation block"));
  }
}

template <class G>
void check_edge(const Edge<G>& e, int n, const char* where) {
  liekit::detail::require(e.i >= 0 && e.i < n && e.j >= 0 && e.j < n, where, "edge (", e.i, ", ",
                          e.j, ") names a pose outside 0..", n - 1);
}

}  // namespace detail

// SE-Sync's weights of an edge from its information matrix, the file's own where the reader
// repaired it (see the top of the file); throws std::invalid_argument when a block it inverts
// is not positive definite.
template <LieGroupType G>
SesyncWeights sesync_weights(const Edge<G>& edge) {
  static_assert(detail::is_rigid_motion<G>(), "sesync_weights needs SE2d or SE3d");
  return SesyncWeights{detail::kappa_of(edge, "posegraph::sesync_weights"),
                       detail::tau_of(edge, "posegraph::sesync_weights")};
}

// f(poses) = sum kappa ||R_j - R_i R_ij||_F^2 + tau ||t_j - t_i - R_i t_ij||^2 over the edges of
// graph (no 1/2).  Throws std::invalid_argument when poses does not have one element per pose
// of the graph or an edge names a pose outside it.
template <LieGroupType G>
double sesync_cost(const Graph<G>& graph, const std::vector<G>& poses) {
  static_assert(detail::is_rigid_motion<G>(), "sesync_cost needs SE2d or SE3d");
  constexpr const char* where = "posegraph::sesync_cost";
  const int n = static_cast<int>(poses.size());
  liekit::detail::require(n == graph.num_poses(), where, "given ", n, " poses for a graph of ",
                          graph.num_poses());
  double f = 0.0;
  for (const Edge<G>& e : graph.edges) {
    detail::check_edge(e, n, where);
    const SesyncWeights w{detail::kappa_of(e, where), detail::tau_of(e, where)};
    const G& xi = poses[static_cast<std::size_t>(e.i)];
    const G& xj = poses[static_cast<std::size_t>(e.j)];
    const detail::Rotation<G> Ri = detail::rotation_of(xi);
    const detail::Rotation<G> rotation_error =
        detail::rotation_of(xj) - Ri * detail::rotation_of(e.measurement);
    const detail::Translation<G> translation_error = detail::translation_of(xj) -
                                                     detail::translation_of(xi) -
                                                     Ri * detail::translation_of(e.measurement);
    f += w.kappa * rotation_error.squaredNorm() + w.tau * translation_error.squaredNorm();
  }
  return f;
}

// The residual block of one edge of f for optim::Problem (see the top of the file):
//   problem.add_analytic_residual<SesyncRelative<G>::M>(SesyncRelative<G>(edge), vi, vj);
template <LieGroupType G_>
struct SesyncRelative {
  using G = typename G_::Group;
  static_assert(detail::is_rigid_motion<G>(), "SesyncRelative needs SE2d or SE3d");
  static constexpr int d = G::PointDim;
  static constexpr int M = d * d + d;  // vec of the rotation residual, then the translation's
  using Residual = Eigen::Matrix<double, M, 1>;
  using Jacobian = Eigen::Matrix<double, M, G::Dof>;
  using Rotation = detail::Rotation<G>;
  using Translation = detail::Translation<G>;

  SesyncRelative(const G& measurement, const SesyncWeights& weights)
      : R_ij(detail::rotation_of(measurement)),
        t_ij(detail::translation_of(measurement)),
        sqrt_2kappa(std::sqrt(2.0 * weights.kappa)),
        sqrt_2tau(std::sqrt(2.0 * weights.tau)) {
    liekit::detail::require(weights.kappa >= 0 && weights.tau >= 0, "posegraph::SesyncRelative",
                            "the weights must be non-negative");
    for (int k = 0; k < G::Dof - d; ++k) {
      generators[static_cast<std::size_t>(k)] = detail::generator<G>(k);
    }
  }
  explicit SesyncRelative(const Edge<G>& edge)
      : SesyncRelative(edge.measurement, sesync_weights(edge)) {}

  bool operator()(const G& xi, const G& xj, Residual& r, Jacobian* Ji, Jacobian* Jj) const {
    const Rotation Ri = detail::rotation_of(xi), Rj = detail::rotation_of(xj);
    const Translation ti = detail::translation_of(xi);
    const Translation tj = detail::translation_of(xj);
    const Rotation rot = Ri * R_ij - Rj;
    r.template head<d * d>() =
        sqrt_2kappa * Eigen::Map<const Eigen::Matrix<double, d * d, 1>>(rot.data());
    r.template tail<d>() = sqrt_2tau * (ti + Ri * t_ij - tj);
    if (Ji) {
      Ji->setZero();
      Ji->template bottomLeftCorner<d, d>() = sqrt_2tau * Ri;
      for (int k = 0; k < G::Dof - d; ++k) {
        const Rotation RiG = Ri * generators[static_cast<std::size_t>(k)];
        const Rotation dR = RiG * R_ij;
        Ji->col(d + k).template head<d * d>() =
            sqrt_2kappa * Eigen::Map<const Eigen::Matrix<double, d * d, 1>>(dR.data());
        Ji->col(d + k).template tail<d>() = sqrt_2tau * (RiG * t_ij);
      }
    }
    if (Jj) {
      Jj->setZero();
      Jj->template bottomLeftCorner<d, d>() = -sqrt_2tau * Rj;
      for (int k = 0; k < G::Dof - d; ++k) {
        const Rotation dR = Rj * generators[static_cast<std::size_t>(k)];
        Jj->col(d + k).template head<d * d>() =
            -sqrt_2kappa * Eigen::Map<const Eigen::Matrix<double, d * d, 1>>(dR.data());
      }
    }
    return true;
  }

  Rotation R_ij;
  Translation t_ij;
  double sqrt_2kappa, sqrt_2tau;
  std::array<Rotation, G::Dof - d> generators;
};

// One SesyncRelative block per edge of graph, on vars[i], vars[j] (vars[k] is the problem's
// variable of pose k; the caller adds the variables and fixes the gauge).  Throws
// std::invalid_argument when vars does not have one entry per pose or an edge is out of range.
template <LieGroupType G>
void add_sesync_residuals(optim::Problem& problem, const Graph<G>& graph,
                          const std::vector<optim::Var<G>>& vars) {
  constexpr const char* where = "posegraph::add_sesync_residuals";
  const int n = graph.num_poses();
  liekit::detail::require(static_cast<int>(vars.size()) == n, where, "given ", vars.size(),
                          " variables for a graph of ", n, " poses");
  for (const Edge<G>& e : graph.edges) {
    detail::check_edge(e, n, where);
    problem.add_analytic_residual<SesyncRelative<G>::M>(SesyncRelative<G>(e),
                                                        vars[static_cast<std::size_t>(e.i)],
                                                        vars[static_cast<std::size_t>(e.j)]);
  }
}

}  // namespace liekit::posegraph

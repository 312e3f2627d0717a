// The pose graph every posegraph/ tool shares: poses X_0..X_{n-1} (world from body) and edges
// measuring Z_ij ~ X_i^-1 X_j.  The residual of an edge is r = log(Z_ij^-1 X_i^-1 X_j) in
// liekit's tangent order [translation; rotation], weighted by the information matrix Omega:
// cost 0.5 r^T Omega r = 0.5 |L r|^2 with L = sqrt_information (L^T L = Omega).
//
// A file's matrix that is not positive definite is repaired by the reader (g2o.hpp): then
// information is the repaired matrix, the one liekit's objective uses, and information_in_file
// keeps the matrix as the file wrote it, whose translation and rotation blocks SE-Sync's weights
// read (sesync.hpp).  It is empty when information is the file's own or was generated.
#pragma once

#include <optional>
#include <vector>

#include "../lie_group_base.hpp"

namespace liekit::posegraph {

template <LieGroupType G>
struct Edge {
  int i = 0, j = 0;  // pose indices: measures X_i^-1 X_j
  G measurement;
  typename G::Jacobian sqrt_information;  // L, with L^T L = information
  typename G::Jacobian information;       // Omega, as read or generated (after any repair)
  std::optional<typename G::Jacobian> information_in_file{};  // the file's matrix, if repaired
};

template <LieGroupType G>
struct Graph {
  std::vector<G> initial;  // initial guess, one per pose
  std::vector<Edge<G>> edges;
  std::vector<int> ids;    // the file's vertex id of each pose (empty: ids are 0..n-1)
  std::vector<int> fixed;  // indices of poses held constant (g2o FIX lines)
  std::vector<G> truth;    // ground truth, synthetic graphs only (else empty)

  int num_poses() const { return static_cast<int>(initial.size()); }
  int id(int index) const { return ids.empty() ? index : ids[static_cast<std::size_t>(index)]; }
};

}  // namespace liekit::posegraph

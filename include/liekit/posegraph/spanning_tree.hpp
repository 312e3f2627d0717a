// Initial guess for a pose graph by composing its measurements along a breadth-first spanning
// tree.  Pose 0 is placed at the identity and every pose reached over an edge (i, j, Z_ij) gets
//   X_j = X_i Z_ij        walking the edge forwards (from i to j),
//   X_i = X_j Z_ij^-1     walking it backwards (from j to i).
// Edges off the tree (loop closures) are not used.  A graph with several connected components
// gets one tree per component, each rooted at the identity at its lowest pose index; their
// number is reported through num_components.  Self-loops (i == j) carry no information for the
// tree and are ignored.  Indices outside 0..num_poses-1 throw std::invalid_argument.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph.hpp"

namespace liekit::posegraph {

template <LieGroupType G>
std::vector<G> spanning_tree_initial(int num_poses, const std::vector<Edge<G>>& edges,
                                     int* num_components = nullptr) {
  if (num_poses < 0) {
    throw std::invalid_argument("spanning_tree_initial: num_poses must be >= 0, got " +
                                std::to_string(num_poses));
  }
  const auto n = static_cast<std::size_t>(num_poses);

  // Adjacency in compressed rows: the neighbours of pose u are entries offset[u]..offset[u+1]
  // of (neighbour, edge index).
  std::vector<std::size_t> offset(n + 1, 0);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Edge<G>& e = edges[k];
    if (e.i < 0 || e.j < 0 || e.i >= num_poses || e.j >= num_poses) {
      throw std::invalid_argument("spanning_tree_initial: edge " + std::to_string(k) +
                                  " joins poses " + std::to_string(e.i) + " and " +
                                  std::to_string(e.j) + ", outside 0.." +
                                  std::to_string(num_poses - 1));
    }
    if (e.i == e.j) continue;
    ++offset[static_cast<std::size_t>(e.i) + 1];
    ++offset[static_cast<std::size_t>(e.j) + 1];
  }
  for (std::size_t u = 0; u < n; ++u) offset[u + 1] += offset[u];
  struct Link {
    int neighbour;
    std::size_t edge;
  };
  std::vector<Link> links(offset[n]);
  std::vector<std::size_t> fill(offset.begin(), offset.end() - 1);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Edge<G>& e = edges[k];
    if (e.i == e.j) continue;
    links[fill[static_cast<std::size_t>(e.i)]++] = {e.j, k};
    links[fill[static_cast<std::size_t>(e.j)]++] = {e.i, k};
  }

  std::vector<G> poses(n, G::Identity());
  std::vector<char> reached(n, 0);
  std::vector<int> queue;
  queue.reserve(n);
  int components = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (reached[root]) continue;
    ++components;
    reached[root] = 1;
    queue.assign(1, static_cast<int>(root));
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const auto u = static_cast<std::size_t>(queue[head]);
      for (std::size_t l = offset[u]; l < offset[u + 1]; ++l) {
        const auto v = static_cast<std::size_t>(links[l].neighbour);
        if (reached[v]) continue;
        const Edge<G>& e = edges[links[l].edge];
        poses[v] = static_cast<std::size_t>(e.i) == u ? poses[u] * e.measurement
                                                      : poses[u] * e.measurement.inverse();
        reached[v] = 1;
        queue.push_back(static_cast<int>(v));
      }
    }
  }
  if (num_components) *num_components = components;
  return poses;
}

}  // namespace liekit::posegraph

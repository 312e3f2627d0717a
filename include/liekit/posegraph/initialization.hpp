// Chordal initialization of a pose graph (Carlone, Tron, Daniilidis, Dellaert, "Initialization
// techniques for 3D SLAM: a survey on rotation estimation and its use in pose graph
// optimization", ICRA 2015, sections III-B and IV): two linear least-squares problems that need
// no initial guess but the anchor.
//
//   (a) Rotations.  Relax each R_k to an arbitrary d x d matrix and minimise
//         sum_edges kappa ||R_j - R_i R_ij||_F^2,   R_anchor fixed,
//       with kappa SE-Sync's rotation weight (sesync.hpp).  Transposed, the residual is
//       X_j - R_ij^T X_i with X_k = R_k^T, whose d columns (the rows of R_k) decouple: one sparse
//       SPD system of n - 1 block-d unknowns with d right-hand sides, factored once.  Each
//       solution is then projected to SO(d): M = U S V^T, R = U V^T, and when det R = -1 the last
//       singular vector (the smallest singular value) is flipped, R = U diag(1, .., 1, -1) V^T.
//   (b) Translations.  With the rotations fixed, minimise
//         sum_edges (t_j - t_i - R_i t_ij)^T W (t_j - t_i - R_i t_ij),   t_anchor fixed,
//       W the translation block of the edge's information matrix (positive semi-definite, used
//       as is up to symmetrization): one sparse SPD system of n - 1 block-d unknowns.
//
// The anchor keeps its pose of graph.initial; it is graph.fixed[0] when graph.fixed is not
// empty, else the argument.  Both systems are solved with Eigen::SimplicialLDLT (AMD ordering).
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <array>
#include <cstddef>
#include <vector>

#include "../detail/checks.hpp"
#include "../lie_group_base.hpp"
#include "graph.hpp"
#include "sesync.hpp"

namespace liekit::posegraph {

namespace detail {

inline constexpr const char* kChordalWhere = "posegraph::chordal_initial";

// The nearest rotation to M in the Frobenius norm (SVD; det fixed by the last singular vector).
template <int D>
Eigen::Matrix<double, D, D> project_to_rotation(const Eigen::Matrix<double, D, D>& M) {
  using Mat = Eigen::Matrix<double, D, D>;
  const Eigen::JacobiSVD<Mat> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(D - 1) = -U.col(D - 1);
  return U * svd.matrixV().transpose();
}

// min sum_terms |J_a x_a + J_b x_b - c|^2_W over x_k in R^{D x Cols}, x_anchor fixed: the normal
// equations assembled block by block (unknown k != anchor at block slot k or k - 1).
template <int D, int Cols>
class BlockLeastSquares {
 public:
  using Mat = Eigen::Matrix<double, D, D>;
  using Value = Eigen::Matrix<double, D, Cols>;

  BlockLeastSquares(int num_poses, int anchor, const Value& anchor_value)
      : n_(num_poses),
        anchor_(anchor),
        anchor_value_(anchor_value),
        rhs_(Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(num_poses - 1) * D, Cols)) {}

  // The term |J_a x_a + J_b x_b - c|^2_W (a == b is one pose with Jacobian J_a + J_b).
  void add(int a, int b, const Mat& J_a, const Mat& J_b, const Mat& W, const Value& c) {
    std::array<int, 2> pose{a, b};
    std::array<Mat, 2> J{J_a, J_b};
    int parts = 2;
    if (a == b) {
      J[0] += J[1];
      parts = 1;
    }
    Value rhs = c;  // c minus the fixed part
    for (int p = 0; p < parts; ++p) {
      if (pose[p] == anchor_) rhs -= J[p] * anchor_value_;
    }
    for (int p = 0; p < parts; ++p) {
      if (pose[p] == anchor_) continue;
      const Mat JW = J[p].transpose() * W;
      rhs_.block<D, Cols>(offset(pose[p]), 0) += JW * rhs;
      for (int q = 0; q < parts; ++q) {
        if (pose[q] == anchor_) continue;
        const Mat H = JW * J[q];
        for (int r = 0; r < D; ++r) {
          for (int s = 0; s < D; ++s) {
            triplets_.emplace_back(offset(pose[p]) + r, offset(pose[q]) + s, H(r, s));
          }
        }
      }
    }
  }

  // The solution x_k for every pose (the anchor's is its fixed value).  Throws when the system
  // is not positive definite (what names the cause for the message).
  std::vector<Value> solve(const char* what) const {
    const Eigen::Index size = rhs_.rows();
    Eigen::SparseMatrix<double> H(size, size);
    H.setFromTriplets(triplets_.begin(), triplets_.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
    Eigen::MatrixXd x;
    bool ok = ldlt.info() == Eigen::Success && (ldlt.vectorD().array() > 0).all();
    if (ok) {
      x = ldlt.solve(rhs_);
      ok = ldlt.info() == Eigen::Success && x.allFinite();
    }
    liekit::detail::require(ok, kChordalWhere, "the ", what, " system is not positive definite");
    std::vector<Value> out(static_cast<std::size_t>(n_));
    for (int k = 0; k < n_; ++k) {
      out[static_cast<std::size_t>(k)] =
          k == anchor_ ? anchor_value_ : Value(x.block<D, Cols>(offset(k), 0));
    }
    return out;
  }

 private:
  Eigen::Index offset(int pose) const {
    return static_cast<Eigen::Index>(pose < anchor_ ? pose : pose - 1) * D;
  }

  int n_, anchor_;
  Value anchor_value_;
  Eigen::MatrixXd rhs_;
  std::vector<Eigen::Triplet<double>> triplets_;
};

// Throws unless every pose is reachable from the anchor through the edges (either direction).
template <class G>
void check_connected(const Graph<G>& graph, int anchor) {
  const int n = graph.num_poses();
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(n));
  for (const Edge<G>& e : graph.edges) {
    neighbours[static_cast<std::size_t>(e.i)].push_back(e.j);
    neighbours[static_cast<std::size_t>(e.j)].push_back(e.i);
  }
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<int> stack{anchor};
  seen[static_cast<std::size_t>(anchor)] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    for (const int m : neighbours[static_cast<std::size_t>(k)]) {
      if (seen[static_cast<std::size_t>(m)]) continue;
      seen[static_cast<std::size_t>(m)] = 1;
      ++reached;
      stack.push_back(m);
    }
  }
  if (reached == n) return;
  int first = 0;
  while (seen[static_cast<std::size_t>(first)]) ++first;
  liekit::detail::require(false, kChordalWhere, "the graph is disconnected: ", n - reached,
                          " of its ", n, " poses (the first is pose ", first,
                          ") have no path of edges to the anchor ", anchor);
}

}  // namespace detail

// The chordal estimate of every pose of graph (see the top of the file), the anchor keeping
// its pose of graph.initial; anchor is graph.fixed[0] when graph.fixed is not empty.  Throws
// std::invalid_argument for an empty graph, an anchor or edge index outside 0..n-1, an
// information block that is not positive definite (the rotation block), a disconnected graph or
// a singular translation system.
template <LieGroupType G>
std::vector<G> chordal_initial(const Graph<G>& graph, int anchor = 0) {
  static_assert(detail::is_rigid_motion<G>(), "chordal_initial needs SE2d or SE3d");
  using detail::kChordalWhere;
  constexpr int d = G::PointDim;
  using Mat = Eigen::Matrix<double, d, d>;
  using Vec = Eigen::Matrix<double, d, 1>;
  const int n = graph.num_poses();
  liekit::detail::require(n > 0, kChordalWhere, "the graph has no poses");
  if (!graph.fixed.empty()) anchor = graph.fixed.front();
  liekit::detail::require(anchor >= 0 && anchor < n, kChordalWhere, "the anchor ", anchor,
                          " is not a pose of the graph (0..", n - 1, ")");
  for (const Edge<G>& e : graph.edges) detail::check_edge(e, n, kChordalWhere);
  detail::check_connected(graph, anchor);
  if (n == 1) return graph.initial;

  const G& x_anchor = graph.initial[static_cast<std::size_t>(anchor)];
  const Mat I = Mat::Identity();

  // (a) X_k = R_k^T: residual X_j - R_ij^T X_i with weight kappa.
  detail::BlockLeastSquares<d, d> rotations(n, anchor, detail::rotation_of(x_anchor).transpose());
  for (const Edge<G>& e : graph.edges) {
    const double kappa = detail::kappa_of(e, kChordalWhere);
    rotations.add(e.i, e.j, -detail::rotation_of(e.measurement).transpose(), I, kappa * I,
                  Mat::Zero());
  }
  std::vector<Mat> R = rotations.solve("rotation");
  for (int k = 0; k < n; ++k) {
    Mat& Rk = R[static_cast<std::size_t>(k)];
    Rk = k == anchor ? detail::rotation_of(x_anchor)
                     : detail::project_to_rotation<d>(Rk.transpose());
  }

  // (b) residual t_j - t_i - R_i t_ij with weight the translation information.
  detail::BlockLeastSquares<d, 1> translations(n, anchor, detail::translation_of(x_anchor));
  for (const Edge<G>& e : graph.edges) {
    const Mat W = e.information.template topLeftCorner<d, d>();
    const Vec c = R[static_cast<std::size_t>(e.i)] * detail::translation_of(e.measurement);
    translations.add(e.i, e.j, -I, I, 0.5 * (W + W.transpose()), c);
  }
  const std::vector<Vec> t = translations.solve("translation");

  std::vector<G> poses;
  poses.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    if (k == anchor) {
      poses.push_back(x_anchor);
      continue;
    }
    typename G::MatrixType T = G::MatrixType::Identity();
    T.template topLeftCorner<d, d>() = R[static_cast<std::size_t>(k)];
    T.template topRightCorner<d, 1>() = t[static_cast<std::size_t>(k)];
    poses.push_back(G::project(T));
  }
  return poses;
}

}  // namespace liekit::posegraph

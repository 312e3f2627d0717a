// The SE-Sync objective (posegraph/sesync.hpp) and the chordal initialization
// (posegraph/initialization.hpp): weights against hand computation, the cost against an
// independent plain-Eigen evaluation, the residual block's analytic Jacobians against numerical
// right derivatives and its Problem cost against sesync_cost; chordal_initial exact on noiseless
// graphs (up to the anchor), far better rotations than odometry chaining on noisy graphs, a
// better start for LM, and its errors; posegraph::solve (solve.hpp) and its chordal default.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/initialization.hpp"
#include "liekit/posegraph/sesync.hpp"
#include "liekit/posegraph/solve.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_kit.hpp"

namespace test_posegraph_init {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
namespace optim = liekit::optim;
namespace pg = liekit::posegraph;
using liekit_test::GroupNear;
using liekit_test::MatrixNear;

template <class G>
constexpr int kTrans = G::PointDim;
template <class G>
constexpr int kRot = G::Dof - G::PointDim;

template <class G>
class PoseGraphInit : public ::testing::Test {};
using Groups = ::testing::Types<SE2d, SE3d>;
TYPED_TEST_SUITE(PoseGraphInit, Groups, liekit_test::GroupNames);

// A random symmetric positive-definite information matrix: B B^T + 0.5 I, B entries in
// [-1, 1], scaled by `scale`; full, so the translation and rotation blocks are coupled.
template <class G>
typename G::Jacobian random_information(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  typename G::Jacobian B;
  for (int r = 0; r < G::Dof; ++r) {
    for (int c = 0; c < G::Dof; ++c) B(r, c) = u(rng);
  }
  return scale * (B * B.transpose() + 0.5 * G::Jacobian::Identity());
}

template <class G>
pg::Edge<G> make_edge(int i, int j, const G& z, const typename G::Jacobian& information) {
  pg::Edge<G> e;
  e.i = i;
  e.j = j;
  e.measurement = z;
  e.information = information;
  e.sqrt_information = information.llt().matrixU();  // L^T L = Omega
  return e;
}

// Random poses (translations scaled by `spread`), a spanning chain and `closures` random
// extra edges, measurements X_i^-1 X_j exp(noise) (noise = 0: exact), full random information;
// initial = truth.
template <class G>
pg::Graph<G> random_graph(std::mt19937_64& rng, int n, int closures, double noise,
                          double spread = 3.0) {
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> pick(0, n - 1);
  pg::Graph<G> graph;
  for (int k = 0; k < n; ++k) {
    G x = G::Random(rng);
    x.translation() *= spread;
    graph.truth.push_back(x);
  }
  const auto measure = [&](int i, int j) {
    typename G::Tangent d;
    for (int k = 0; k < G::Dof; ++k) d(k) = noise * normal(rng);
    const G& xi = graph.truth[static_cast<std::size_t>(i)];
    const G& xj = graph.truth[static_cast<std::size_t>(j)];
    return xi.between(xj).rplus(d);
  };
  for (int k = 1; k < n; ++k) {
    graph.edges.push_back(make_edge(k - 1, k, measure(k - 1, k), random_information<G>(rng, 5.0)));
  }
  for (int c = 0; c < closures; ++c) {
    int i = pick(rng), j = pick(rng);
    while (j == i) j = pick(rng);
    graph.edges.push_back(make_edge(i, j, measure(i, j), random_information<G>(rng, 5.0)));
  }
  graph.initial = graph.truth;
  return graph;
}

// Rotation angle between two poses: |w| of the rotation block of log(a^-1 b).
template <class G>
double rotation_error(const G& a, const G& b) {
  return a.between(b).log().template tail<kRot<G>>().norm();
}
template <class G>
double mean_rotation_error(const std::vector<G>& truth, const std::vector<G>& x) {
  double sum = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) sum += rotation_error(truth[k], x[k]);
  return sum / static_cast<double>(x.size());
}

// The pose-graph cost 0.5 sum |L log(Z^-1 X_i^-1 X_j)|^2 minimised by LM (RelativePose
// residuals, pose `anchor` fixed) from `start`; returns the summary, poses updated in place.
template <class G>
optim::SparseSummary solve_relative(const pg::Graph<G>& graph, std::vector<G>& poses,
                                    int anchor = 0) {
  optim::Problem problem;
  std::vector<optim::Var<G>> v;
  for (G& x : poses) v.push_back(problem.add_variable(x));
  for (const auto& e : graph.edges) {
    optim::add_relative_pose(problem, v[static_cast<std::size_t>(e.i)],
                             v[static_cast<std::size_t>(e.j)], e.measurement, e.sqrt_information);
  }
  problem.set_constant(v[static_cast<std::size_t>(anchor)]);
  optim::SparseOptions options = pg::PoseGraphOptions{}.solver;  // pg::solve's
  options.max_iterations = 200;
  return optim::solve_sparse(problem, options);
}

// Dead reckoning through the graph's odometry edges (k-1, k) of a synthetic graph, each step
// spoiled by an extra rotation exp([0; n]), n ~ N(0, sigma^2) per rotation coordinate: the
// deliberately bad initial guess the chordal estimate is compared with.
template <class G>
std::vector<G> spoiled_odometry(const pg::Graph<G>& graph, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<G> x{graph.initial.front()};
  for (const auto& e : graph.edges) {
    if (e.j != e.i + 1 || e.j != static_cast<int>(x.size())) continue;
    typename G::Tangent d = G::Tangent::Zero();
    for (int k = 0; k < kRot<G>; ++k) d(kTrans<G> + k) = sigma * normal(rng);
    x.push_back(x.back() * e.measurement.rplus(d));
  }
  return x;
}

// ---- SE-Sync weights -------------------------------------------------------------------------
// Hand-computed values in closed form; the code inverts a 2x2 / 3x3 SPD block by Cholesky, a
// few roundings: 1e-14 relative.
constexpr double kWeightTol = 1e-14;

TEST(SesyncWeights, DiagonalSE2) {
  const Eigen::Vector3d diag(4.0, 9.0, 25.0);
  const auto e = make_edge<SE2d>(0, 1, SE2d::Identity(), diag.asDiagonal().toDenseMatrix());
  const pg::SesyncWeights w = pg::sesync_weights(e);
  EXPECT_NEAR(w.tau, 2.0 / (1.0 / 4 + 1.0 / 9), kWeightTol * w.tau);  // d / trace(Sigma_tt)
  EXPECT_NEAR(w.kappa, 25.0, kWeightTol * 25.0);                      // Omega_rr
}

TEST(SesyncWeights, DiagonalSE3) {
  Eigen::Matrix<double, 6, 1> diag;
  diag << 1.0, 2.0, 4.0, 10.0, 20.0, 40.0;
  const auto e = make_edge<SE3d>(0, 1, SE3d::Identity(), diag.asDiagonal().toDenseMatrix());
  const pg::SesyncWeights w = pg::sesync_weights(e);
  EXPECT_NEAR(w.tau, 3.0 / (1.0 + 0.5 + 0.25), kWeightTol * w.tau);
  EXPECT_NEAR(w.kappa, 3.0 / (2.0 * (0.1 + 0.05 + 0.025)), kWeightTol * w.kappa);
}

// Full matrices: off-diagonal terms inside the blocks change the weights, the coupling between
// translation and rotation does not (SE-Sync inverts the blocks, not Omega).
TEST(SesyncWeights, FullSE2) {
  Eigen::Matrix3d omega;
  omega << 4.0, 1.0, 0.7,  //
      1.0, 3.0, -0.4,      //
      0.7, -0.4, 6.0;
  const auto e = make_edge<SE2d>(0, 1, SE2d::Identity(), omega);
  const pg::SesyncWeights w = pg::sesync_weights(e);
  // [4 1; 1 3]^-1 = [3 -1; -1 4] / 11, trace 7 / 11
  EXPECT_NEAR(w.tau, 22.0 / 7.0, kWeightTol * w.tau);
  EXPECT_NEAR(w.kappa, 6.0, kWeightTol * 6.0);
}

TEST(SesyncWeights, FullSE3) {
  Eigen::Matrix<double, 6, 6> omega;
  omega << 2.0, 1.0, 0.0, 0.3, 0.0, 0.1,  //
      1.0, 2.0, 0.0, 0.0, -0.2, 0.0,      //
      0.0, 0.0, 4.0, 0.0, 0.0, 0.5,       //
      0.3, 0.0, 0.0, 5.0, 0.0, 0.0,       //
      0.0, -0.2, 0.0, 0.0, 2.0, 1.0,      //
      0.1, 0.0, 0.5, 0.0, 1.0, 2.0;
  const auto e = make_edge<SE3d>(0, 1, SE3d::Identity(), omega);
  const pg::SesyncWeights w = pg::sesync_weights(e);
  // trace([2 1; 1 2]^-1) + 1/4 = 4/3 + 1/4 = 19/12;  trace(Omega_rr^-1) = 1/5 + 4/3 = 23/15
  EXPECT_NEAR(w.tau, 3.0 * 12.0 / 19.0, kWeightTol * w.tau);
  EXPECT_NEAR(w.kappa, 3.0 / (2.0 * 23.0 / 15.0), kWeightTol * w.kappa);
}

TEST(SesyncWeights, RejectsBlocksThatAreNotPositiveDefinite) {
  Eigen::Matrix<double, 6, 6> omega = Eigen::Matrix<double, 6, 6>::Identity();
  omega(2, 2) = 0.0;  // singular translation block: trace of its inverse is undefined
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::sesync_weights(make_edge<SE3d>(0, 1, SE3d::Identity(), omega)); },
      {"posegraph::sesync_weights", "translation block", "not positive definite"}));
  Eigen::Matrix3d omega2 = Eigen::Matrix3d::Identity();
  omega2(2, 2) = -1.0;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::sesync_weights(make_edge<SE2d>(0, 1, SE2d::Identity(), omega2)); },
      {"posegraph::sesync_weights", "rotation information", "not positive"}));
}

// ---- SE-Sync cost --------------------------------------------------------------------------
// The same sum written from the homogeneous matrices, weights by Eigen's LU inverse: a few
// hundred O(1..100) terms of products of O(1) numbers, 1e-12 relative.
TYPED_TEST(PoseGraphInit, SesyncCostMatchesPlainEigen) {
  using G = TypeParam;
  constexpr int d = kTrans<G>;
  std::mt19937_64 rng = liekit_test::make_rng(11);
  const pg::Graph<G> graph = random_graph<G>(rng, 12, 15, 0.1);
  std::vector<G> poses;
  for (int k = 0; k < graph.num_poses(); ++k) poses.push_back(G::Random(rng));

  double ref = 0.0;
  for (const auto& e : graph.edges) {
    const Eigen::MatrixXd Ti = poses[static_cast<std::size_t>(e.i)].matrix();
    const Eigen::MatrixXd Tj = poses[static_cast<std::size_t>(e.j)].matrix();
    const Eigen::MatrixXd Z = e.measurement.matrix();
    const Eigen::MatrixXd omega = e.information;
    const double tau = d / omega.topLeftCorner(d, d).inverse().trace();
    const double kappa =
        d == 2 ? omega(2, 2) : 3.0 / (2.0 * omega.bottomRightCorner(3, 3).inverse().trace());
    const Eigen::MatrixXd Ri = Ti.topLeftCorner(d, d), Rj = Tj.topLeftCorner(d, d);
    const Eigen::VectorXd ti = Ti.topRightCorner(d, 1), tj = Tj.topRightCorner(d, 1);
    ref += kappa * (Rj - Ri * Z.topLeftCorner(d, d)).squaredNorm() +
           tau * (tj - ti - Ri * Z.topRightCorner(d, 1)).squaredNorm();
  }
  const double f = pg::sesync_cost(graph, poses);
  EXPECT_GT(ref, 1.0);  // random poses: far from a minimum, no cancellation to hide in
  EXPECT_NEAR(f, ref, 1e-12 * ref);

  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { pg::sesync_cost(graph, std::vector<G>(3)); },
                                          {"posegraph::sesync_cost", "given 3 poses"}));
}

// ---- SesyncRelative ------------------------------------------------------------------------
// numerical_jacobian is the Richardson-extrapolated central difference: error ~eps^(4/5)
// (3e-13) times the size of the derivatives, here up to sqrt(2 kappa) |t_ij| ~ 30; r is a
// polynomial in exp(delta), so 1e-10 relative (floor 1) has a wide margin and still catches a
// wrong sign or generator (an O(1) error).
TYPED_TEST(PoseGraphInit, SesyncRelativeJacobiansMatchNumerical) {
  using G = TypeParam;
  using Block = pg::SesyncRelative<G>;
  std::mt19937_64 rng = liekit_test::make_rng(12);
  std::uniform_real_distribution<double> weight(0.5, 50.0);
  for (int trial = 0; trial < 20; ++trial) {
    G xi = G::Random(rng), xj = G::Random(rng), z = G::Random(rng);
    xi.translation() *= 3.0;
    xj.translation() *= 3.0;
    z.translation() *= 2.0;
    const Block block(z, pg::SesyncWeights{weight(rng), weight(rng)});
    typename Block::Residual r;
    typename Block::Jacobian Ji, Jj;
    ASSERT_TRUE(block(xi, xj, r, &Ji, &Jj));
    const auto res_i = [&](const G& x) {
      typename Block::Residual out;
      block(x, xj, out, nullptr, nullptr);
      return out;
    };
    const auto res_j = [&](const G& x) {
      typename Block::Residual out;
      block(xi, x, out, nullptr, nullptr);
      return out;
    };
    EXPECT_TRUE(MatrixNear(Ji, liekit_test::numerical_jacobian(res_i, xi), 1e-10)) << trial;
    EXPECT_TRUE(MatrixNear(Jj, liekit_test::numerical_jacobian(res_j, xj), 1e-10)) << trial;
    // the residual without Jacobians is the same computation
    typename Block::Residual r2;
    ASSERT_TRUE(block(xi, xj, r2, nullptr, nullptr));
    EXPECT_EQ(r, r2);
  }
}

// The Problem's 0.5 sum |r|^2 is f itself: sum of squares of the same products taken in
// another order, 1e-12 relative.
TYPED_TEST(PoseGraphInit, SesyncResidualsCostEqualsSesyncCost) {
  using G = TypeParam;
  std::mt19937_64 rng = liekit_test::make_rng(13);
  const pg::Graph<G> graph = random_graph<G>(rng, 15, 20, 0.2);
  std::vector<G> poses;
  for (int k = 0; k < graph.num_poses(); ++k) poses.push_back(G::Random(rng));
  const double f = pg::sesync_cost(graph, poses);

  optim::Problem problem;
  std::vector<optim::Var<G>> v;
  for (G& x : poses) v.push_back(problem.add_variable(x));
  pg::add_sesync_residuals(problem, graph, v);
  ASSERT_EQ(problem.num_residual_blocks(), static_cast<int>(graph.edges.size()));
  Eigen::VectorXd r;
  ASSERT_TRUE(optim::evaluate(problem, r));
  EXPECT_NEAR(0.5 * r.squaredNorm(), f, 1e-12 * f);

  std::vector<optim::Var<G>> short_vars(v.begin(), v.end() - 1);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::add_sesync_residuals(problem, graph, short_vars); },
      {"posegraph::add_sesync_residuals", "variables for a graph of"}));
}

// LM on the SE-Sync residuals from the chordal start: the analytic Jacobians drive the
// solver to a stationary point (Gtol or Ftol), never above the start.
TYPED_TEST(PoseGraphInit, SesyncResidualsMinimizeFromChordal) {
  using G = TypeParam;
  pg::SyntheticOptions o;
  o.num_poses = 60;
  o.poses_per_lap = 15;
  o.rotation_sigma = 0.05;
  o.translation_sigma = 0.1;
  const pg::Graph<G> graph = pg::make_synthetic_graph<G>(o);
  std::vector<G> poses = pg::chordal_initial(graph);
  const double f0 = pg::sesync_cost(graph, poses);
  optim::Problem problem;
  std::vector<optim::Var<G>> v;
  for (G& x : poses) v.push_back(problem.add_variable(x));
  pg::add_sesync_residuals(problem, graph, v);
  problem.set_constant(v[0]);
  const optim::SparseSummary s = optim::solve_sparse(problem);
  EXPECT_TRUE(s.converged()) << s.message;
  const double f = pg::sesync_cost(graph, poses);
  EXPECT_NEAR(s.final_cost, f, 1e-12 * f);
  EXPECT_LE(f, f0);
}

// ---- chordal initialization --------------------------------------------------------------
// Noiseless graph: the relaxation's minimum (cost 0) is the truth, which is a rotation, so the
// projection changes nothing; two sparse solves of condition ~1e3 on O(3) data: 1e-9.
TYPED_TEST(PoseGraphInit, ChordalRecoversNoiselessGraph) {
  using G = TypeParam;
  std::mt19937_64 rng = liekit_test::make_rng(14);
  pg::Graph<G> graph = random_graph<G>(rng, 40, 40, 0.0);
  for (G& x : graph.initial) x = G::Random(rng);  // garbage but the anchor
  const int anchor = 7;
  graph.initial[anchor] = graph.truth[anchor];
  std::vector<G> x = pg::chordal_initial(graph, anchor);
  ASSERT_EQ(x.size(), graph.truth.size());
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_TRUE(GroupNear(x[k], graph.truth[k], 1e-9));

  // Up to the anchor: another anchor pose A moves every estimate to A truth_a^-1 truth_k.
  const G A = G::Random(rng);
  graph.initial[anchor] = A;
  x = pg::chordal_initial(graph, anchor);
  const G shift = A * graph.truth[anchor].inverse();
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_TRUE(GroupNear(x[k], shift * graph.truth[k], 1e-9));
  }
  EXPECT_TRUE(liekit_test::SameCoeffs(x[anchor], A));  // the anchor is kept, not re-estimated

  // graph.fixed[0] overrides the argument.
  graph.initial = graph.truth;
  graph.initial[3] = A;
  graph.fixed = {3};
  x = pg::chordal_initial(graph, anchor);
  const G shift3 = A * graph.truth[3].inverse();
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_TRUE(GroupNear(x[k], shift3 * graph.truth[k], 1e-9));
  }
}

// The synthetic helix with tiny noise (sigma 1e-10): the chordal estimate is the truth to the
// noise, which after 200 poses' lever arms stays far below 1e-9 in rotation and 1e-7 overall.
TYPED_TEST(PoseGraphInit, ChordalRecoversNearlyNoiselessHelix) {
  using G = TypeParam;
  pg::SyntheticOptions o;
  o.num_poses = 200;
  o.translation_sigma = 1e-10;
  o.rotation_sigma = 1e-10;
  const pg::Graph<G> graph = pg::make_synthetic_graph<G>(o);
  const std::vector<G> x = pg::chordal_initial(graph);
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_TRUE(GroupNear(x[k], graph.truth[k], 1e-7));
  EXPECT_LT(mean_rotation_error(graph.truth, x), 1e-9);
}

// The projection: M = R diag(s) with one negative singular value has nearest rotation R (the
// sign goes to the smallest singular value).  Orthogonal factors of an SVD: 1e-13.
TEST(ChordalInitial, ProjectionFixesTheDeterminant) {
  std::mt19937_64 rng = liekit_test::make_rng(15);
  const Eigen::Matrix3d R = liekit::SO3d::Random(rng).matrix();
  const Eigen::Matrix3d M = R * Eigen::Vector3d(3.0, 2.0, -0.5).asDiagonal();
  EXPECT_TRUE(MatrixNear(pg::detail::project_to_rotation<3>(M), R, 1e-13));
  const Eigen::Matrix2d R2 = liekit::SO2d::Random(rng).matrix();
  const Eigen::Matrix2d M2 = R2 * Eigen::Vector2d(2.0, -0.25).asDiagonal();
  EXPECT_TRUE(MatrixNear(pg::detail::project_to_rotation<2>(M2), R2, 1e-13));
  const Eigen::Matrix3d N = 0.3 * R;  // a positive multiple projects to R
  EXPECT_TRUE(MatrixNear(pg::detail::project_to_rotation<3>(N), R, 1e-13));
}

// Noisy helix, a spoiled odometry start: chordal rotations are far better (factor 5 on the
// mean rotation error, measured ~9x SE2 / ~13x SE3), and LM from them ends no higher than from
// odometry.
TYPED_TEST(PoseGraphInit, ChordalBeatsOdometryOnNoisyGraph) {
  using G = TypeParam;
  pg::SyntheticOptions o;
  o.num_poses = 150;
  o.poses_per_lap = 25;
  o.translation_sigma = 0.05;
  o.rotation_sigma = 0.02;
  o.seed = 3;
  const pg::Graph<G> graph = pg::make_synthetic_graph<G>(o);
  std::vector<G> odometry = spoiled_odometry(graph, 0.05, 4);
  ASSERT_EQ(odometry.size(), graph.truth.size());
  std::vector<G> chordal = pg::chordal_initial(graph);
  const double e_odo = mean_rotation_error(graph.truth, odometry);
  const double e_chordal = mean_rotation_error(graph.truth, chordal);
  EXPECT_LT(e_chordal, 0.2 * e_odo) << "odometry " << e_odo << ", chordal " << e_chordal;

  const optim::SparseSummary s_odo = solve_relative(graph, odometry);
  const optim::SparseSummary s_chordal = solve_relative(graph, chordal);
  EXPECT_TRUE(s_chordal.converged()) << s_chordal.message;
  // Both may reach the same minimum, where the costs agree to the solver's ftol (1e-6).
  EXPECT_LE(s_chordal.final_cost, s_odo.final_cost * (1 + 1e-6))
      << "odometry " << s_odo.final_cost << ", chordal " << s_chordal.final_cost;
  EXPECT_LE(s_chordal.initial_cost, s_odo.initial_cost);
}

// 500 poses, ten laps, odometry spoiled by 0.3 rad per step (drift of radians within a lap):
// LM from odometry stops in a local minimum hundreds of times worse, LM from chordal reaches
// the minimum LM finds from the truth, in fewer iterations.
TYPED_TEST(PoseGraphInit, ChordalAvoidsOdometryLocalMinimum) {
  using G = TypeParam;
  pg::SyntheticOptions o;
  o.num_poses = 500;
  o.poses_per_lap = 50;
  o.translation_sigma = 0.05;
  o.rotation_sigma = 0.02;
  o.seed = 5;
  const pg::Graph<G> graph = pg::make_synthetic_graph<G>(o);
  std::vector<G> odometry = spoiled_odometry(graph, 0.3, 6);
  std::vector<G> chordal = pg::chordal_initial(graph);
  const optim::SparseSummary s_odo = solve_relative(graph, odometry);
  const optim::SparseSummary s_chordal = solve_relative(graph, chordal);
  std::vector<G> truth = graph.truth;
  const optim::SparseSummary s_truth = solve_relative(graph, truth);
  const std::string costs =
      "odometry " + std::to_string(s_odo.final_cost) + " (" + std::to_string(s_odo.iterations) +
      " it), chordal " + std::to_string(s_chordal.final_cost) + " (" +
      std::to_string(s_chordal.iterations) + " it), truth " + std::to_string(s_truth.final_cost);
  // Both stop on ftol: the odometry start at a stationary point, not at an iteration cap
  // (measured: it stays at the same cost with ftol 1e-14 and 2000 iterations).
  ASSERT_TRUE(s_odo.converged()) << s_odo.message;
  ASSERT_TRUE(s_chordal.converged()) << s_chordal.message;
  // Measured ratio ~500 (SE2) / ~340 (SE3); 10 leaves room for another seed's luck.
  EXPECT_GT(s_odo.final_cost, 10 * s_chordal.final_cost) << costs;
  // The chordal start reaches the minimum LM finds from the truth, to the ftol (1e-6) both
  // stop at.
  EXPECT_NEAR(s_chordal.final_cost, s_truth.final_cost, 1e-6 * s_truth.final_cost) << costs;
  EXPECT_LE(s_chordal.iterations, s_odo.iterations) << costs;
}

// ---- posegraph::solve -------------------------------------------------------------------------

pg::Graph<SE3d> torus_graph() {
  pg::GeneratorOptions o;
  o.shape = pg::Shape::Torus;
  o.num_poses = 200;
  o.poses_per_ring = 20;
  o.seed = 4;
  return pg::make_graph<SE3d>(o).graph;
}

// The defaults start from chordal_initial: with no iteration the poses are its estimate, not
// the graph's guess; GraphInitial starts from graph.initial; fixed poses keep their values.
TEST(PosegraphSolveEntry, DefaultStartIsChordal) {
  const pg::PoseGraphOptions defaults;
  EXPECT_EQ(defaults.initialization, pg::Initialization::Chordal);
  EXPECT_EQ(defaults.objective, pg::Objective::Liekit);
  EXPECT_EQ(defaults.loss, nullptr);

  pg::Graph<SE3d> graph = torus_graph();
  const std::vector<SE3d> chordal = pg::chordal_initial(graph);
  // the premise: the graph's guess (odometry) is not the chordal estimate
  ASSERT_GT(graph.initial.back().rminus(chordal.back()).norm(), 1e-3);
  pg::PoseGraphOptions none;
  none.solver.max_iterations = 0;
  const auto at_start = pg::solve(graph, none);
  ASSERT_EQ(at_start.poses.size(), chordal.size());
  for (std::size_t k = 0; k < chordal.size(); ++k) {
    EXPECT_EQ(at_start.poses[k].coeffs(), chordal[k].coeffs()) << k;
  }
  none.initialization = pg::Initialization::GraphInitial;
  const auto from_graph = pg::solve(graph, none);
  for (std::size_t k = 0; k < chordal.size(); ++k) {
    EXPECT_EQ(from_graph.poses[k].coeffs(), graph.initial[k].coeffs()) << k;
  }

  graph.fixed = {0, 57};
  const auto fixed = pg::solve(graph);
  EXPECT_TRUE(fixed.summary.converged()) << fixed.summary.message;
  EXPECT_EQ(fixed.poses[57].coeffs(), graph.initial[57].coeffs());
  EXPECT_EQ(fixed.poses[0].coeffs(), graph.initial[0].coeffs());
}

// solve(graph) with the defaults ends where LM from an explicit chordal start ends, for both
// objectives: same start, same blocks, same gauge (pose 0), so the same cost to rounding.
TEST(PosegraphSolveEntry, DefaultsReachTheCostOfAnExplicitChordalStart) {
  const pg::Graph<SE3d> graph = torus_graph();
  pg::PoseGraphOptions defaults;
  defaults.solver.max_iterations = 200;  // as solve_relative's
  const auto solution = pg::solve(graph, defaults);
  ASSERT_TRUE(solution.summary.converged()) << solution.summary.message;
  std::vector<SE3d> x = pg::chordal_initial(graph);
  const auto s = solve_relative(graph, x);
  ASSERT_TRUE(s.converged()) << s.message;
  // identical arithmetic; 1e-12 relative leaves room for rounding only
  EXPECT_NEAR(solution.summary.final_cost, s.final_cost, 1e-12 * s.final_cost);
  EXPECT_LT(solution.summary.final_cost, solution.summary.initial_cost);

  pg::PoseGraphOptions sesync = defaults;
  sesync.objective = pg::Objective::Sesync;
  const auto solution_sesync = pg::solve(graph, sesync);
  ASSERT_TRUE(solution_sesync.summary.converged()) << solution_sesync.summary.message;
  std::vector<SE3d> y = pg::chordal_initial(graph);
  optim::Problem q;
  std::vector<optim::Var<SE3d>> v;
  for (SE3d& yi : y) v.push_back(q.add_variable(yi));
  q.set_constant(v[0]);
  pg::add_sesync_residuals(q, graph, v);
  ASSERT_TRUE(optim::solve_sparse(q, defaults.solver).converged());
  const double f_explicit = pg::sesync_cost(graph, y);
  EXPECT_NEAR(pg::sesync_cost(graph, solution_sesync.poses), f_explicit, 1e-12 * f_explicit);
}

// ---- errors --------------------------------------------------------------------------------
TEST(ChordalInitial, DisconnectedGraphThrows) {
  std::mt19937_64 rng = liekit_test::make_rng(16);
  pg::Graph<SE2d> graph = random_graph<SE2d>(rng, 10, 0, 0.0);
  // cut the chain between poses 4 and 5
  graph.edges.erase(graph.edges.begin() + 4);
  try {
    pg::chordal_initial(graph);
    FAIL() << "no exception for a disconnected graph";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disconnected"), std::string::npos) << e.what();
  }
  // an isolated pose with no edge at all
  pg::Graph<SE3d> graph3 = random_graph<SE3d>(rng, 5, 2, 0.0);
  graph3.initial.push_back(SE3d::Identity());
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { pg::chordal_initial(graph3); },
                                                  {"posegraph::chordal_initial", "disconnected"}));
}

TEST(ChordalInitial, BadIndicesThrow) {
  std::mt19937_64 rng = liekit_test::make_rng(17);
  const pg::Graph<SE2d> good = random_graph<SE2d>(rng, 6, 2, 0.0);
  // the message names chordal_initial and the bad index
  const auto rejects = [](const pg::Graph<SE2d>& graph, int anchor, const char* what) {
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { pg::chordal_initial(graph, anchor); },
                                                    {"posegraph::chordal_initial", what}));
  };
  rejects(good, 6, "anchor 6 is not a pose");
  rejects(good, -1, "anchor -1 is not a pose");
  pg::Graph<SE2d> bad = good;
  bad.edges.back().j = 6;
  rejects(bad, 0, ", 6) names a pose outside");
  bad = good;
  bad.edges.front().i = -2;
  rejects(bad, 0, "edge (-2, ");
  bad = good;
  bad.fixed = {9};
  rejects(bad, 0, "anchor 9");
  rejects(pg::Graph<SE2d>(), 0, "no poses");
  // a single pose is its own estimate
  pg::Graph<SE2d> one;
  one.initial = {SE2d::Random(rng)};
  const std::vector<SE2d> x = pg::chordal_initial(one);
  ASSERT_EQ(x.size(), 1u);
  EXPECT_TRUE(liekit_test::SameCoeffs(x[0], one.initial[0]));
}

}  // namespace test_posegraph_init

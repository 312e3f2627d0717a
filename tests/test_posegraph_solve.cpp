// Solving pose graphs: the chi^2 report against closed forms, robust losses against outliers
// (with the report finding them), liekit's sparse LM and Ceres on the same Problem giving the
// same answer, SE-Sync's weights from a file's own blocks where the reader repairs its matrix,
// and, where the shared data is present, SE-Sync's certified optima (Rosen et al., IJRR 2019)
// reached with --objective sesync's residuals.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/ceres/residual.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/g2o.hpp"
#include "liekit/posegraph/report.hpp"
#include "liekit/posegraph/sesync.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_throws.hpp"

namespace test_posegraph_solve {

using liekit_test::ThrowsNaming;

namespace pg = liekit::posegraph;
namespace optim = liekit::optim;
using liekit::SE2d;
using liekit::SE3d;

// Closed forms: k = 2 has CDF 1 - exp(-x/2); k = 1 has erf(sqrt(x/2)).  The series and the
// continued fraction are accurate to rounding, the quantile's bisection to 1e-12.
TEST(PosegraphReport, Chi2AgainstClosedForms) {
  for (const double x : {0.01, 0.5, 2.0, 3.9, 10.0, 40.0}) {
    EXPECT_NEAR(pg::chi2_cdf(x, 2), 1 - std::exp(-x / 2), 1e-14) << x;
    EXPECT_NEAR(pg::chi2_cdf(x, 1), std::erf(std::sqrt(x / 2)), 1e-14) << x;
    // k + 2 from k by the recurrence P(a+1, z) = P(a, z) - z^a e^-z / Gamma(a+1), a = k/2.
    for (const int k : {1, 3, 6}) {
      const double a = 0.5 * k, z = 0.5 * x;
      const double step = std::exp(a * std::log(z) - z - std::lgamma(a + 1));
      EXPECT_NEAR(pg::chi2_cdf(x, k + 2), pg::chi2_cdf(x, k) - step, 1e-13) << x << " " << k;
    }
  }
  for (const double p : {0.5, 0.95, 0.999}) {
    EXPECT_NEAR(pg::chi2_quantile(p, 2), -2 * std::log(1 - p), 1e-10) << p;
  }
  EXPECT_EQ(pg::chi2_cdf(0.0, 3), 0.0);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { pg::chi2_quantile(1.0, 3); },
      {"posegraph::chi2_quantile", "p must be in (0, 1), got 1"}));
}

template <class G>
std::vector<optim::Var<G>> build(optim::Problem& p, const pg::Graph<G>& graph, std::vector<G>& x,
                                 std::shared_ptr<const optim::Loss> loss = nullptr) {
  std::vector<optim::Var<G>> v;
  for (G& xi : x) v.push_back(p.add_variable(xi));
  p.set_constant(v[0]);
  for (const auto& e : graph.edges) {
    const int k = optim::add_relative_pose(p, v[static_cast<std::size_t>(e.i)],
                                           v[static_cast<std::size_t>(e.j)], e.measurement,
                                           e.sqrt_information);
    if (loss) p.set_loss(k, loss);
  }
  return v;
}

template <class G>
double rms_error(const std::vector<G>& x, const std::vector<G>& truth) {
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    s += (truth[0].inverse() * truth[i]).rminus(x[0].inverse() * x[i]).squaredNorm();
  }
  return std::sqrt(s / static_cast<double>(x.size()));
}

// 10 % of the loop closures replaced by gross outliers: least squares is dragged away, Cauchy
// is not, and the chi^2 report at the robust estimate names the outliers.
TEST(PosegraphSolve, RobustLossAndOutlierReport) {
  pg::GeneratorOptions o;
  o.shape = pg::Shape::Grid;
  o.num_poses = 400;
  o.cells = 6;
  o.outlier_fraction = 0.1;
  o.seed = 5;
  const auto gen = pg::make_graph<SE2d>(o);
  ASSERT_GT(gen.outliers.size(), 5u);
  const auto& graph = gen.graph;
  // Start from the truth, so each solve ends in the basin its objective makes of it.
  std::vector<SE2d> plain = graph.truth, robust = graph.truth;
  {
    optim::Problem p;
    build(p, graph, plain);
    ASSERT_TRUE(optim::solve_sparse(p).converged());
  }
  {
    optim::Problem p;
    build(p, graph, robust, std::make_shared<optim::CauchyLoss>(3.0));
    ASSERT_TRUE(optim::solve_sparse(p).converged());
  }
  std::vector<SE2d> clean = graph.truth;  // the same graph with the outlier edges dropped
  {
    pg::Graph<SE2d> g = graph;
    g.edges.clear();
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      if (!std::binary_search(gen.outliers.begin(), gen.outliers.end(), static_cast<int>(k))) {
        g.edges.push_back(graph.edges[k]);
      }
    }
    optim::Problem p;
    build(p, g, clean);
    ASSERT_TRUE(optim::solve_sparse(p).converged());
  }
  const double e_plain = rms_error(plain, graph.truth), e_robust = rms_error(robust, graph.truth),
               e_clean = rms_error(clean, graph.truth);
  // The robust estimate is about as good as one without the outliers, least squares is not.
  EXPECT_LT(e_robust, 1.5 * e_clean);
  EXPECT_GT(e_plain, 3 * e_clean);

  const auto report = pg::edge_report(graph, robust);
  EXPECT_NEAR(report.threshold, pg::chi2_quantile(0.999, 3), 1e-12);
  // Every outlier is found (they are >= 10 sqrt(dof) away); at 0.999 about 0.1 % of the inliers
  // are flagged by chance: allow a few.
  for (const int k : gen.outliers) {
    EXPECT_TRUE(std::binary_search(report.outliers.begin(), report.outliers.end(), k)) << k;
  }
  EXPECT_LE(report.outliers.size(), gen.outliers.size() + 4);
}

// The same Problem through optim::to_ceres: same minimum as liekit's solver.
TEST(PosegraphSolve, LiekitAndCeresAgree) {
  pg::GeneratorOptions o;
  o.shape = pg::Shape::Sphere;
  o.num_poses = 300;
  o.poses_per_ring = 20;
  o.seed = 3;
  const auto gen = pg::make_graph<SE3d>(o);
  std::vector<SE3d> a = gen.graph.initial, b = gen.graph.initial;
  optim::Problem pa, pb;
  build(pa, gen.graph, a);
  build(pb, gen.graph, b);
  optim::SparseOptions so;
  so.ftol = 1e-14;
  so.xtol = 1e-14;
  const auto sa = optim::solve_sparse(pa, so);
  ASSERT_TRUE(sa.converged()) << sa.message;

  ceres::Problem cp;
  optim::to_ceres<SE3d>(pb, cp);
  ceres::Solver::Options co;
  co.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  co.function_tolerance = 1e-14;
  co.parameter_tolerance = 1e-14;
  co.max_num_iterations = 100;
  ceres::Solver::Summary sb;
  ceres::Solve(co, &cp, &sb);
  ASSERT_TRUE(sb.IsSolutionUsable()) << sb.BriefReport();
  // Ceres' cost is 0.5 |r|^2 as liekit's; both stop at 1e-14 relative changes.
  EXPECT_NEAR(sb.final_cost, sa.final_cost, 1e-10 * sa.final_cost);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, a[i].rminus(b[i]).norm());
  EXPECT_LT(worst, 1e-6);
}

// liekit and Ceres (through to_ceres, same blocks) reach the same final cost to 1e-6 relative on
// every shared file and on generated graphs.  Both run to a relative cost decrease of 1e-10, so
// the comparison is not limited by where each stops.
template <class G>
void same_cost(const pg::Graph<G>& graph, const std::string& name) {
  std::vector<G> a = graph.initial, b = graph.initial;
  optim::Problem pa, pb;
  build(pa, graph, a);
  build(pb, graph, b);
  optim::SparseOptions so;
  so.ftol = 1e-10;
  so.max_iterations = 200;
  const auto sa = optim::solve_sparse(pa, so);
  ASSERT_TRUE(sa.converged()) << name << ": " << sa.message;
  ceres::Problem cp;
  optim::to_ceres<G>(pb, cp);
  ceres::Solver::Options co;
  co.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  co.function_tolerance = 1e-10;
  co.max_num_iterations = 200;
  ceres::Solver::Summary sb;
  ceres::Solve(co, &cp, &sb);
  ASSERT_TRUE(sb.IsSolutionUsable()) << name << ": " << sb.BriefReport();
  EXPECT_NEAR(sb.final_cost, sa.final_cost, 1e-6 * sa.final_cost) << name;
}

class SharedFile : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedFile, LiekitAndCeresReachTheSameCost) {
  const std::filesystem::path path =
      std::filesystem::path(LIEKIT_SHARED_DATA_DIR) / "posegraph" / GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  if (pg::g2o_dimension(path.string()) == 2) {
    same_cost(pg::read_g2o<SE2d>(path.string()).graph, GetParam());
  } else {
    same_cost(pg::read_g2o<SE3d>(path.string()).graph, GetParam());
  }
}

#ifndef LIEKIT_TEST_LITE
INSTANTIATE_TEST_SUITE_P(All, SharedFile,
                         ::testing::Values("input_M3500_g2o.g2o", "intel.g2o", "sphere2500.g2o",
                                           "parking-garage.g2o", "tinyGrid3D.g2o"));
#else
// The sanitizer build solves the smallest 2D and 3D files: the others take the same code paths
// and the most time there (parking-garage 36 s, sphere2500 11 s, M3500 6 s).
INSTANTIATE_TEST_SUITE_P(All, SharedFile, ::testing::Values("intel.g2o", "tinyGrid3D.g2o"));
#endif

TEST(PosegraphSolve, LiekitAndCeresReachTheSameCostOnGeneratedGraphs) {
  pg::GeneratorOptions o;
  o.num_poses = 1000;
  o.seed = 8;
  o.shape = pg::Shape::Manhattan;
  same_cost(pg::make_graph<SE2d>(o).graph, "manhattan 2D");
  o.shape = pg::Shape::Torus;
  same_cost(pg::make_graph<SE3d>(o).graph, "torus 3D");
  o.shape = pg::Shape::Grid;
  same_cost(pg::make_graph<SE3d>(o).graph, "grid 3D");
}

// ---- SE-Sync's weights from the file's blocks ------------------------------------------------

// SE-Sync's formulas (sesync.hpp's top) on the blocks of Omega, by explicit inverses.
template <class G>
pg::SesyncWeights weights_of_blocks(const typename G::Jacobian& omega) {
  constexpr int d = G::PointDim, r = G::Dof - d;
  const Eigen::Matrix<double, d, d> T = omega.template topLeftCorner<d, d>();
  const Eigen::Matrix<double, r, r> R = omega.template bottomRightCorner<r, r>();
  const double kappa = d == 2 ? R(0, 0) : 3.0 / (2.0 * R.inverse().trace());
  return {kappa, d / T.inverse().trace()};
}

// A file whose edge information has positive-definite translation and rotation blocks but is
// indefinite through its cross terms: the reader repairs it for liekit's objective (positive
// definite, L^T L = Omega), SE-Sync's weights and cost are those of the file's blocks.
// upper: the file's upper triangle; angle: the measured rotation (the poses are the identity).
template <class G>
void expect_weights_from_file_blocks(const std::string& text, double angle) {
  std::istringstream in(text);
  const auto file = pg::read_g2o<G>(in, "cross.g2o");
  ASSERT_EQ(file.warnings.size(), 1u);  // the repair
  const pg::Edge<G>& e = file.graph.edges.at(0);
  ASSERT_TRUE(e.information_in_file.has_value());
  const typename G::Jacobian& omega_file = *e.information_in_file;
  // the premise: the file's matrix is indefinite, its blocks are not
  using Solver = Eigen::SelfAdjointEigenSolver<typename G::Jacobian>;
  ASSERT_LT(Solver(omega_file).eigenvalues()(0), -1.0);
  const pg::SesyncWeights expected = weights_of_blocks<G>(omega_file);
  ASSERT_GT(expected.kappa, 0);
  ASSERT_GT(expected.tau, 0);

  // the repaired matrix: positive definite, its square root exact (a few eps of |Omega|)
  EXPECT_GT(Solver(e.information).eigenvalues()(0), 0);
  const typename G::Jacobian ltl = e.sqrt_information.transpose() * e.sqrt_information;
  EXPECT_LT((ltl - e.information).norm(), 1e-13 * e.information.norm());

  // 3x3 inverses of well-conditioned blocks (condition < 10) agree to a few eps
  const pg::SesyncWeights w = pg::sesync_weights(e);
  EXPECT_NEAR(w.kappa, expected.kappa, 1e-13 * expected.kappa);
  EXPECT_NEAR(w.tau, expected.tau, 1e-13 * expected.tau);
  // the repaired blocks give other weights (measured: 15 % off in SE2, 1.5x and 2.3x in SE3)
  const pg::SesyncWeights repaired = weights_of_blocks<G>(e.information);
  EXPECT_GT(std::abs(repaired.kappa - expected.kappa) + std::abs(repaired.tau - expected.tau),
            0.1 * (expected.kappa + expected.tau));

  // f at the identity poses, t_ij = (1, 0, 0): tau |t_ij|^2 + kappa |I - R_ij|_F^2, and
  // |I - R(a)|_F^2 = 4 (1 - cos a) in 2D and for a turn about one axis in 3D
  const double f = pg::sesync_cost(file.graph, file.graph.initial);
  const double f_expected = expected.tau + expected.kappa * 4 * (1 - std::cos(angle));
  EXPECT_NEAR(f, f_expected, 1e-13 * f_expected);
}

TEST(SesyncWeights, FromTheFileBlocksWhenTheReaderRepairsSE2) {
  // translation block [[2, 0.5], [0.5, 3]], rotation 5, cross terms (4, 4): Schur complement
  // 5 - 64 / 5.75 < 0
  expect_weights_from_file_blocks<SE2d>(
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0.3 2 0.5 4 3 4 5\n", 0.3);
}

TEST(SesyncWeights, FromTheFileBlocksWhenTheReaderRepairsSE3) {
  // translation block [[2, 0.5, 0], [0.5, 3, 0], [0, 0, 4]], rotation [[5, 1, 0], [1, 6, 0],
  // [0, 0, 7]], cross block 10 I: its Schur complement R - 100 T^-1 is negative definite
  std::ostringstream s;
  s.precision(17);
  s << "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n"
    << "EDGE_SE3:QUAT 0 1 1 0 0 0 0 " << std::sin(0.2) << ' ' << std::cos(0.2)
    << " 2 0.5 0 10 0 0 3 0 0 10 0 4 0 0 10 5 1 0 6 0 7\n";
  expect_weights_from_file_blocks<SE3d>(s.str(), 0.4);
}

// SE-Sync's certified optima, to the 4 digits the paper prints (../shared/data/posegraph).
template <class G>
void certified(const char* name, double f_star) {
  const std::filesystem::path path =
      std::filesystem::path(LIEKIT_SHARED_DATA_DIR) / "posegraph" / name;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const auto file = pg::read_g2o<G>(path.string());
  std::vector<G> x = file.graph.initial;
  optim::Problem p;
  std::vector<optim::Var<G>> v;
  for (G& xi : x) v.push_back(p.add_variable(xi));
  p.set_constant(v[0]);
  pg::add_sesync_residuals(p, file.graph, v);
  optim::SparseOptions o;
  o.max_iterations = 200;
  ASSERT_TRUE(optim::solve_sparse(p, o).converged());
  const double f = pg::sesync_cost(file.graph, x);
  // 4 significant digits: |f - f*| <= half a unit in the 4th digit.
  const double unit = std::pow(10.0, std::floor(std::log10(f_star)) - 3);
  EXPECT_LE(std::abs(f - f_star), 0.5 * unit) << name << ": " << f;
}

TEST(PosegraphSolve, SesyncOptimumIntel) {
  certified<SE2d>("intel.g2o", 52.35);
}
TEST(PosegraphSolve, SesyncOptimumGarage) {
  certified<SE3d>("parking-garage.g2o", 1.263);
}

}  // namespace test_posegraph_solve

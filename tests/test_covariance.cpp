// optim::Covariance (reference notes (17.10)): the blocks of (J^T J)^-1 at a solution, against
// J computed independently (liekit::numerical_jacobian of the stacked residual vector, written
// here without the Problem's evaluator), by both methods; the gauge-free case (failure without
// pseudo_inverse, the Moore-Penrose inverse with it); the argument and evaluation errors; and a
// seeded Monte Carlo check that the covariance is that of the estimate.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "liekit/ceres/problem_autodiff.hpp"
#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/covariance.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/problem.hpp"
#include "test_throws.hpp"

namespace test_covariance {

using liekit_test::ThrowsNaming;

using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;
using liekit::R3d;
using liekit::Rebind;
using liekit::SE2d;
using liekit::SE3d;
using liekit::optim::add_autodiff_residual;
using liekit::optim::Covariance;
using liekit::optim::CovarianceOptions;
using liekit::optim::Problem;
using liekit::optim::Var;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Method = CovarianceOptions::Method;

// Covariance against the inverse of J^T J from numerical_jacobian: the Richardson-extrapolated
// central differences have a relative error ~eps^(4/5) ~ 3e-13 in J (1e-10 allowed by Tol::fd of
// test_kit.hpp), so ~1e-10 in J^T J, amplified by cond(J^T J) (asserted below 1e3 for the
// problems here; 129 measured) in the inverse: 1e-6 relative leaves a margin of 10 (4e-13
// measured).  "Relative" is to the
// natural size of a block, sqrt(|C_aa| |C_bb|) (Cauchy-Schwarz for a covariance).
constexpr double kNumericalTol = 1e-6;
// Dense (eigendecomposition) against sparse (Cholesky solves) on the same J: each is exact to
// ~cond * eps ~ 1e-13 relative (5e-15 measured).
constexpr double kMethodsTol = 1e-10;

// r = W log(Z^-1 a^-1 b), W = diag(w): a relative pose measurement, whitened.
struct Between {
  SE3d z;
  Vector6d w;
  template <class T>
  bool operator()(const Rebind<SE3d, T>& a, const Rebind<SE3d, T>& b, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(r);
    out = (z.cast<T>().inverse() * a.inverse() * b).log().cwiseProduct(w.cast<T>());
    return true;
  }
};

// r = (x^-1 l - m) / sigma: a landmark seen from a pose.
struct Landmark {
  Vector3d m;
  double sigma;
  template <class T>
  bool operator()(const Rebind<SE3d, T>& x, const Rebind<R3d, T>& l, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = (x.inverse() * l.coeffs() - m.cast<T>()) / sigma;
    return true;
  }
};

// A loop of poses with relative measurements (k, k+1) and a closure (last, 0), and landmarks
// each seen from a few poses.
struct Graph {
  struct Edge {
    int a, b;
    SE3d z;
  };
  struct Observation {
    int pose, point;
    Vector3d m;
  };
  std::vector<SE3d> poses;
  std::vector<R3d> points;
  std::vector<Edge> edges;
  std::vector<Observation> observations;
  Vector6d w;  // 1 / sigma of the edges: 0.1 m, 0.05 rad
  double sigma_point = 0.2;
};

Vector6d random_tangent(std::mt19937_64& urbg, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  Vector6d v;
  for (int i = 0; i < 6; ++i) v(i) = n(urbg);
  return v;
}

Graph make_graph(int num_poses, bool with_points, std::uint64_t seed) {
  std::mt19937_64 urbg(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Graph g;
  g.w << 10, 10, 10, 20, 20, 20;
  // Poses on a circle of radius 2, turning 2 pi / n per step.
  const double step = 2.0 * std::numbers::pi / num_poses;
  std::vector<SE3d> truth;
  for (int k = 0; k < num_poses; ++k) {
    Vector6d a;
    a << 2.0 * std::cos(k * step), 2.0 * std::sin(k * step), 0.1 * k, 0.05, -0.03, k * step;
    truth.push_back(SE3d::exp(a));
  }
  for (int k = 0; k < num_poses; ++k) {
    const int b = (k + 1) % num_poses;
    Vector6d n = random_tangent(urbg, 1.0).cwiseQuotient(g.w);
    g.edges.push_back({k, b, truth[k].inverse() * truth[b] * SE3d::exp(n)});
  }
  if (with_points) {
    const std::vector<Vector3d> points = {{1.0, 1.0, 0.5}, {-1.0, -0.5, 0.2}};
    const std::vector<std::vector<int>> seen_from = {{0, 1, 2}, {2, 3, 4}};
    for (std::size_t j = 0; j < points.size(); ++j) {
      g.points.push_back(R3d::from_coeffs_unchecked(points[j] + Vector3d(0.3, -0.2, 0.1)));
      for (const int k : seen_from[j]) {
        const double n1 = noise(urbg), n2 = noise(urbg), n3 = noise(urbg);
        const Vector3d m = truth[k].inverse() * points[j] + g.sigma_point * Vector3d(n1, n2, n3);
        g.observations.push_back({k, static_cast<int>(j), m});
      }
    }
  }
  // Start: the truth, perturbed.
  for (const SE3d& x : truth) g.poses.push_back(x * SE3d::exp(random_tangent(urbg, 0.05)));
  return g;
}

// The Problem of a graph: poses then points in order of addition (so variable i is pose i for
// i < poses.size()), pose 0 constant if asked.
struct GraphProblem {
  Problem problem;
  std::vector<Var<SE3d>> poses;
  std::vector<Var<R3d>> points;
};

void build(Graph& g, bool first_constant, GraphProblem& out) {
  for (SE3d& x : g.poses) out.poses.push_back(out.problem.add_variable(x));
  for (R3d& l : g.points) out.points.push_back(out.problem.add_variable(l));
  if (first_constant) out.problem.set_constant(out.poses[0]);
  for (const Graph::Edge& e : g.edges) {
    add_autodiff_residual<6>(out.problem, Between{e.z, g.w},
                             out.poses[static_cast<std::size_t>(e.a)],
                             out.poses[static_cast<std::size_t>(e.b)]);
  }
  for (const Graph::Observation& o : g.observations) {
    add_autodiff_residual<3>(out.problem, Landmark{o.m, g.sigma_point},
                             out.poses[static_cast<std::size_t>(o.pose)],
                             out.points[static_cast<std::size_t>(o.point)]);
  }
}

// The residual vector of g at its values (+) d, in the layout of the Problem (rows by block in
// order of addition, columns by free variable), evaluated from the functors in double: nothing
// of optim::Problem's evaluation or of the Jets is used.
template <int Rows, int Free>
Eigen::Matrix<double, Rows, 1> stacked_residuals(const Graph& g, bool first_constant,
                                                 const Eigen::Matrix<double, Free, 1>& d) {
  std::vector<SE3d> x = g.poses;
  int offset = 0;
  for (std::size_t k = first_constant ? 1 : 0; k < x.size(); ++k, offset += 6) {
    x[k] = g.poses[k] * SE3d::exp(d.template segment<6>(offset));
  }
  std::vector<R3d> l;
  for (const R3d& p : g.points) {
    l.push_back(R3d::from_coeffs_unchecked(p.coeffs() + d.template segment<3>(offset)));
    offset += 3;
  }
  EXPECT_EQ(offset, Free);
  Eigen::Matrix<double, Rows, 1> r;
  int row = 0;
  for (const Graph::Edge& e : g.edges) {
    Between{e.z, g.w}.operator()<double>(x[static_cast<std::size_t>(e.a)],
                                         x[static_cast<std::size_t>(e.b)], r.data() + row);
    row += 6;
  }
  for (const Graph::Observation& o : g.observations) {
    Landmark{o.m, g.sigma_point}.operator()<double>(
        x[static_cast<std::size_t>(o.pose)], l[static_cast<std::size_t>(o.point)], r.data() + row);
    row += 3;
  }
  EXPECT_EQ(row, Rows);
  return r;
}

template <int Rows, int Free>
MatrixXd numerical_stacked_jacobian(const Graph& g, bool first_constant) {
  const Eigen::Matrix<double, Free, 1> zero = Eigen::Matrix<double, Free, 1>::Zero();
  return liekit::numerical_jacobian(
      [&](const Eigen::Matrix<double, Free, 1>& d) {
        return stacked_residuals<Rows, Free>(g, first_constant, d);
      },
      zero);
}

// Tangent offset and size of variable v in the layout above.
struct Layout {
  int num_poses;
  bool first_constant;
  int offset(int v) const {
    const int free_poses = num_poses - (first_constant ? 1 : 0);
    if (v < num_poses) return 6 * (v - (first_constant ? 1 : 0));
    return 6 * free_poses + 3 * (v - num_poses);
  }
  int dof(int v) const { return v < num_poses ? 6 : 3; }
  MatrixXd block(const MatrixXd& C, int a, int b) const {
    return C.block(offset(a), offset(b), dof(a), dof(b));
  }
};

double scale(const MatrixXd& C, const Layout& layout, int a, int b) {
  return std::sqrt(layout.block(C, a, a).norm() * layout.block(C, b, b).norm());
}

liekit::optim::SparseOptions tight() {
  liekit::optim::SparseOptions o;
  o.ftol = 1e-15;
  o.gtol = 1e-14;
  o.xtol = 1e-14;
  o.max_iterations = 500;
  return o;
}

// 5 poses (pose 0 constant), 5 edges, 2 landmarks seen 3 times each: 48 residuals, 30 unknowns.
constexpr int kPoses = 5, kRows = 5 * 6 + 6 * 3, kFree = 4 * 6 + 2 * 3;

TEST(Covariance, BlocksAreThoseOfTheInverseOfJtJ) {
  Graph g = make_graph(kPoses, true, 7);
  GraphProblem gp;
  build(g, true, gp);
  ASSERT_EQ(gp.problem.num_residuals(), kRows);
  ASSERT_EQ(gp.problem.tangent_dim(), kFree);
  const auto summary = liekit::optim::solve_sparse(gp.problem, tight());
  ASSERT_TRUE(summary.converged()) << summary.message;

  const MatrixXd J = numerical_stacked_jacobian<kRows, kFree>(g, true);
  const MatrixXd H = J.transpose() * J;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(H);
  const double cond = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  ASSERT_LT(cond, 1e3);  // the amplification kNumericalTol allows for
  const MatrixXd C = H.ldlt().solve(MatrixXd::Identity(kFree, kFree));
  const Layout layout{kPoses, true};

  // Variables: poses 0..4, then points 5, 6.  Diagonal, pose-pose, pose-point, point-point and
  // point-pose blocks.
  const std::vector<std::pair<int, int>> pairs = {{1, 1}, {1, 3}, {4, 2}, {4, 5},
                                                  {6, 6}, {5, 6}, {6, 2}};
  Covariance dense(CovarianceOptions{.method = Method::Dense});
  Covariance sparse(CovarianceOptions{.method = Method::Sparse});
  ASSERT_TRUE(dense.compute(gp.problem, pairs)) << dense.message();
  ASSERT_TRUE(sparse.compute(gp.problem, pairs)) << sparse.message();
  for (const auto& [a, b] : pairs) {
    SCOPED_TRACE(testing::Message() << "block (" << a << ", " << b << ")");
    const MatrixXd expected = layout.block(C, a, b);
    const double s = scale(C, layout, a, b);
    const MatrixXd D = dense.block(a, b), S = sparse.block(a, b);
    ASSERT_EQ(D.rows(), layout.dof(a));
    ASSERT_EQ(D.cols(), layout.dof(b));
    EXPECT_LT((D - expected).norm(), kNumericalTol * s);
    EXPECT_LT((S - expected).norm(), kNumericalTol * s);
    EXPECT_LT((D - S).norm(), kMethodsTol * s);
    if (a != b) {
      // The reverse block is the transpose of the stored one: exactly.
      EXPECT_TRUE(dense.block(b, a) == D.transpose());
      EXPECT_TRUE(sparse.block(b, a) == S.transpose());
    } else {
      // Diagonal blocks are symmetrized: exactly symmetric.
      EXPECT_EQ(D, D.transpose());
      EXPECT_EQ(S, S.transpose());
    }
  }
  // The typed accessor.
  const Eigen::Matrix<double, 6, 3> P = sparse.block(gp.poses[4], gp.points[0]);
  EXPECT_TRUE(P == sparse.block(4, 5));

  // Both orders requested: from separate solves in the sparse method, transposes to rounding.
  ASSERT_TRUE(sparse.compute(gp.problem, {{2, 5}, {5, 2}})) << sparse.message();
  EXPECT_LT((sparse.block(2, 5) - sparse.block(5, 2).transpose()).norm(),
            kMethodsTol * scale(C, layout, 2, 5));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(  // not requested this time
      [&] { sparse.block(1, 1); }, {"optim::Covariance", "block (1, 1)"}));

  // The Eigen backend gives the same blocks as the default (CHOLMOD when built with it).
  Covariance ldlt(CovarianceOptions{.method = Method::Sparse,
                                    .linear_solver = liekit::optim::SparseLinearSolver::EigenLDLT});
  ASSERT_TRUE(ldlt.compute(gp.problem, pairs)) << ldlt.message();
  for (const auto& [a, b] : pairs) {
    EXPECT_LT((ldlt.block(a, b) - dense.block(a, b)).norm(), kMethodsTol * scale(C, layout, a, b));
  }
}

// 4 poses in a loop, nothing constant: J^T J has the 6-dimensional null space of the gauge
// x_k -> g x_k.
constexpr int kGaugePoses = 4, kGaugeRows = 4 * 6, kGaugeFree = 4 * 6;

TEST(Covariance, GaugeFreeProblem) {
  Graph g = make_graph(kGaugePoses, false, 8);
  GraphProblem gp;
  build(g, false, gp);
  ASSERT_EQ(gp.problem.tangent_dim(), kGaugeFree);
  const std::vector<std::pair<int, int>> pairs = {{0, 0}, {1, 3}, {2, 2}};

  Covariance dense(CovarianceOptions{.method = Method::Dense});
  EXPECT_FALSE(dense.compute(gp.problem, pairs));
  EXPECT_FALSE(dense.message().empty());
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(  // nothing is kept
      [&] { dense.block(0, 0); }, {"optim::Covariance", "block (0, 0)"}));
  for (const auto solver :
       {liekit::optim::SparseLinearSolver::EigenLDLT, liekit::optim::SparseLinearSolver::Cholmod}) {
    if (solver == liekit::optim::SparseLinearSolver::Cholmod && !liekit::optim::has_cholmod()) {
      continue;
    }
    SCOPED_TRACE(liekit::optim::to_string(solver));
    Covariance sparse(CovarianceOptions{.method = Method::Sparse, .linear_solver = solver});
    EXPECT_FALSE(sparse.compute(gp.problem, pairs));
    EXPECT_FALSE(sparse.message().empty());
  }

  // The pseudo-inverse: (J^T J)^+ = V S^-2 V^T over the nonzero singular values of J, from an
  // SVD of the numerical J.  Its null singular values are at the level of the error of the
  // numerical J (~1e-12 relative), the others above 1e-2 relative: the cut at 1e-6 separates
  // them.
  Covariance pinv(CovarianceOptions{.method = Method::Dense, .pseudo_inverse = true});
  ASSERT_TRUE(pinv.compute(gp.problem, pairs)) << pinv.message();
  const MatrixXd J = numerical_stacked_jacobian<kGaugeRows, kGaugeFree>(g, false);
  const Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeFullV);
  const VectorXd& s = svd.singularValues();  // descending
  int rank = 0;
  while (rank < s.size() && s(rank) > 1e-6 * s(0)) ++rank;
  ASSERT_EQ(rank, kGaugeFree - 6);
  EXPECT_GT(s(rank - 1), 1e-2 * s(0));
  EXPECT_LT(s(rank), 1e-10 * s(0));
  const MatrixXd V = svd.matrixV().leftCols(rank);
  const MatrixXd C = V * s.head(rank).cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose();
  // Perturbation of the pseudo-inverse: the same cond * 1e-10 as kNumericalTol, with the
  // condition number over the nonzero spectrum ((s_0 / s_rank-1)^2 < 1e4) and the null space
  // moved by the J error over the gap, ~1e-12 / 1e-2: 1e-6 holds.
  const Layout layout{kGaugePoses, false};
  for (const auto& [a, b] : pairs) {
    SCOPED_TRACE(testing::Message() << "block (" << a << ", " << b << ")");
    EXPECT_LT((pinv.block(a, b) - layout.block(C, a, b)).norm(),
              kNumericalTol * scale(C, layout, a, b));
  }
  // The gauge directions get no variance: the full pseudo-inverse annihilates the null space
  // (that of the numerical J is off by its error over the spectral gap, ~1e-12 / 10: 1e-8).
  std::vector<std::pair<int, int>> all;
  for (int a = 0; a < kGaugePoses; ++a) {
    for (int b = 0; b < kGaugePoses; ++b) all.emplace_back(a, b);
  }
  ASSERT_TRUE(pinv.compute(gp.problem, all)) << pinv.message();
  MatrixXd full(kGaugeFree, kGaugeFree);
  for (const auto& [a, b] : all) full.block(6 * a, 6 * b, 6, 6) = pinv.block(a, b);
  const MatrixXd null_space = svd.matrixV().rightCols(6);
  EXPECT_LT((full * null_space).norm(), 1e-8 * full.norm());
}

// r = the first coefficient of x, or NaN / a failure when told so.
struct Sabotage {
  const int* mode;  // 0: fine, 1: NaN, 2: returns false
  template <class T>
  bool operator()(const Rebind<SE3d, T>& x, T* r) const {
    r[0] = *mode == 1 ? T(std::numeric_limits<double>::quiet_NaN()) : x.coeffs()(0);
    return *mode != 2;
  }
};

TEST(Covariance, ErrorsAndFailures) {
  Graph g = make_graph(kPoses, true, 9);
  GraphProblem gp;
  build(g, true, gp);
  int mode = 0;
  add_autodiff_residual<1>(gp.problem, Sabotage{&mode}, gp.poses[1]);
  for (const Method method : {Method::Dense, Method::Sparse}) {
    SCOPED_TRACE(method == Method::Dense ? "dense" : "sparse");
    Covariance cov(CovarianceOptions{.method = method});
    mode = 0;
    EXPECT_TRUE(cov.compute(gp.problem, {{1, 2}})) << cov.message();
    EXPECT_TRUE(cov.message().empty());
    // Pose 0 is constant: no covariance, in either position; unknown variables likewise.
    const auto rejects = [&](const std::vector<std::pair<int, int>>& pairs, const char* what) {
      EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { cov.compute(gp.problem, pairs); },
                                                      {"optim::Covariance", what}));
    };
    rejects({{0, 1}}, "variable 0 is constant");
    rejects({{2, 2}, {1, 0}}, "variable 0 is constant");
    rejects({{1, 7}}, "variable 7 is not in the problem");
    rejects({{-1, 1}}, "variable -1 is not in the problem");
    mode = 1;
    EXPECT_FALSE(cov.compute(gp.problem, {{1, 2}}));
    EXPECT_FALSE(cov.message().empty());
    EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { cov.block(1, 2); },
                                                    {"optim::Covariance", "block (1, 2)"}));
    mode = 2;
    EXPECT_FALSE(cov.compute(gp.problem, {{1, 2}}));
    EXPECT_FALSE(cov.message().empty());
    mode = 0;
    EXPECT_TRUE(cov.compute(gp.problem, {{1, 2}})) << cov.message();  // recovers
  }
}

// ---- Monte Carlo -----------------------------------------------------------------------------

// r = (x p - m) / sigma: a known 2D point p seen at m; 3 of them fix an SE2 pose.
// Analytic (Jets cost ~100x more in the sanitizer builds, and 2000 solves are made):
// d/dd (x exp(d) p) at d = 0 is [R, R J p] with J the rotation by pi/2.
struct Point2 {
  Vector2d p;
  const Vector2d* m;
  double sigma;
  bool operator()(const SE2d& x, Vector2d& r, Eigen::Matrix<double, 2, 3>* J) const {
    r = (x * p - *m) / sigma;
    if (J != nullptr) {
      const Eigen::Matrix2d R = x.rotation_matrix();
      J->leftCols<2>() = R / sigma;
      J->col(2) = R * Vector2d(-p.y(), p.x()) / sigma;
    }
    return true;
  }
};

// The spread of x* (-) x_true over noise samples is the computed covariance.  With
// r = (R p + t - m) / sigma, J^T J does not depend on x (R^T R = I), so the covariance at any
// sample's solution is the same; sigma = 0.01 keeps the estimate linear in the noise to ~1e-2
// relative.  2000 samples: the sample variance has a relative standard error sqrt(2 / 2000) =
// 3.2%, so 10% is three standard errors; a correlation coefficient, at most
// (1 - rho^2) / sqrt(2000) = 0.022, so 0.08 is more than three.  The mean is zero to first
// order: within 4 standard errors, 4 sqrt(C_ii / 2000).  Seeded, so deterministic anyway.
// Measured: variance ratios 0.98, 0.97, 0.99; correlations within 0.035; means within 1.5
// standard errors.
TEST(Covariance, MonteCarlo) {
  std::mt19937_64 urbg(10);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sigma = 0.01;
  Eigen::Vector3d a(0.5, -1.0, 0.7);
  const SE2d x_true = SE2d::exp(a);
  const std::vector<Vector2d> points = {{1.0, 0.0}, {0.0, 2.0}, {-1.5, -0.5}};
  std::vector<Vector2d> seen(points.size());
  SE2d x = x_true;
  Problem problem;
  const Var<SE2d> v = problem.add_variable(x);
  for (std::size_t k = 0; k < points.size(); ++k) {
    seen[k] = x_true * points[k];
    problem.add_analytic_residual<2>(Point2{points[k], &seen[k], sigma}, v);
  }
  {  // the hand-written Jacobian (as Tol::fd in test_kit.hpp, relative to its size ~300)
    const Point2 f{points[1], &seen[1], sigma};
    Vector2d r;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(f(x, r, &J));
    const auto r_of = [&](const SE2d& y) {
      Vector2d out;
      f(y, out, nullptr);
      return out;
    };
    EXPECT_LT((J - liekit::numerical_jacobian(r_of, x)).norm(), 1e-10 * J.norm());
  }
  Covariance dense(CovarianceOptions{.method = Method::Dense});
  Covariance sparse(CovarianceOptions{.method = Method::Sparse});
  ASSERT_TRUE(dense.compute(problem, {{v.index, v.index}})) << dense.message();
  ASSERT_TRUE(sparse.compute(problem, {{v.index, v.index}})) << sparse.message();
  const Eigen::Matrix3d C = dense.block(v, v);
  EXPECT_LT((C - sparse.block(v, v)).norm(), kMethodsTol * C.norm());

  liekit::optim::Options options;
  options.ftol = options.xtol = 1e-10;  // x* to ~1e-10 relative: far below the statistics
  constexpr int kSamples = 2000;
  std::vector<Eigen::Vector3d> errors;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double n1 = n(urbg), n2 = n(urbg);
      seen[k] = x_true * points[k] + sigma * Vector2d(n1, n2);
    }
    x = x_true;
    const auto summary = liekit::optim::solve_dense(problem, options);
    ASSERT_TRUE(summary.converged()) << summary.message;
    errors.push_back(x.rminus(x_true));
    mean += errors.back();
  }
  mean /= kSamples;
  Eigen::Matrix3d sample = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& e : errors) sample += (e - mean) * (e - mean).transpose();
  sample /= kSamples - 1;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sample(i, i) / C(i, i), 1.0, 0.1) << "variance " << i;
    EXPECT_LT(std::abs(mean(i)), 4.0 * std::sqrt(C(i, i) / kSamples)) << "mean " << i;
    for (int j = 0; j < i; ++j) {
      const double rho = C(i, j) / std::sqrt(C(i, i) * C(j, j));
      const double rho_sample = sample(i, j) / std::sqrt(sample(i, i) * sample(j, j));
      EXPECT_NEAR(rho_sample, rho, 0.08) << "correlation " << i << ", " << j;
    }
  }
}

}  // namespace test_covariance

// The sparse Levenberg-Marquardt (optim/lm_sparse.hpp): agreement with the dense solver on pose
// graphs, the backends against each other, stationarity of the result, rank-deficient systems,
// NaN and domain errors, option checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/loss.hpp"
#include "liekit/optim/normal_equations.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_throws.hpp"

namespace test_lm_sparse {

using liekit_test::ThrowsNaming;

using liekit::R1d;
using liekit::SE2d;
using liekit::SE3d;
namespace optim = liekit::optim;
using Solver = optim::SparseLinearSolver;
using Ordering = optim::SparseOrdering;
using Factorization = optim::CholmodFactorization;

R1d scalar(double v) {
  return R1d::from_vector(Eigen::Matrix<double, 1, 1>(v));
}

template <class G>
struct PoseGraph {
  std::vector<G> x;
  optim::Problem problem;

  PoseGraph(const liekit::posegraph::Graph<G>& graph, bool fix_first) : x(graph.initial) {
    std::vector<optim::Var<G>> v;
    for (G& xi : x) v.push_back(problem.add_variable(xi));
    for (const auto& e : graph.edges) {
      optim::add_relative_pose(problem, v[static_cast<std::size_t>(e.i)],
                               v[static_cast<std::size_t>(e.j)], e.measurement, e.sqrt_information);
    }
    if (fix_first) problem.set_constant(v[0]);
  }
  PoseGraph(const PoseGraph&) = delete;  // the problem points into x
};

template <class G>
liekit::posegraph::Graph<G> graph(int poses, std::uint64_t seed = 7) {
  liekit::posegraph::SyntheticOptions o;
  o.num_poses = poses;
  o.poses_per_lap = 20;
  o.seed = seed;
  return liekit::posegraph::make_synthetic_graph<G>(o);
}

// Tolerances at which both solvers stop at the minimum to rounding.
optim::SparseOptions tight_sparse() {
  optim::SparseOptions o;
  o.ftol = 1e-14;
  o.gtol = 1e-12;
  o.xtol = 1e-14;
  o.max_iterations = 200;
  return o;
}
optim::Options tight_dense() {
  optim::Options o;
  o.ftol = o.xtol = 1e-14;
  return o;
}

template <class G>
double max_pose_difference(const std::vector<G>& a, const std::vector<G>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, a[i].rminus(b[i]).norm());
  return d;
}

// The sanitizer build (LIEKIT_TEST_LITE) solves 35 poses, the same code paths: the dense solve
// of 50 takes 17 s there.
#ifndef LIEKIT_TEST_LITE
constexpr int kSE3GraphPoses = 50;
#else
constexpr int kSE3GraphPoses = 35;
#endif

TEST(LmSparse, AgreesWithTheDenseSolverOnAnSE3PoseGraph) {
  const auto g = graph<SE3d>(kSE3GraphPoses);
  PoseGraph<SE3d> dense(g, true), sparse(g, true);
  const optim::Summary sd = optim::solve_dense(dense.problem, tight_dense());
  const optim::SparseSummary ss = optim::solve_sparse(sparse.problem, tight_sparse());
  ASSERT_TRUE(sd.converged()) << sd.message;
  ASSERT_TRUE(ss.converged()) << ss.message;
  // Whitened residuals at the minimum: 2 cost ~ chi^2 with m - n degrees of freedom (180 for 50
  // poses, standard deviation 19; 90 and 13 for 35); [0.5, 2] (m - n) is far outside the spread,
  // far below the start.
  const double dof = sparse.problem.num_residuals() - sparse.problem.tangent_dim();
  EXPECT_GT(2 * ss.final_cost, 0.5 * dof);
  EXPECT_LT(2 * ss.final_cost, 2.0 * dof);
  EXPECT_GT(ss.initial_cost, 10 * ss.final_cost);
  // One minimum, reached by both to rounding: the costs agree to 1e-10 relative and the poses
  // to 1e-7 (the cost is flat to second order, so poses carry the square root of its error).
  EXPECT_NEAR(sd.final_cost, ss.final_cost, 1e-10 * ss.final_cost);
  EXPECT_LT(max_pose_difference(dense.x, sparse.x), 1e-7);
  EXPECT_EQ(ss.cost_history.size(), static_cast<std::size_t>(ss.iterations) + 1);
  EXPECT_EQ(ss.num_failed_factorizations, 0);
  EXPECT_EQ(ss.linear_solver.empty(), false);
}

TEST(LmSparse, ResultIsStationary) {
  const auto g = graph<SE2d>(80);
  PoseGraph<SE2d> pg(g, true);
  const optim::SparseSummary s = optim::solve_sparse(pg.problem, tight_sparse());
  ASSERT_TRUE(s.converged()) << s.message;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(optim::evaluate(pg.problem, r, &J));
  // g = J^T r vanishes at a minimum; relative to |J| |r| the rounding floor is ~1e-13.
  const Eigen::VectorXd grad = J.transpose() * r;
  EXPECT_LT(grad.lpNorm<Eigen::Infinity>(), 1e-9 * J.norm() * r.norm());
  EXPECT_NEAR(0.5 * r.squaredNorm(), s.final_cost, 1e-12 * s.final_cost);
}

TEST(LmSparse, BackendsAndOrderingsAgree) {
  const auto g = graph<SE3d>(60, 11);
  std::vector<optim::SparseOptions> variants;
  auto add = [&](Solver solver, Ordering ordering, Factorization factorization) {
    optim::SparseOptions o = tight_sparse();
    o.linear_solver = solver;
    o.ordering = ordering;
    o.factorization = factorization;
    variants.push_back(o);
  };
  add(Solver::EigenLDLT, Ordering::Amd, Factorization::Auto);
  if (optim::has_cholmod()) {
    add(Solver::Cholmod, Ordering::Amd, Factorization::Supernodal);
    add(Solver::Cholmod, Ordering::Amd, Factorization::Simplicial);
    add(Solver::Cholmod, Ordering::Metis, Factorization::Auto);
  }
  PoseGraph<SE3d> reference(g, true);
  const optim::SparseSummary s0 = optim::solve_sparse(reference.problem, variants[0]);
  ASSERT_TRUE(s0.converged()) << s0.message;
  for (std::size_t k = 1; k < variants.size(); ++k) {
    PoseGraph<SE3d> pg(g, true);
    const optim::SparseSummary s = optim::solve_sparse(pg.problem, variants[k]);
    SCOPED_TRACE(s.linear_solver);
    ASSERT_TRUE(s.converged()) << s.message;
    // Same iteration, different rounding of the factorization: the same path to the same
    // minimum; the last step may differ by one (ftol = 1e-14 is decided in the last bits).
    EXPECT_NEAR(s.iterations, s0.iterations, 1);
    EXPECT_NEAR(s.final_cost, s0.final_cost, 1e-10 * s0.final_cost);
    EXPECT_LT(max_pose_difference(pg.x, reference.x), 1e-7);
  }
}

// y = H x from the stored upper triangle of H.
Eigen::VectorXd upper_times(const optim::detail::NormalEquations& normal,
                            const Eigen::VectorXd& x) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(normal.size());
  for (int c = 0; c < normal.size(); ++c) {
    for (int q = normal.col_ptr()[static_cast<std::size_t>(c)];
         q < normal.col_ptr()[static_cast<std::size_t>(c) + 1]; ++q) {
      const int i = normal.row_idx()[static_cast<std::size_t>(q)];
      const double h = normal.values()[static_cast<std::size_t>(q)];
      y(i) += h * x(c);
      if (i != c) y(c) += h * x(i);
    }
  }
  return y;
}

// H and g assembled block by block equal J^T J and J^T r of the dense Jacobian
// (Evaluator::evaluate_dense), column by column; and the solver's model term x^T H x
// (quadratic_form) equals |J x|^2.  Sums of the same products in another order: equal to a few
// ulps of H's largest entry (1e-13 of it; for the form, of the same sum of absolute values); a
// misplaced or missing entry is of the order of the entries.
void expect_assembly_is_jtj(const optim::Problem& problem) {
  optim::Evaluator e(problem);
  optim::detail::NormalEquations normal(e);
  const Eigen::VectorXd x = e.gather();
  Eigen::VectorXd r, r_dense;
  Eigen::MatrixXd J;
  ASSERT_TRUE(normal.assemble(e, x, r));
  ASSERT_TRUE(e.evaluate_dense(x, r_dense, &J));
  EXPECT_EQ(r, r_dense);
  const Eigen::MatrixXd H = J.transpose() * J;
  const double scale = H.lpNorm<Eigen::Infinity>();
  ASSERT_GT(scale, 0.0);
  for (int c = 0; c < normal.size(); ++c) {
    const Eigen::VectorXd column = upper_times(normal, Eigen::VectorXd::Unit(normal.size(), c));
    ASSERT_LT((column - H.col(c)).lpNorm<Eigen::Infinity>(), 1e-13 * scale) << "column " << c;
  }
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd v = Eigen::VectorXd::Random(normal.size());
    const double bound = (J.cwiseAbs() * v.cwiseAbs()).squaredNorm();  // no cancellation
    EXPECT_NEAR(normal.quadratic_form(v), (J * v).squaredNorm(), 1e-13 * bound) << trial;
  }
  const Eigen::VectorXd g = J.transpose() * r_dense;
  EXPECT_LT((normal.gradient() - g).lpNorm<Eigen::Infinity>(), 1e-13 * g.lpNorm<Eigen::Infinity>());
}

// The three kernels of the assembly: SE3 blocks (6 x 6 products of 6 rows), SE2 (3 x 3) and any
// other shape (1-row residuals on a pose's scalar companion and on pairs of scalars).
TEST(LmSparse, AssemblyIsJtJForEveryBlockShape) {
  {
    SCOPED_TRACE("SE3");
    const PoseGraph<SE3d> pg(graph<SE3d>(30, 5), true);
    expect_assembly_is_jtj(pg.problem);
  }
  {
    SCOPED_TRACE("SE2");
    const PoseGraph<SE2d> pg(graph<SE2d>(30, 5), true);
    expect_assembly_is_jtj(pg.problem);
  }
  SCOPED_TRACE("mixed shapes");
  std::vector<SE3d> poses = graph<SE3d>(12, 5).initial;
  std::vector<R1d> s(poses.size(), scalar(0.5));
  optim::Problem problem;
  std::vector<optim::Var<SE3d>> pv;
  std::vector<optim::Var<R1d>> sv;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    pv.push_back(problem.add_variable(poses[i]));
    sv.push_back(problem.add_variable(s[i]));
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    // r = s_i |t_i|^2 - 1 (1 x 6 and 1 x 1 blocks), and r = s_i - 2 s_{i+1} (1 x 1 pairs)
    problem.add_analytic_residual<1>(
        [](const SE3d& X, const R1d& v, Eigen::Matrix<double, 1, 1>& r,
           Eigen::Matrix<double, 1, 6>* Jx, Eigen::Matrix<double, 1, 1>* Js) {
          const Eigen::Vector3d t = X.translation();
          r(0) = v.coeffs()(0) * t.squaredNorm() - 1.0;
          if (Jx) {  // d t / d(delta) = R [I 0] for x (+) delta = x exp(delta)
            Jx->setZero();
            Jx->leftCols<3>() = 2.0 * v.coeffs()(0) * t.transpose() * X.rotation_matrix();
          }
          if (Js) (*Js)(0) = t.squaredNorm();
          return true;
        },
        pv[i], sv[i]);
    const std::size_t j = (i + 1) % poses.size();
    problem.add_analytic_residual<1>(
        [](const R1d& a, const R1d& b, Eigen::Matrix<double, 1, 1>& r,
           Eigen::Matrix<double, 1, 1>* Ja, Eigen::Matrix<double, 1, 1>* Jb) {
          r(0) = a.coeffs()(0) - 2.0 * b.coeffs()(0);
          if (Ja) (*Ja)(0) = 1.0;
          if (Jb) (*Jb)(0) = -2.0;
          return true;
        },
        sv[i], sv[j]);
  }
  problem.set_constant(pv[0]);
  expect_assembly_is_jtj(problem);
}

// Threads: the blocks are split into contiguous ranges, each summed into its own copy of H and
// g.  The sums are those of one thread in another order, so H and g agree to rounding (a few
// ulps of the largest entry: 1e-12 of it) and the solve takes the same path.  A Cauchy loss on
// every third block puts the robust reweighting on the threads too; 7 threads for 99 blocks
// leaves ranges of 14 and 15 blocks, and 200 threads (more than blocks) are clamped.
TEST(LmSparse, ThreadsAssembleTheSameSystemAndTakeTheSamePath) {
  const auto g = graph<SE3d>(60, 11);
  const auto robust = [](PoseGraph<SE3d>& pg) {
    for (int k = 0; k < pg.problem.num_residual_blocks(); k += 3) {
      pg.problem.set_loss(k, std::make_shared<optim::CauchyLoss>(1.0));
    }
  };
  PoseGraph<SE3d> one(g, true);
  robust(one);
  optim::Evaluator e1(one.problem);
  optim::detail::NormalEquations n1(e1);
  Eigen::VectorXd r1;
  ASSERT_TRUE(n1.assemble(e1, e1.gather(), r1, 1));
  const double h_max =
      Eigen::Map<const Eigen::VectorXd>(n1.values().data(), static_cast<long>(n1.values().size()))
          .lpNorm<Eigen::Infinity>();
  for (const int threads : {2, 7, 200}) {
    SCOPED_TRACE(threads);
    optim::detail::NormalEquations n(e1);
    Eigen::VectorXd r;
    ASSERT_TRUE(n.assemble(e1, e1.gather(), r, threads));
    EXPECT_EQ(r, r1);  // each residual is computed once, by one thread
    ASSERT_EQ(n.values().size(), n1.values().size());
    for (std::size_t q = 0; q < n.values().size(); ++q) {
      ASSERT_NEAR(n.values()[q], n1.values()[q], 1e-12 * h_max) << q;
    }
    EXPECT_LT((n.gradient() - n1.gradient()).lpNorm<Eigen::Infinity>(),
              1e-12 * n1.gradient().lpNorm<Eigen::Infinity>());
  }

  // The robust cost does not settle to ftol = 1e-14 in 200 steps; 1e-12 is reached.
  optim::SparseOptions options = tight_sparse();
  options.ftol = 1e-12;
  const optim::SparseSummary s1 = optim::solve_sparse(one.problem, options);
  ASSERT_TRUE(s1.converged()) << s1.message;
  for (const int threads : {2, 7}) {
    SCOPED_TRACE(threads);
    PoseGraph<SE3d> pg(g, true);
    robust(pg);
    optim::SparseOptions o = options;
    o.num_threads = threads;
    o.min_blocks_per_thread = 8;
    const optim::SparseSummary s = optim::solve_sparse(pg.problem, o);
    ASSERT_TRUE(s.converged()) << s.message;
    EXPECT_EQ(s.num_threads, threads);
    EXPECT_NEAR(s.iterations, s1.iterations, 1);  // the last step's ftol test is in the last bits
    EXPECT_NEAR(s.final_cost, s1.final_cost, 1e-10 * s1.final_cost);
    EXPECT_LT(max_pose_difference(pg.x, one.x), 1e-7);
  }
}

// A solve starts a thread only for every min_blocks_per_thread blocks: by default (256) none of
// the 99 blocks of this graph; with 40 per thread two of the three asked for.
TEST(LmSparse, ThreadsStartOnlyForEnoughBlocks) {
  PoseGraph<SE3d> pg(graph<SE3d>(60, 11), true);
  ASSERT_EQ(pg.problem.num_residual_blocks(), 99);
  optim::SparseOptions o;
  o.num_threads = 3;
  EXPECT_EQ(optim::solve_sparse(pg.problem, o).num_threads, 1);
  o.min_blocks_per_thread = 40;
  EXPECT_EQ(optim::solve_sparse(pg.problem, o).num_threads, 2);
  o.min_blocks_per_thread = 1;
  EXPECT_EQ(optim::solve_sparse(pg.problem, o).num_threads, 3);
}

// A block that fails on a worker thread fails the evaluation as on one thread; one that throws
// has its exception rethrown to the caller once the threads have stopped (not std::terminate).
TEST(LmSparse, ThreadsReportFailuresAndExceptionsOfBlocks) {
  std::vector<R1d> x(40, scalar(7.0));
  const auto build = [&](optim::Problem& problem, bool throws) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool last = i + 1 == x.size();  // on the last thread's range
      problem.add_analytic_residual<1>(
          [last, throws](const R1d& v, Eigen::Matrix<double, 1, 1>& r,
                         Eigen::Matrix<double, 1, 1>* J) {
            if (last && throws) throw std::runtime_error("block 39 throws");
            if (last) return false;
            r(0) = v.coeffs()(0) - 1.0;
            if (J) J->setOnes();
            return true;
          },
          problem.add_variable(x[i]));
    }
  };
  optim::SparseOptions o;
  o.num_threads = 4;
  o.min_blocks_per_thread = 10;
  optim::Problem failing;
  build(failing, false);
  EXPECT_EQ(optim::solve_sparse(failing, o).termination, optim::TerminationReason::UserFailure);
  EXPECT_EQ(x.front().coeffs()(0), 7.0);
  optim::Problem throwing;
  build(throwing, true);
  EXPECT_TRUE(ThrowsNaming<std::runtime_error>([&] { optim::solve_sparse(throwing, o); },
                                               {"block 39 throws"}));
}

// The default backend, Auto, is CHOLMOD exactly when the program has it: built with
// LIEKIT_HAS_CHOLMOD (test_lm_sparse), every includer of the solvers registers it; built
// without (test_lm_sparse_eigen), nothing does.
TEST(LmSparse, AutoRunsCholmodWhenTheBuildHasIt) {
#if defined(LIEKIT_HAS_CHOLMOD) && LIEKIT_HAS_CHOLMOD
  EXPECT_TRUE(optim::has_cholmod());
#else
  EXPECT_FALSE(optim::has_cholmod());
#endif
  EXPECT_EQ(optim::SparseOptions().linear_solver, Solver::Auto);
  PoseGraph<SE2d> pg(graph<SE2d>(20, 3), true);
  const optim::SparseSummary s = optim::solve_sparse(pg.problem);
  ASSERT_TRUE(s.converged()) << s.message;
  const std::string expected = optim::has_cholmod() ? "CHOLMOD" : "Eigen SimplicialLDLT";
  EXPECT_EQ(s.linear_solver.rfind(expected, 0), 0u) << s.linear_solver;
}

// The backends on their own: solves against a dense LLT, and detection of matrices that are not
// positive definite (an LDL^T of an indefinite matrix can exist; it must still be refused).
TEST(LmSparse, CholeskyBackendsSolveAndRefuseIndefiniteMatrices) {
  struct Variant {
    Solver solver;
    Ordering ordering;
    Factorization factorization;
  };
  std::vector<Variant> variants{{Solver::EigenLDLT, Ordering::Amd, Factorization::Auto}};
  if (optim::has_cholmod()) {
    variants.push_back({Solver::Cholmod, Ordering::Amd, Factorization::Supernodal});
    variants.push_back({Solver::Cholmod, Ordering::Amd, Factorization::Simplicial});
    variants.push_back({Solver::Cholmod, Ordering::Metis, Factorization::Auto});
  }
  // A banded SPD matrix (n = 40, bandwidth 3), upper triangle in compressed columns.
  const int n = 40;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  std::mt19937_64 urbg(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < std::min(n, i + 4); ++j) A(i, j) = A(j, i) = u(urbg);
    A(i, i) = 8.0 + u(urbg);  // diagonally dominant: positive definite
  }
  auto upper = [](const Eigen::MatrixXd& M, std::vector<int>& p, std::vector<int>& idx,
                  std::vector<double>& val) {
    const auto cols = static_cast<int>(M.cols());
    p.assign(1, 0);
    idx.clear();
    val.clear();
    for (int c = 0; c < cols; ++c) {
      for (int r = std::max(0, c - 3); r <= c; ++r) {
        idx.push_back(r);
        val.push_back(M(r, c));
      }
      p.push_back(static_cast<int>(idx.size()));
    }
  };
  std::vector<int> p, idx;
  std::vector<double> val;
  upper(A, p, idx, val);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, 3);
  const Eigen::MatrixXd X_ref = A.llt().solve(B);
  Eigen::MatrixXd A_indefinite = A;
  A_indefinite(n / 2, n / 2) = -8.0;
  std::vector<double> val_indefinite;
  upper(A_indefinite, p, idx, val_indefinite);
  for (const Variant& v : variants) {
    const auto chol = optim::detail::make_cholesky(v.solver, v.ordering, v.factorization);
    SCOPED_TRACE(chol->name());
    ASSERT_TRUE(chol->analyze(n, p.data(), idx.data()));
    ASSERT_TRUE(chol->factorize(val.data()));
    Eigen::MatrixXd X = B;
    ASSERT_TRUE(chol->solve(X));
    // cond(A) ~ 10: the solve is exact to a few eps
    EXPECT_LT((X - X_ref).norm(), 1e-13 * X_ref.norm());
    EXPECT_GT(chol->rcond(), 0.01);
    EXPECT_FALSE(chol->factorize(val_indefinite.data()));
    ASSERT_TRUE(chol->factorize(val.data()));  // and it recovers with the next matrix
  }
}

TEST(LmSparse, FreeGaugeIsHandled) {
  // No constant pose: J^T J has a Dof-dimensional null space.  The damping keeps every system
  // positive definite; the cost reached is the gauge-fixed minimum.
  const auto g = graph<SE2d>(40);
  PoseGraph<SE2d> fixed(g, true), free(g, false);
  const auto sf = optim::solve_sparse(fixed.problem, tight_sparse());
  optim::SparseOptions o = tight_sparse();
  o.max_iterations = 500;
  const auto sg = optim::solve_sparse(free.problem, o);
  ASSERT_TRUE(sf.converged()) << sf.message;
  EXPECT_TRUE(sg.converged()) << sg.message;
  EXPECT_NEAR(sg.final_cost, sf.final_cost, 1e-8 * sf.final_cost);
  for (const SE2d& x : free.x) EXPECT_TRUE(x.coeffs().allFinite());
}

TEST(LmSparse, RankDeficientSystemRejectsStepsInsteadOfFailing) {
  // r = x0 + x1 - 1: J = [1 1] is rank one, so H = J^T J is singular; with the radius very large
  // (mu = 1e-16 relative) the damped matrix is numerically singular and a factorization may fail;
  // the solver must then raise mu and still converge.
  R1d a = scalar(3.0), b = scalar(-7.0);
  optim::Problem problem;
  auto va = problem.add_variable(a);
  auto vb = problem.add_variable(b);
  problem.add_analytic_residual<1>(
      [](const R1d& x, const R1d& y, Eigen::Matrix<double, 1, 1>& r,
         Eigen::Matrix<double, 1, 1>* Jx, Eigen::Matrix<double, 1, 1>* Jy) {
        r(0) = x.coeffs()(0) + y.coeffs()(0) - 1.0;
        if (Jx) Jx->setOnes();
        if (Jy) Jy->setOnes();
        return true;
      },
      va, vb);
  optim::SparseOptions o;
  o.initial_radius = o.max_radius = 1e16;
  const auto s = optim::solve_sparse(problem, o);
  EXPECT_TRUE(std::isfinite(a.coeffs()(0)) && std::isfinite(b.coeffs()(0)));
  EXPECT_LT(s.final_cost, 1e-20);
  EXPECT_NEAR(a.coeffs()(0) + b.coeffs()(0), 1.0, 1e-12);
}

// r = atan(x - 3): from x = 0 the Gauss-Newton step lands at 12.5, where this residual is NaN,
// fails, or has a NaN Jacobian beyond x = 6; the solver must shrink its region and reach x = 3.
enum class Bad { NanResidual, Failure, NanJacobian };
struct Atan {
  Bad bad = Bad::NanResidual;
  bool operator()(const R1d& x, Eigen::Matrix<double, 1, 1>& r,
                  Eigen::Matrix<double, 1, 1>* J) const {
    const double v = x.coeffs()(0), nan = std::numeric_limits<double>::quiet_NaN();
    const bool beyond = v > 6.0;
    if (beyond && bad == Bad::Failure) return false;
    r(0) = beyond && bad == Bad::NanResidual ? nan : std::atan(v - 3.0);
    if (J) (*J)(0) = beyond && bad == Bad::NanJacobian ? nan : 1.0 / (1.0 + (v - 3.0) * (v - 3.0));
    return true;
  }
};

TEST(LmSparse, NonFiniteOrFailedTrialPointsShrinkTheRegion) {
  for (const Bad bad : {Bad::NanResidual, Bad::Failure, Bad::NanJacobian}) {
    SCOPED_TRACE(static_cast<int>(bad));
    R1d x = scalar(0.0);
    optim::Problem problem;
    problem.add_analytic_residual<1>(Atan{bad}, problem.add_variable(x));
    const auto s = optim::solve_sparse(problem, tight_sparse());
    ASSERT_TRUE(s.converged()) << s.message;
    EXPECT_GT(s.num_rejected_steps, 0);
    EXPECT_NEAR(x.coeffs()(0), 3.0, 1e-10);  // |r| ~ |x - 3| at the stop: below 1e-10
  }
}

TEST(LmSparse, NonFiniteStartIsReportedAndNothingChanges) {
  R1d x = scalar(7.0);  // r(7) is NaN
  optim::Problem problem;
  problem.add_analytic_residual<1>(Atan{}, problem.add_variable(x));
  const auto s = optim::solve_sparse(problem);
  EXPECT_EQ(s.termination, optim::TerminationReason::NonFiniteAtStart);
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(x.coeffs()(0), 7.0);

  R1d y = scalar(7.0);
  optim::Problem failing;
  failing.add_analytic_residual<1>(Atan{Bad::Failure}, failing.add_variable(y));
  EXPECT_EQ(optim::solve_sparse(failing).termination, optim::TerminationReason::UserFailure);
  EXPECT_EQ(y.coeffs()(0), 7.0);

  R1d w = scalar(7.0);
  optim::Problem nan_jacobian;
  nan_jacobian.add_analytic_residual<1>(Atan{Bad::NanJacobian}, nan_jacobian.add_variable(w));
  const auto sj = optim::solve_sparse(nan_jacobian);
  EXPECT_EQ(sj.termination, optim::TerminationReason::NonFiniteAtStart);
  EXPECT_NE(sj.message.find("Jacobian"), std::string::npos) << sj.message;
  EXPECT_EQ(w.coeffs()(0), 7.0);
}

TEST(LmSparse, IterationCapAndOptionChecks) {
  const auto g = graph<SE2d>(40);
  PoseGraph<SE2d> pg(g, true);
  optim::SparseOptions o = tight_sparse();
  o.max_iterations = 2;
  const auto s = optim::solve_sparse(pg.problem, o);
  EXPECT_EQ(s.termination, optim::TerminationReason::MaxIterations);
  EXPECT_LE(s.iterations, 2);
  EXPECT_LT(s.final_cost, s.initial_cost);

  optim::SparseOptions bad;
  const auto rejects = [&](const char* what) {
    return ThrowsNaming<std::invalid_argument>([&] { optim::solve_sparse(pg.problem, bad); },
                                               {"optim::lm_sparse", what});
  };
  bad.min_radius = 0;
  EXPECT_TRUE(rejects("min_radius = 0"));
  bad = optim::SparseOptions();
  bad.ftol = -1;
  EXPECT_TRUE(rejects("ftol = -1"));
  bad = optim::SparseOptions();
  bad.num_threads = 0;
  EXPECT_TRUE(rejects("num_threads and min_blocks_per_thread must be >= 1, got 0 and 256"));
  bad = optim::SparseOptions();
  bad.min_blocks_per_thread = 0;
  EXPECT_TRUE(rejects("got 1 and 0"));
  bad = optim::SparseOptions();
  bad.linear_solver = Solver::EigenLDLT;
  bad.ordering = Ordering::Metis;
  EXPECT_TRUE(rejects("orders by AMD only"));
  if (!optim::has_cholmod()) {
    bad = optim::SparseOptions();
    bad.linear_solver = Solver::Cholmod;
    EXPECT_TRUE(rejects("no CHOLMOD backend"));
    EXPECT_EQ(optim::SparseOptions().linear_solver, Solver::Auto);
  }
  optim::Problem empty;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { optim::solve_sparse(empty); },
      {"optim::lm_sparse", "no residuals or no free variables"}));
}

}  // namespace test_lm_sparse

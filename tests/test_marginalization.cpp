// Marginalization (optim/marginalization.hpp, reference notes 18.3-18.10): the notes' worked
// example, exactness on linear problems, the singular case (18.7), the priors' Jacobians and
// the local frame's invariance (18.8), and pose graphs where the marginalized solution matches
// the full batch one.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/marginalization.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/optim/residuals.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_throws.hpp"

namespace test_marginalization {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
using liekit::optim::marginalize;
using liekit::optim::marginalize_local;
using liekit::optim::Problem;
using R1 = liekit::Rn<double, 1>;
using R3 = liekit::Rn<double, 3>;

liekit::optim::SparseOptions tight() {
  liekit::optim::SparseOptions o;
  o.ftol = 1e-16;
  o.gtol = 1e-14;
  o.xtol = 1e-14;
  o.max_iterations = 200;
  return o;
}

// r = a x + c and r = a x + b y + c over scalar variables.
struct Lin1 {
  double a, c;
  bool operator()(const R1& x, Eigen::Matrix<double, 1, 1>& r,
                  Eigen::Matrix<double, 1, 1>* J) const {
    r(0) = a * x.coeffs()(0) + c;
    if (J) (*J)(0) = a;
    return true;
  }
};
struct Lin2 {
  double a, b, c;
  bool operator()(const R1& x, const R1& y, Eigen::Matrix<double, 1, 1>& r,
                  Eigen::Matrix<double, 1, 1>* Jx, Eigen::Matrix<double, 1, 1>* Jy) const {
    r(0) = a * x.coeffs()(0) + b * y.coeffs()(0) + c;
    if (Jx) (*Jx)(0) = a;
    if (Jy) (*Jy)(0) = b;
    return true;
  }
};

double total(const Problem& p) {
  Eigen::VectorXd r;
  EXPECT_TRUE(liekit::optim::evaluate(p, r));
  return r.squaredNorm();
}

// 18.9-18.10: S = x1^2 + (x1 - x2 + 1)^2 + (x1 - x3 + 1)^2 + (x2 - x3 + 1)^2.  Marginalizing x3
// replaces the last two terms by 0.5 (x1 - x2)^2 (in the notes' units, without the 1/2), and the
// reduced problem keeps the optimum x1 = 0, x2 = 2/3, S = 1/3, from any linearization point.
TEST(Marginalization, ReferenceNotesExample) {
  for (const double x30 : {0.0, 5.0, -3.0}) {
    std::vector<R1> x = {R1::from_vector(Eigen::Matrix<double, 1, 1>(0.7)),
                         R1::from_vector(Eigen::Matrix<double, 1, 1>(-1.1)),
                         R1::from_vector(Eigen::Matrix<double, 1, 1>(x30))};
    Problem full;
    auto v1 = full.add_variable(x[0]);
    auto v2 = full.add_variable(x[1]);
    auto v3 = full.add_variable(x[2]);
    full.add_analytic_residual<1>(Lin1{1, 0}, v1);
    full.add_analytic_residual<1>(Lin2{1, -1, 1}, v1, v2);
    full.add_analytic_residual<1>(Lin2{1, -1, 1}, v1, v3);
    full.add_analytic_residual<1>(Lin2{1, -1, 1}, v2, v3);

    const auto m = marginalize(full, {v3.index});
    EXPECT_EQ(m.removed_blocks, (std::vector<int>{2, 3}));
    EXPECT_EQ(m.blanket, (std::vector<int>{0, 1}));
    EXPECT_EQ(m.rank, 1);  // 18.7: Lambda~ = [1/2 -1/2; -1/2 1/2] is singular
    Eigen::Matrix2d expected;
    expected << 0.5, -0.5, -0.5, 0.5;
    EXPECT_LT((m.information - expected).norm(), 1e-15);

    // The prior's |r|^2 is 0.5 (x1 - x2)^2 up to a constant (differences at random points).
    std::mt19937_64 urbg(1);
    std::normal_distribution<double> n;
    const auto prior_sq = [&](double a, double b) {
      const double xa = a, xb = b;
      const double* xs[2] = {&xa, &xb};
      Eigen::VectorXd r(m.rank);
      EXPECT_TRUE(m.prior->evaluate(xs, r.data(), nullptr));
      return r.squaredNorm();
    };
    for (int k = 0; k < 5; ++k) {
      const double a = n(urbg), b = n(urbg), c = n(urbg), d = n(urbg);
      EXPECT_NEAR(prior_sq(a, b) - prior_sq(c, d), 0.5 * ((a - b) * (a - b) - (c - d) * (c - d)),
                  1e-12);
    }

    Problem reduced;
    auto u1 = reduced.add_variable(x[0]);
    auto u2 = reduced.add_variable(x[1]);
    reduced.add_analytic_residual<1>(Lin1{1, 0}, u1);
    reduced.add_analytic_residual<1>(Lin2{1, -1, 1}, u1, u2);
    reduced.add_residual(m.prior, {u1.index, u2.index});
    const auto s = liekit::optim::solve_sparse(reduced, tight());
    ASSERT_TRUE(s.converged()) << s.message;
    // A linear least-squares problem solved to rounding: 1e-12.
    EXPECT_NEAR(x[0].coeffs()(0), 0.0, 1e-12);
    EXPECT_NEAR(x[1].coeffs()(0), 2.0 / 3.0, 1e-12);
    EXPECT_NEAR(total(reduced), 1.0 / 3.0, 1e-12);
  }
}

// Random linear least squares over R3 variables: marginalize-then-solve equals solve-then-drop,
// whatever the linearization point (the model is exact for linear residuals).
struct LinearPair {
  Eigen::Matrix<double, 4, 3> A, B;
  Eigen::Vector4d c;
  bool operator()(const R3& x, const R3& y, Eigen::Vector4d& r, Eigen::Matrix<double, 4, 3>* Jx,
                  Eigen::Matrix<double, 4, 3>* Jy) const {
    r = A * x.coeffs() + B * y.coeffs() + c;
    if (Jx) *Jx = A;
    if (Jy) *Jy = B;
    return true;
  }
};

TEST(Marginalization, LinearProblemMarginalizeThenSolveEqualsSolveThenDrop) {
  std::mt19937_64 urbg(7);
  std::normal_distribution<double> n;
  const int nv = 8;
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i + 1 < nv; ++i) pairs.push_back({i, i + 1});
  pairs.push_back({0, 4});
  pairs.push_back({2, 6});
  pairs.push_back({3, 7});
  std::vector<LinearPair> factors;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    LinearPair f;
    for (int i = 0; i < f.A.size(); ++i) f.A.data()[i] = n(urbg);
    for (int i = 0; i < f.B.size(); ++i) f.B.data()[i] = n(urbg);
    for (int i = 0; i < 4; ++i) f.c(i) = n(urbg);
    factors.push_back(f);
  }
  const auto random_point = [&] {
    std::vector<R3> x(nv);
    for (R3& xi : x) xi = R3::from_vector(Eigen::Vector3d(n(urbg), n(urbg), n(urbg)));
    return x;
  };

  std::vector<R3> full_x = random_point();
  {
    Problem full;
    std::vector<liekit::optim::Var<R3>> v;
    for (R3& xi : full_x) v.push_back(full.add_variable(xi));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      full.add_analytic_residual<4>(factors[k], v[static_cast<std::size_t>(pairs[k].first)],
                                    v[static_cast<std::size_t>(pairs[k].second)]);
    }
    ASSERT_TRUE(liekit::optim::solve_sparse(full, tight()).converged());
  }

  for (const std::vector<int>& removed : {std::vector<int>{3}, std::vector<int>{0, 5}}) {
    std::vector<R3> x = random_point();  // an arbitrary linearization point
    Problem p;
    std::vector<liekit::optim::Var<R3>> v;
    for (R3& xi : x) v.push_back(p.add_variable(xi));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      p.add_analytic_residual<4>(factors[k], v[static_cast<std::size_t>(pairs[k].first)],
                                 v[static_cast<std::size_t>(pairs[k].second)]);
    }
    const auto m = marginalize(p, removed);
    EXPECT_EQ(m.rank, 3 * static_cast<int>(m.blanket.size()));

    std::vector<R3> y = x;
    Problem reduced;
    std::vector<int> index(nv, -1);
    for (int i = 0; i < nv; ++i) {
      if (std::find(removed.begin(), removed.end(), i) == removed.end()) {
        index[static_cast<std::size_t>(i)] =
            reduced.add_variable(y[static_cast<std::size_t>(i)]).index;
      }
    }
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (std::find(m.removed_blocks.begin(), m.removed_blocks.end(), static_cast<int>(k)) !=
          m.removed_blocks.end()) {
        continue;
      }
      reduced.add_analytic_residual<4>(
          factors[k], liekit::optim::Var<R3>{index[static_cast<std::size_t>(pairs[k].first)]},
          liekit::optim::Var<R3>{index[static_cast<std::size_t>(pairs[k].second)]});
    }
    std::vector<int> blanket;
    for (const int b : m.blanket) blanket.push_back(index[static_cast<std::size_t>(b)]);
    reduced.add_residual(m.prior, blanket);
    ASSERT_TRUE(liekit::optim::solve_sparse(reduced, tight()).converged());
    for (int i = 0; i < nv; ++i) {
      if (index[static_cast<std::size_t>(i)] < 0) continue;
      // Both solve well-conditioned random linear systems to rounding: 1e-9 absolute.
      EXPECT_LT(
          (y[static_cast<std::size_t>(i)].coeffs() - full_x[static_cast<std::size_t>(i)].coeffs())
              .norm(),
          1e-9)
          << i;
    }
  }
}

// The priors' Jacobians against numerical ones, and the local prior's invariance under a rigid
// motion of the whole blanket.
template <class G>
void check_prior_jacobians(std::uint64_t seed) {
  std::mt19937_64 urbg(seed);
  std::vector<G> x(4);
  for (G& xi : x) xi = G::Random(urbg);
  Problem p;
  std::vector<liekit::optim::Var<G>> v;
  for (G& xi : x) v.push_back(p.add_variable(xi));
  for (int i = 0; i < 3; ++i) {
    liekit::optim::add_relative_pose(p, v[static_cast<std::size_t>(i)],
                                     v[static_cast<std::size_t>(i + 1)],
                                     x[static_cast<std::size_t>(i)]
                                         .between(x[static_cast<std::size_t>(i + 1)])
                                         .rplus(0.1 * G::Tangent::Random()));
  }
  liekit::optim::add_relative_pose(p, v[1], v[3],
                                   x[1].between(x[3]).rplus(0.1 * G::Tangent::Random()));
  for (const bool local : {false, true}) {
    const auto m = local ? marginalize_local<G>(p, {v[1].index}) : marginalize(p, {v[1].index});
    ASSERT_EQ(m.blanket.size(), 3u);
    ASSERT_GT(m.rank, 0);
    // Move the blanket away from the linearization point, then differentiate there.
    std::vector<G> y;
    for (const int b : m.blanket)
      y.push_back(x[static_cast<std::size_t>(b)].rplus(0.3 * G::Tangent::Random()));
    const auto r_of = [&](const std::vector<G>& z) {
      const double* xs[3] = {z[0].data(), z[1].data(), z[2].data()};
      Eigen::VectorXd r(m.rank);
      EXPECT_TRUE(m.prior->evaluate(xs, r.data(), nullptr));
      return r;
    };
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
        3, Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>(m.rank, G::Dof));
    {
      const double* xs[3] = {y[0].data(), y[1].data(), y[2].data()};
      double* js[3] = {J[0].data(), J[1].data(), J[2].data()};
      Eigen::VectorXd r(m.rank);
      ASSERT_TRUE(m.prior->evaluate(xs, r.data(), js));
    }
    for (std::size_t i = 0; i < 3; ++i) {
      // Central differences in the tangent, h = 1e-6: truncation ~h^2 |r'''| ~1e-12, rounding
      // ~eps |r| / h ~1e-10, against derivatives of size ~1..10.
      Eigen::MatrixXd Jn(m.rank, G::Dof);
      const double h = 1e-6;
      for (int k = 0; k < G::Dof; ++k) {
        std::vector<G> zp = y, zm = y;
        zp[i] = y[i].rplus(h * G::Tangent::Unit(k));
        zm[i] = y[i].rplus(-h * G::Tangent::Unit(k));
        Jn.col(k) = (r_of(zp) - r_of(zm)) / (2 * h);
      }
      EXPECT_LT((Eigen::MatrixXd(J[i]) - Jn).norm(), 1e-8 * (1 + Jn.norm())) << local << " " << i;
    }
    if (local) {
      const G T = G::Random(urbg);
      std::vector<G> moved;
      for (const G& yi : y) moved.push_back(T * yi);
      // Same doubles through a few products: 1e-12 relative.
      EXPECT_LT((r_of(moved) - r_of(y)).norm(), 1e-12 * (1 + r_of(y).norm()));
    }
  }
}

TEST(Marginalization, PriorJacobiansSE2) {
  check_prior_jacobians<SE2d>(3);
}
TEST(Marginalization, PriorJacobiansSE3) {
  check_prior_jacobians<SE3d>(4);
}

// A pose graph: marginalizing poses at the batch optimum keeps that optimum exactly (the reduced
// problem's gradient there is the full one's, zero); marginalizing at the odometry guess, before
// solving, keeps the solution within the linearization error.
template <class G>
void pose_graph_case(bool local) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 60;
  opt.poses_per_lap = 20;
  opt.seed = 9;
  const auto graph = liekit::posegraph::make_synthetic_graph<G>(opt);
  const auto build = [&](std::vector<G>& x, Problem& p) {
    std::vector<liekit::optim::Var<G>> v;
    for (G& xi : x) v.push_back(p.add_variable(xi));
    p.set_constant(v[0]);
    for (const auto& e : graph.edges) {
      liekit::optim::add_relative_pose(p, v[static_cast<std::size_t>(e.i)],
                                       v[static_cast<std::size_t>(e.j)], e.measurement,
                                       e.sqrt_information);
    }
  };
  std::vector<G> batch = graph.initial;
  {
    Problem p;
    build(batch, p);
    ASSERT_TRUE(liekit::optim::solve_sparse(p, tight()).converged());
  }
  const std::vector<int> removed = {10, 11, 30};
  const auto reduced_solution = [&](std::vector<G> x) {
    Problem p;
    build(x, p);
    const auto m = local ? marginalize_local<G>(p, removed) : marginalize(p, removed);
    std::vector<G> y = x;
    Problem q;
    std::vector<int> index(x.size(), -1);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::find(removed.begin(), removed.end(), static_cast<int>(i)) == removed.end()) {
        index[i] = q.add_variable(y[i]).index;
      }
    }
    q.set_constant(liekit::optim::Var<G>{index[0]});
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      if (std::find(m.removed_blocks.begin(), m.removed_blocks.end(), static_cast<int>(k)) !=
          m.removed_blocks.end()) {
        continue;
      }
      const auto& e = graph.edges[k];
      liekit::optim::add_relative_pose(q,
                                       liekit::optim::Var<G>{index[static_cast<std::size_t>(e.i)]},
                                       liekit::optim::Var<G>{index[static_cast<std::size_t>(e.j)]},
                                       e.measurement, e.sqrt_information);
    }
    std::vector<int> blanket;
    for (const int b : m.blanket) blanket.push_back(index[static_cast<std::size_t>(b)]);
    q.add_residual(m.prior, blanket);
    EXPECT_TRUE(liekit::optim::solve_sparse(q, tight()).converged());
    double worst = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (index[i] >= 0) worst = std::max(worst, y[i].rminus(batch[i]).norm());
    }
    return worst;
  };
  // At the optimum: equal to the solvers' tolerance (1e-14 relative steps, poses of size ~10).
  EXPECT_LT(reduced_solution(batch), 1e-8);
  // At the odometry guess: off by the linearization error, small next to the noise (sigma 0.05
  // m, 0.01 rad per edge) but not zero.
  const double at_guess = reduced_solution(graph.initial);
  EXPECT_LT(at_guess, 0.05);
}

TEST(Marginalization, PoseGraphSE2Global) {
  pose_graph_case<SE2d>(false);
}
TEST(Marginalization, PoseGraphSE2Local) {
  pose_graph_case<SE2d>(true);
}
TEST(Marginalization, PoseGraphSE3Global) {
  pose_graph_case<SE3d>(false);
}
TEST(Marginalization, PoseGraphSE3Local) {
  pose_graph_case<SE3d>(true);
}

// The prior is an ordinary block for Ceres too (ceres/residual.hpp): a pose graph with
// poses marginalized, solved by Ceres with liekit::CeresManifold, lands where liekit's own
// solver does.
TEST(Marginalization, PriorWorksInCeres) {
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 40;
  opt.poses_per_lap = 10;
  opt.seed = 4;
  const auto graph = liekit::posegraph::make_synthetic_graph<SE3d>(opt);
  std::vector<SE3d> x = graph.initial;
  Problem p;
  std::vector<liekit::optim::Var<SE3d>> v;
  for (SE3d& xi : x) v.push_back(p.add_variable(xi));
  p.set_constant(v[0]);
  for (const auto& e : graph.edges) {
    liekit::optim::add_relative_pose(p, v[static_cast<std::size_t>(e.i)],
                                     v[static_cast<std::size_t>(e.j)], e.measurement,
                                     e.sqrt_information);
  }
  const auto m = marginalize_local<SE3d>(p, {5, 6});
  const auto kept = [&](int k) {
    return std::find(m.removed_blocks.begin(), m.removed_blocks.end(), k) == m.removed_blocks.end();
  };

  std::vector<SE3d> a = x, b = x;
  Problem q;
  std::vector<liekit::optim::Var<SE3d>> va;
  for (SE3d& xi : a) va.push_back(q.add_variable(xi));  // 5 and 6 stay in, unconstrained by
  q.set_constant(va[0]);                                // any block: the solvers skip them
  liekit::CeresManifold<SE3d> manifold;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    if (!kept(static_cast<int>(k))) continue;
    const auto& e = graph.edges[k];
    liekit::optim::add_relative_pose(q, va[static_cast<std::size_t>(e.i)],
                                     va[static_cast<std::size_t>(e.j)], e.measurement,
                                     e.sqrt_information);
    cp.AddResidualBlock(new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information),
                        nullptr, b[static_cast<std::size_t>(e.i)].data(),
                        b[static_cast<std::size_t>(e.j)].data());
  }
  q.add_residual(m.prior, m.blanket);
  std::vector<double*> blocks;
  for (const int i : m.blanket) blocks.push_back(b[static_cast<std::size_t>(i)].data());
  cp.AddResidualBlock(new liekit::optim::CeresResidual(m.prior, std::vector<const ceres::Manifold*>(
                                                                    m.blanket.size(), &manifold)),
                      nullptr, blocks);
  for (SE3d& bi : b) {
    if (cp.HasParameterBlock(bi.data())) cp.SetManifold(bi.data(), &manifold);
  }
  cp.SetParameterBlockConstant(b[0].data());
  ASSERT_TRUE(liekit::optim::solve_sparse(q, tight()).converged());
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.function_tolerance = 1e-16;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.max_num_iterations = 200;
  ceres::Solver::Summary s;
  ceres::Solve(o, &cp, &s);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == 5 || i == 6) continue;
    // Both converge to the same isolated minimum; stopping tolerances ~1e-14 relative.
    EXPECT_LT(a[i].rminus(b[i]).norm(), 1e-7) << i;
  }
}

TEST(Marginalization, BadInputIsRejected) {
  SE2d a, b;
  Problem p;
  auto va = p.add_variable(a);
  auto vb = p.add_variable(b);
  liekit::optim::add_relative_pose(p, va, vb, SE2d::Identity());
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { marginalize(p, {}); },
                                                  {"optim::marginalize", "no variable"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { marginalize(p, {5}); }, {"optim::marginalize", "variable 5 is not in the problem"}));
  p.set_constant(va);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { marginalize(p, {va.index}); },
      {"optim::marginalize", "variable " + std::to_string(va.index) + " is constant"}));
  // The blanket of b is {} once a is constant: nothing to keep, no prior.
  const auto m = marginalize(p, {vb.index});
  EXPECT_TRUE(m.blanket.empty());
  EXPECT_EQ(m.prior, nullptr);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { marginalize_local<SE2d>(p, {vb.index}); },
                                                  {"optim::marginalize_local", "blanket"}));
}

}  // namespace test_marginalization

// Tests of optim/qp.hpp: the ADMM QP against a dense primal active-set solver, a dense KKT solve
// and known solutions; infeasibility certificates; invalid input; updates and warm starts.

// Eigen's asserts count failures here, in Release too, so that a heap allocation while
// Eigen::internal::set_is_malloc_allowed(false) is a failed expectation instead of a no-op.
#include <cstdio>
inline int g_eigen_asserts = 0;
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  ((x) ? void(0) : void((++g_eigen_asserts, std::fprintf(stderr, "eigen_assert: %s\n", #x))))

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <liekit/optim/qp.hpp>
#include <limits>
#include <random>
#include <vector>

namespace test_qp {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using liekit::optim::QpInfo;
using liekit::optim::QpSettings;
using liekit::optim::QpSolver;
using liekit::optim::QpStatus;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct DenseQp {
  MatrixXd P, A;
  VectorXd q, l, u;
  VectorXd x0;  // a feasible point
};

QpSolver::SpMat sp(const MatrixXd& M) {
  return M.sparseView();
}
VectorXd vec(std::initializer_list<double> v) {
  return Eigen::Map<const VectorXd>(v.begin(), static_cast<Eigen::Index>(v.size()));
}
MatrixXd mat(int rows, int cols, std::initializer_list<double> v) {  // row by row
  return Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(v.begin(), rows, cols);
}

QpStatus setup(QpSolver& s, const DenseQp& p, const QpSettings& set) {
  return s.setup(sp(p.P), p.q, sp(p.A), p.l, p.u, set);
}

QpSettings tight() {
  QpSettings s;
  s.eps_abs = s.eps_rel = 1e-8;
  s.max_iter = 20000;
  return s;
}

// Strictly convex (P >= 0.1 I), sparse, with a known feasible point x0: box rows, general rows,
// a few equalities, one-sided and free rows. q pulls x far from x0 so that many bounds are active.
DenseQp random_qp(std::mt19937& g, int n, int m) {
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(0, 1);
  MatrixXd M = MatrixXd::NullaryExpr(n, n, [&] { return U(g) < 0.3 ? N(g) : 0.0; });
  DenseQp p;
  p.P = M * M.transpose() + 0.1 * MatrixXd::Identity(n, n);
  p.A = MatrixXd::NullaryExpr(m, n, [&] { return U(g) < 0.4 ? N(g) : 0.0; });
  for (int i = 0; i < std::min(m, n) / 2; ++i) p.A.row(i) = MatrixXd::Identity(n, n).row(i);
  p.x0 = VectorXd::NullaryExpr(n, [&] { return N(g); });
  const VectorXd Ax0 = p.A * p.x0;
  p.l.resize(m);
  p.u.resize(m);
  int equalities = 0;
  for (int i = 0; i < m; ++i) {
    const double r = U(g), lo = Ax0(i) - 0.1 - U(g), hi = Ax0(i) + 0.1 + U(g);
    if (r < 0.15 && equalities < n / 3 && p.A.row(i).norm() > 0) {
      p.l(i) = p.u(i) = Ax0(i);
      ++equalities;
    } else {
      p.l(i) = r < 0.35 || r > 0.95 ? -kInf : lo;  // r > 0.95: a free row
      p.u(i) = r > 0.8 ? kInf : hi;
    }
  }
  p.q = -p.P * VectorXd::NullaryExpr(n, [&] { return 5 * N(g); });
  return p;
}

// Primal active-set method for strictly convex QP (Nocedal & Wright, Algorithm 16.3) on the rows
// expanded into one-sided constraints c'x >= b, from the feasible x0. Returns x and OSQP-style y.
bool active_set(const DenseQp& p, VectorXd& x, VectorXd& y) {
  struct Con {
    int row;
    double sign;  // y_row += sign * lambda: -1 for a'x >= l (and equalities), +1 for -a'x >= -u
    bool equality;
  };
  std::vector<Con> cons;
  std::vector<int> work;
  for (int i = 0; i < p.A.rows(); ++i) {
    if (p.l(i) == p.u(i)) {
      work.push_back(static_cast<int>(cons.size()));
      cons.push_back({i, -1, true});
      continue;
    }
    if (p.u(i) < kInf) cons.push_back({i, 1, false});
    if (p.l(i) > -kInf) cons.push_back({i, -1, false});
  }
  const auto c = [&](int j) { return VectorXd(-cons[j].sign * p.A.row(cons[j].row).transpose()); };
  const auto b = [&](int j) { return cons[j].sign > 0 ? -p.u(cons[j].row) : p.l(cons[j].row); };
  const int n = static_cast<int>(p.P.rows());
  x = p.x0;
  for (int iter = 0; iter < 1000; ++iter) {
    const int k = static_cast<int>(work.size());
    MatrixXd K = MatrixXd::Zero(n + k, n + k);  // [G, -C'; C, 0] [p; lambda] = [-g; 0] (16.39)
    K.topLeftCorner(n, n) = p.P;
    for (int w = 0; w < k; ++w) {
      K.block(0, n + w, n, 1) = -c(work[w]);
      K.block(n + w, 0, 1, n) = c(work[w]).transpose();
    }
    VectorXd rhs = VectorXd::Zero(n + k);
    rhs.head(n) = -(p.P * x + p.q);
    const VectorXd sol = K.fullPivLu().solve(rhs);
    const VectorXd step = sol.head(n);
    if (step.norm() <= 1e-12 * (1 + x.norm())) {
      int drop = -1;
      for (int w = 0; w < k; ++w)
        if (!cons[work[w]].equality && sol(n + w) < -1e-12 &&
            (drop < 0 || sol(n + w) < sol(n + drop)))
          drop = w;
      if (drop < 0) {
        y = VectorXd::Zero(p.A.rows());
        for (int w = 0; w < k; ++w) y(cons[work[w]].row) += cons[work[w]].sign * sol(n + w);
        return true;
      }
      work.erase(work.begin() + drop);
      continue;
    }
    double alpha = 1;
    int block = -1;
    for (int j = 0; j < static_cast<int>(cons.size()); ++j) {
      if (std::find(work.begin(), work.end(), j) != work.end()) continue;
      const double cp = c(j).dot(step);
      if (cp >= -1e-14) continue;
      const double t = std::max(0.0, (b(j) - c(j).dot(x)) / cp);
      if (t < alpha) alpha = t, block = j;
    }
    x += alpha * step;
    if (block >= 0) work.push_back(block);
  }
  return false;
}

// KKT conditions of the unscaled result, to tol relative to the data's size.
void expect_kkt(const DenseQp& p, const QpSolver& s, double tol) {
  const VectorXd& x = s.x();
  const VectorXd& y = s.y();
  const VectorXd Ax = p.A * x;
  const double scale = 1 + p.q.lpNorm<Eigen::Infinity>();
  EXPECT_LE((p.P * x + p.q + p.A.transpose() * y).lpNorm<Eigen::Infinity>(), tol * scale);
  for (int i = 0; i < p.A.rows(); ++i) {
    const double t = tol * (1 + std::abs(Ax(i)));
    EXPECT_GE(Ax(i), p.l(i) - t) << "row " << i;
    EXPECT_LE(Ax(i), p.u(i) + t) << "row " << i;
    if (y(i) > tol * scale) {
      EXPECT_NEAR(Ax(i), p.u(i), t) << "y > 0 off the upper bound, row " << i;
    }
    if (y(i) < -tol * scale) {
      EXPECT_NEAR(Ax(i), p.l(i), t) << "y < 0 off the lower bound, row " << i;
    }
    EXPECT_NEAR(s.z()(i), std::clamp(Ax(i), p.l(i), p.u(i)), t);
  }
}

// Tolerances: with eps 1e-8 and polishing, x solves the active set's KKT system to refinement
// accuracy (~1e-12); 1e-6 relative leaves room for an unpolished finish at eps 1e-8 with
// lambda_min(P) >= 0.1 (error <~ 1e-7).
TEST(Qp, RandomStrictlyConvexMatchesActiveSet) {
  std::mt19937 g(7);
  int polished = 0;
  const int trials = 16;
  for (int trial = 0; trial < trials; ++trial) {
    const int n = 5 + trial * 25 / (trials - 1), m = n / 2 + static_cast<int>(g() % (2 * n));
    const DenseQp p = random_qp(g, n, m);
    VectorXd x_ref, y_ref;
    ASSERT_TRUE(active_set(p, x_ref, y_ref)) << "trial " << trial;
    QpSolver s;
    ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved) << s.last_error();
    const QpInfo& info = s.solve();
    ASSERT_EQ(info.status, QpStatus::Solved) << "trial " << trial;
    polished += info.polished;
    EXPECT_LE((s.x() - x_ref).lpNorm<Eigen::Infinity>(),
              1e-6 * (1 + x_ref.lpNorm<Eigen::Infinity>()))
        << "trial " << trial << " n " << n << " m " << m;
    // multipliers are unique too: random rows keep the active ones linearly independent
    EXPECT_LE((s.y() - y_ref).lpNorm<Eigen::Infinity>(),
              1e-6 * (1 + y_ref.lpNorm<Eigen::Infinity>()));
    expect_kkt(p, s, 1e-6);
    EXPECT_NEAR(info.objective, 0.5 * x_ref.dot(p.P * x_ref) + p.q.dot(x_ref),
                1e-6 * (1 + std::abs(info.objective)));
  }
  EXPECT_GE(polished, trials - 2);  // polishing is the rule, not the exception
}

// Without polishing the ADMM answer alone: eps 1e-7, x to 1e-4 relative (measured ~1e-6).
TEST(Qp, RandomWithoutPolishingIsAccurate) {
  std::mt19937 g(11);
  QpSettings set = tight();
  set.polish = false;
  set.eps_abs = set.eps_rel = 1e-7;
  for (int trial = 0; trial < 6; ++trial) {
    const DenseQp p = random_qp(g, 12, 18);
    VectorXd x_ref, y_ref;
    ASSERT_TRUE(active_set(p, x_ref, y_ref));
    QpSolver s;
    ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
    ASSERT_EQ(s.solve().status, QpStatus::Solved);
    EXPECT_FALSE(s.info().polished);
    EXPECT_LE((s.x() - x_ref).lpNorm<Eigen::Infinity>(),
              1e-4 * (1 + x_ref.lpNorm<Eigen::Infinity>()));
    expect_kkt(p, s, 1e-4);
  }
}

// Rows scaled by S and variables by T (x = T x'), over six decades each: the same solution
// (x = T x', y = S y'), so the equilibration and the unscaling are consistent.
TEST(Qp, BadlyScaledDataGiveTheSameSolution) {
  std::mt19937 g(23);
  std::uniform_real_distribution<double> U(-3, 3);
  const DenseQp p = random_qp(g, 12, 18);
  const VectorXd S = VectorXd::NullaryExpr(18, [&] { return std::pow(10.0, U(g)); });
  const VectorXd T = VectorXd::NullaryExpr(12, [&] { return std::pow(10.0, U(g)); });
  DenseQp p2 = p;
  p2.P = T.asDiagonal() * p.P * T.asDiagonal();
  p2.q = T.cwiseProduct(p.q);
  p2.A = S.asDiagonal() * p.A * T.asDiagonal();
  p2.l = S.cwiseProduct(p.l);
  p2.u = S.cwiseProduct(p.u);
  QpSolver s, s2;
  ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved);
  ASSERT_EQ(setup(s2, p2, tight()), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  ASSERT_EQ(s2.solve().status, QpStatus::Solved);
  EXPECT_TRUE(s.info().polished && s2.info().polished);
  // both polished, the same active set: agreement to refinement accuracy, 1e-6 relative is loose
  EXPECT_LE((T.cwiseProduct(s2.x()) - s.x()).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + s.x().norm()));
  EXPECT_LE((S.cwiseProduct(s2.y()) - s.y()).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + s.y().norm()));
}

TEST(Qp, EqualityConstrainedMatchesDenseKkt) {
  std::mt19937 g(3);
  DenseQp p = random_qp(g, 8, 3);
  p.l = p.u = p.A * p.x0;
  MatrixXd K = MatrixXd::Zero(11, 11);
  K << p.P, p.A.transpose(), p.A, MatrixXd::Zero(3, 3);
  VectorXd rhs(11);
  rhs << -p.q, p.u;
  const VectorXd ref = K.fullPivLu().solve(rhs);
  QpSolver s;
  ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  // the KKT matrix is well conditioned here: 1e-7 relative is far above its rounding error
  EXPECT_LE((s.x() - ref.head(8)).lpNorm<Eigen::Infinity>(),
            1e-7 * (1 + ref.lpNorm<Eigen::Infinity>()));
  EXPECT_LE((s.y() - ref.tail(3)).lpNorm<Eigen::Infinity>(),
            1e-7 * (1 + ref.lpNorm<Eigen::Infinity>()));
}

// min -x1 - 2 x2, x1 + x2 <= 4, x1 + 3 x2 <= 6, 0 <= x <= 10: the unique vertex (3, 1), value -5.
TEST(Qp, LinearProgramReachesVertex) {
  const DenseQp p{MatrixXd::Zero(2, 2), mat(4, 2, {1, 1, 1, 3, 1, 0, 0, 1}),
                  vec({-1, -2}),        vec({-kInf, -kInf, 0, 0}),
                  vec({4, 6, 10, 10}),  VectorXd()};
  QpSolver s;
  ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  EXPECT_TRUE(s.info().polished);
  EXPECT_NEAR(s.x()(0), 3, 1e-7);  // polished: the vertex solve is exact to rounding
  EXPECT_NEAR(s.x()(1), 1, 1e-7);
  EXPECT_NEAR(s.info().objective, -5, 1e-7);
  EXPECT_NEAR(s.y()(0), 0.5, 1e-7);  // multipliers of the two active rows: (0.5, 0.5)
  EXPECT_NEAR(s.y()(1), 0.5, 1e-7);
}

TEST(Qp, PrimalInfeasibleGivesCertificate) {
  // x1 + x2 >= 2 and x1 + x2 <= 1
  const DenseQp p{MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 2), VectorXd::Zero(2),
                  vec({2, -kInf}),          vec({kInf, 1}),       VectorXd()};
  QpSolver s;
  ASSERT_EQ(setup(s, p, {}), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::PrimalInfeasible);
  const VectorXd& dy = s.certificate();
  ASSERT_EQ(dy.size(), 2);
  EXPECT_NEAR(dy.lpNorm<Eigen::Infinity>(), 1, 1e-12);  // normalized
  // the detection test itself bounds ||A'dy|| by eps_prim_inf ||dy|| = 1e-5
  EXPECT_LE((p.A.transpose() * dy).lpNorm<Eigen::Infinity>(), 1e-5);
  double support = 0;  // u'max(dy, 0) + l'min(dy, 0), an infinite bound must meet dy = 0
  for (int i = 0; i < 2; ++i) {
    if (dy(i) > 0) support += p.u(i) * dy(i);
    if (dy(i) < 0) support += p.l(i) * dy(i);
  }
  EXPECT_LT(support, 0);
  EXPECT_TRUE(s.x().allFinite());
  EXPECT_TRUE(s.y().allFinite());
  EXPECT_EQ(s.info().objective, kInf);
}

TEST(Qp, DualInfeasibleGivesCertificate) {
  // min -x1 with only x2 bounded (and x1 >= 0, a one-sided row)
  const DenseQp p{MatrixXd::Zero(2, 2), mat(2, 2, {0, 1, 1, 0}), vec({-1, 0}),
                  vec({-1, 0}),         vec({1, kInf}),          VectorXd()};
  QpSolver s;
  ASSERT_EQ(setup(s, p, {}), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::DualInfeasible);
  const VectorXd& dx = s.certificate();
  ASSERT_EQ(dx.size(), 2);
  EXPECT_LT(p.q.dot(dx), 0);
  EXPECT_LE(std::abs(dx(1)), 1e-5);  // (A dx)_0 within eps_dual_inf of the bounded row's cone
  EXPECT_GT(dx(0), 0);
  EXPECT_TRUE(s.x().allFinite());
  EXPECT_EQ(s.info().objective, -kInf);
}

TEST(Qp, InvalidInputIsReported) {
  const MatrixXd I = MatrixXd::Identity(2, 2);
  const VectorXd q = VectorXd::Ones(2), l = -VectorXd::Ones(2), u = VectorXd::Ones(2);
  const VectorXd nan_q = vec({1, std::nan("")});
  const VectorXd nan_l = vec({std::nan(""), 0});
  const VectorXd inf_l = vec({kInf, 0});
  const MatrixXd indefinite = vec({1, -1}).asDiagonal();
  MatrixXd nan_A = I;
  nan_A(1, 0) = std::nan("");
  struct Case {
    const char* name;
    MatrixXd P, A;
    VectorXd q, l, u;
  };
  const std::vector<Case> cases = {
      {"NaN in q", I, I, nan_q, l, u},
      {"NaN in A", I, nan_A, q, l, u},
      {"NaN bound", I, I, q, nan_l, u},
      {"l = +inf", I, I, q, inf_l, u},
      {"l > u", I, I, q, u, l},
      {"q too long", I, I, VectorXd::Ones(3), l, u},
      {"A has 3 columns", I, MatrixXd::Ones(2, 3), q, l, u},
      {"l too short", I, I, q, VectorXd::Zero(1), u},
      {"P not square", MatrixXd::Ones(2, 3), I, q, l, u},
      {"P lower triangular", mat(2, 2, {2, 0, 1, 2}), I, q, l, u},
      {"P indefinite", indefinite, I, q, l, u},
      // equality rows (rho 1e3 x) would hide the negative curvature from the KKT inertia
      {"P indefinite, equalities", indefinite, I, q, l * 0, u * 0},
  };
  for (const Case& c : cases) {
    QpSolver s;
    QpStatus status = QpStatus::Solved;
    EXPECT_NO_THROW(status = s.setup(sp(c.P), c.q, sp(c.A), c.l, c.u));
    EXPECT_EQ(status, QpStatus::InvalidInput) << c.name;
    EXPECT_FALSE(s.last_error().empty()) << c.name;
    EXPECT_EQ(s.solve().status, QpStatus::InvalidInput) << c.name;
    EXPECT_TRUE(s.x().allFinite()) << c.name;
  }
  QpSettings bad;
  bad.alpha = 2.5;
  QpSolver s;
  EXPECT_EQ(s.setup(sp(I), q, sp(I), l, u, bad), QpStatus::InvalidInput);
  // A rejected update blocks solve() until a good one arrives.
  ASSERT_EQ(s.setup(sp(I), q, sp(I), l, u), QpStatus::Solved);
  EXPECT_EQ(s.update_vectors(nan_q, l, u), QpStatus::InvalidInput);
  EXPECT_EQ(s.solve().status, QpStatus::InvalidInput);
  EXPECT_EQ(s.x(), VectorXd::Zero(2));
  EXPECT_EQ(s.update_vectors(q, l, u), QpStatus::Solved);
  EXPECT_EQ(s.solve().status, QpStatus::Solved);
  EXPECT_NEAR(s.x()(0), -1, 1e-4);  // min 1/2|x|^2 + x'1 on the box: x = -1, to eps 1e-4
  EXPECT_EQ(s.update_matrices(sp(indefinite), sp(I)), QpStatus::InvalidInput);
  EXPECT_EQ(s.solve().status, QpStatus::InvalidInput);
}

TEST(Qp, UpdateMatricesMatchesFreshSetup) {
  std::mt19937 g(5);
  QpSettings set = tight();
  set.adaptive_rho = false;  // so that the factorization count is exact
  DenseQp p = random_qp(g, 15, 20);
  QpSolver s;
  ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
  EXPECT_EQ(s.info().factorizations, 1);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  // Same pattern, new values; then A with an entry dropped (a subset of the pattern).
  DenseQp p2 = p;
  p2.P = p.P + 0.5 * MatrixXd::Identity(15, 15);
  p2.A = 1.3 * p.A;
  Eigen::Index r = 0, c = 0;
  p.A.cwiseAbs().maxCoeff(&r, &c);
  DenseQp p3 = p2;
  p3.A(r, c) = 0;
  int expected = 1;
  for (const DenseQp* next : {&p2, &p3}) {
    ASSERT_EQ(s.update_matrices(sp(next->P), sp(next->A)), QpStatus::Solved) << s.last_error();
    EXPECT_EQ(s.info().factorizations, ++expected);
    ASSERT_EQ(s.solve().status, QpStatus::Solved);
    QpSolver fresh;
    ASSERT_EQ(setup(fresh, *next, set), QpStatus::Solved);
    ASSERT_EQ(fresh.solve().status, QpStatus::Solved);
    // both solve to eps 1e-8 (polished): they agree far inside 1e-6 relative
    EXPECT_LE((s.x() - fresh.x()).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + fresh.x().norm()));
    EXPECT_EQ(s.info().factorizations, expected);
  }
  // A new structural entry is refused.
  MatrixXd A4 = p2.A;
  Eigen::Index zr = 0, zc = 0;
  ASSERT_EQ((p2.A.array() == 0).cast<int>().maxCoeff(&zr, &zc), 1);
  A4(zr, zc) = 1;
  EXPECT_EQ(s.update_matrices(sp(p2.P), sp(A4)), QpStatus::InvalidInput);
  EXPECT_FALSE(s.last_error().empty());
  EXPECT_EQ(s.solve().status, QpStatus::InvalidInput);
}

TEST(Qp, UpdateVectorsDoesNotRefactor) {
  std::mt19937 g(9);
  QpSettings set = tight();
  set.adaptive_rho = false;
  DenseQp p = random_qp(g, 12, 16);
  QpSolver s;
  ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  DenseQp p2 = p;
  p2.q = 0.7 * p.q;
  p2.l.array() -= 0.1;  // row types unchanged: equalities stay equalities
  p2.u.array() -= 0.1;
  ASSERT_EQ(s.update_vectors(p2.q, p2.l, p2.u), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  EXPECT_EQ(s.info().factorizations, 1);
  QpSolver fresh;
  ASSERT_EQ(setup(fresh, p2, set), QpStatus::Solved);
  ASSERT_EQ(fresh.solve().status, QpStatus::Solved);
  EXPECT_LE((s.x() - fresh.x()).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + fresh.x().norm()));
  // An inequality turned equality changes its rho: one refactorization (documented).
  int row = 0;
  while (row < 16 && (p2.l(row) == p2.u(row) || p2.l(row) == -kInf)) ++row;
  ASSERT_LT(row, 16);
  p2.u(row) = p2.l(row);
  ASSERT_EQ(s.update_vectors(p2.q, p2.l, p2.u), QpStatus::Solved);
  EXPECT_EQ(s.info().factorizations, 2);
}

TEST(Qp, WarmStartNeedsFewerIterations) {
  std::mt19937 g(13);
  const DenseQp p = random_qp(g, 20, 30);
  QpSolver cold;
  ASSERT_EQ(setup(cold, p, tight()), QpStatus::Solved);
  const int cold_iterations = cold.solve().iterations;
  ASSERT_EQ(cold.info().status, QpStatus::Solved);
  QpSolver warm;
  ASSERT_EQ(setup(warm, p, tight()), QpStatus::Solved);
  warm.warm_start(cold.x(), cold.y());
  ASSERT_EQ(warm.solve().status, QpStatus::Solved);
  EXPECT_LE(2 * warm.info().iterations, cold_iterations);
  EXPECT_LE((warm.x() - cold.x()).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + cold.x().norm()));
  // Re-solving keeps the previous solution as the start by default.
  ASSERT_EQ(cold.solve().status, QpStatus::Solved);
  EXPECT_LE(2 * cold.info().iterations, cold_iterations);
}

// The ADMM loop allocates nothing (polishing and rho changes refactor, which may: both off).
TEST(Qp, SolveAndUpdateVectorsDoNotAllocate) {
  std::mt19937 g(29);
  const DenseQp p = random_qp(g, 20, 30);
  QpSettings set = tight();
  set.polish = false;
  set.adaptive_rho = false;
  QpSolver s;
  ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
  const VectorXd q2 = 0.5 * p.q;
  g_eigen_asserts = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  const QpStatus first = s.solve().status;
  const QpStatus update = s.update_vectors(q2, p.l, p.u);
  const QpStatus second = s.solve().status;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(first, QpStatus::Solved);
  EXPECT_EQ(update, QpStatus::Solved);
  EXPECT_EQ(second, QpStatus::Solved);
  EXPECT_EQ(g_eigen_asserts, 0);
}

TEST(Qp, MaxIterationsAndTimeLimitKeepFiniteIterate) {
  std::mt19937 g(17);
  const DenseQp p = random_qp(g, 30, 50);
  QpSettings set = tight();
  set.max_iter = 5;
  QpSolver s;
  ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
  EXPECT_EQ(s.solve().status, QpStatus::MaxIterations);
  EXPECT_EQ(s.info().iterations, 5);
  EXPECT_FALSE(s.info().polished);
  EXPECT_EQ(s.x().size(), 30);
  EXPECT_TRUE(s.x().allFinite() && s.y().allFinite() && s.z().allFinite());
  // new settings for the next solve, bad ones refused without harm
  QpSettings bad = tight();
  bad.eps_abs = -1;
  EXPECT_EQ(s.update_settings(bad), QpStatus::InvalidInput);
  EXPECT_EQ(s.update_settings(tight()), QpStatus::Solved);
  EXPECT_EQ(s.solve().status, QpStatus::Solved);
  // a limit no iteration can meet: the status, never a duration, is asserted
  set = tight();
  set.time_limit = 1e-12;
  ASSERT_EQ(setup(s, p, set), QpStatus::Solved);
  EXPECT_EQ(s.solve().status, QpStatus::TimeLimit);
  EXPECT_EQ(s.info().iterations, 1);
  EXPECT_TRUE(s.x().allFinite());
}

// No constraint rows, and free rows (bounds infinite or beyond 1e20): x = -P^-1 q.
TEST(Qp, UnconstrainedAndFreeRows) {
  std::mt19937 g(19);
  DenseQp p = random_qp(g, 10, 0);
  const VectorXd ref = -p.P.ldlt().solve(p.q);
  QpSolver s;
  ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  EXPECT_LE((s.x() - ref).lpNorm<Eigen::Infinity>(), 1e-7 * (1 + ref.norm()));  // eps 1e-8 / 0.1
  p.A = MatrixXd::Ones(2, 10);
  p.l = vec({-kInf, -1e25});
  p.u = vec({kInf, 1e20});
  ASSERT_EQ(setup(s, p, tight()), QpStatus::Solved);
  ASSERT_EQ(s.solve().status, QpStatus::Solved);
  EXPECT_LE((s.x() - ref).lpNorm<Eigen::Infinity>(), 1e-7 * (1 + ref.norm()));
}

}  // namespace test_qp

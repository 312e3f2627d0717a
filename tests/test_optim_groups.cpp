// optim::Problem on groups, against closed-form minimizers: chordal rotation averaging on SO3
// (the projection of the arithmetic mean onto SO3), quaternion averaging on S3 (the normalized
// sum of the sign-aligned quaternions), the geodesic (Karcher) mean of a sample symmetric about
// a centre C (exactly C), and point-set registration on SE3 (Kabsch / Horn / Umeyama without
// scale).  Each is solved from far starts by the dense (solve_dense) and the sparse
// (solve_sparse) Levenberg-Marquardt, with Jacobians by ceres::Jet; the analytic Jacobians of
// the chordal and quaternion residuals are checked against liekit::numerical_jacobian.
//
// Tolerances.  The closed forms are exact to rounding (a 3x3 SVD, a sum and a norm: ~1e-15).
// The solvers run with tolerances at the resolution of double (dense: ftol = xtol = 1e-15,
// gtol = 0, as benchmarks/nist_lm.cpp; sparse: ftol = 1e-15, gtol = 1e-14, xtol = 1e-14).  Both
// accept a step only on a decrease of the cost, and near x* the cost is c* + 0.5 e^T H e
// (H = J^T J to first order): once 0.5 e^T H e is below the rounding of c* (a few eps c*), no
// step can be seen to help and the solvers stop (Ftol, or Xtol after rejected steps), at an
// error up to |e| ~ sqrt(ftol |r*|^2 / lambda_min(H)).  For the averaging problems, whose
// residuals do not vanish at x* (|r*|^2 ~ 1..5), that is a few 1e-9 rad (5.2e-9 measured for
// the chordal mean): not rounding level, and above the 1e-9 one might expect.  Only a stop on
// the gradient would resolve x* further, and it does not come first: the gradient is still
// ~lambda |e| there.  So each solution is checked to solution_tolerance(): twice that bound
// (computed at the closed form; 1.2e-8..2.2e-8 here) plus 1e-13 for rounding, and the
// tolerance itself is asserted below 1e-7.  The registration problem has small residuals (noise
// 0.01) and converges almost quadratically: it ends at ~1e-13, its tolerance is ~1e-9.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <vector>

#include "liekit/ceres/problem_autodiff.hpp"
#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"
#include "liekit/optim/lm_dense.hpp"
#include "liekit/optim/lm_sparse.hpp"
#include "liekit/optim/problem.hpp"

namespace test_optim_groups {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;
using liekit::Rebind;
using liekit::S3d;
using liekit::SE3d;
using liekit::SO3d;
using liekit::optim::add_autodiff_residual;
using liekit::optim::Problem;
using liekit::optim::Var;

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// The ftol of both solvers.
constexpr double kFtol = 1e-15;
// Jacobians by hand against numerical_jacobian (Richardson-extrapolated central differences,
// error ~eps^(4/5) ~ 3e-13 relative to the derivatives, which are O(1) here): 1e-10 as Tol::fd
// in test_kit.hpp.
constexpr double kNumericalTol = 1e-10;
// Jet and hand-written Jacobians of the same residual: both exact to a few roundings of O(1)
// entries.
constexpr double kExactTol = 1e-14;

Vector3d gaussian3(std::mt19937_64& urbg) {
  std::normal_distribution<double> n;
  const double x = n(urbg), y = n(urbg), z = n(urbg);
  return {x, y, z};
}

Vector3d unit3(std::mt19937_64& urbg) {
  return gaussian3(urbg).normalized();
}

liekit::optim::Options dense_options() {
  liekit::optim::Options o;
  o.ftol = kFtol;
  o.xtol = 1e-15;
  o.gtol = 0.0;
  return o;
}

liekit::optim::SparseOptions sparse_options() {
  liekit::optim::SparseOptions o;
  o.ftol = kFtol;
  o.gtol = 1e-14;
  o.xtol = 1e-14;
  o.max_iterations = 500;
  return o;
}

enum class Solver { Dense, Sparse };

const char* name(Solver s) {
  return s == Solver::Dense ? "dense" : "sparse";
}

// Minimizes the problem that build(problem, variable) sets up, from x0; asserts convergence.
template <class G, class Build>
G solve(Solver solver, const G& x0, const Build& build) {
  G x = x0;
  Problem problem;
  const Var<G> v = problem.add_variable(x);
  build(problem, v);
  if (solver == Solver::Dense) {
    const liekit::optim::Summary s = liekit::optim::solve_dense(problem, dense_options());
    EXPECT_TRUE(s.converged()) << "dense: " << liekit::optim::to_string(s.termination) << ", "
                               << s.message;
  } else {
    const liekit::optim::SparseSummary s = liekit::optim::solve_sparse(problem, sparse_options());
    EXPECT_TRUE(s.converged()) << "sparse: " << liekit::optim::to_string(s.termination) << ", "
                               << s.message;
  }
  return x;
}

// The tolerance on a solution (see the top of the file): a stop on the cost leaves an error e
// with e^T H e below ~ftol |r*|^2, H = J^T J at the closed form x*, so |e| is below
// sqrt(ftol |r*|^2 / lambda_min(H)) (errors measured here: at most 0.45 of it); twice that,
// plus 1e-13 for the rounding of x* and of the iterate.  Asserted below 1e-7, so that the check
// still means something.
template <class G, class Build>
double solution_tolerance(const G& x_star, const Build& build) {
  G x = x_star;
  Problem p;
  build(p, p.add_variable(x));
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  EXPECT_TRUE(liekit::optim::evaluate(p, r, &J));
  const Eigen::MatrixXd H = J.transpose() * J;
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues()(0);
  const double tol = 2.0 * std::sqrt(kFtol * r.squaredNorm() / lambda_min) + 1e-13;
  EXPECT_LT(tol, 1e-7);
  return tol;
}

// ---- chordal rotation averaging on SO3 -------------------------------------------------------

// r = vec(R - R_i): the chordal (Frobenius) distance.
struct Chordal {
  SO3d Ri;
  template <class T>
  bool operator()(const Rebind<SO3d, T>& R, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(r);
    out = R.coeffs() - Ri.coeffs().cast<T>();
    return true;
  }
};

// The same residual with its Jacobian by hand: d vec(R exp(d)) / dd = vec(R hat(e_k)) per k.
struct ChordalAnalytic {
  SO3d Ri;
  bool operator()(const SO3d& R, Vector9d& r, Eigen::Matrix<double, 9, 3>* J) const {
    r = R.coeffs() - Ri.coeffs();
    if (J != nullptr) {
      const Matrix3d M = R.rotation_matrix();
      for (int k = 0; k < 3; ++k) {
        const Matrix3d dR = M * SO3d::hat(Vector3d::Unit(k));
        J->col(k) = Eigen::Map<const Vector9d>(dR.data());
      }
    }
    return true;
  }
};

SO3d so3_from_matrix(const Matrix3d& R) {
  return SO3d::from_coeffs_unchecked(Eigen::Map<const Vector9d>(R.data()));
}

// argmin over SO3 of sum |R - R_i|_F^2 = argmax tr(R^T M), M = mean(R_i): with M = U S V^T,
// R* = U diag(1, 1, det(U V^T)) V^T.
SO3d chordal_mean(const std::vector<SO3d>& Rs) {
  Matrix3d M = Matrix3d::Zero();
  for (const SO3d& R : Rs) M += R.rotation_matrix();
  M /= static_cast<double>(Rs.size());
  const Eigen::JacobiSVD<Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix3d U = svd.matrixU(), V = svd.matrixV();
  const double d = (U * V.transpose()).determinant() < 0 ? -1.0 : 1.0;
  return so3_from_matrix(U * Eigen::Vector3d(1.0, 1.0, d).asDiagonal() * V.transpose());
}

// N rotations C exp(sigma n_i), n_i ~ N(0, I).
std::vector<SO3d> noisy_rotations(const SO3d& C, int n, double sigma, std::mt19937_64& urbg) {
  std::vector<SO3d> Rs;
  for (int i = 0; i < n; ++i) Rs.push_back(C * SO3d::exp(sigma * gaussian3(urbg)));
  return Rs;
}

TEST(OptimGroups, ChordalRotationAveraging) {
  std::mt19937_64 urbg(11);
  const SO3d C = SO3d::Random(urbg);
  const std::vector<SO3d> Rs = noisy_rotations(C, 20, 0.2, urbg);
  const SO3d expected = chordal_mean(Rs);
  const Matrix3d E = expected.rotation_matrix();
  ASSERT_LT((E.transpose() * E - Matrix3d::Identity()).norm(), 1e-14);  // a rotation
  const auto build = [&](Problem& p, Var<SO3d> v) {
    for (const SO3d& Ri : Rs) add_autodiff_residual<9>(p, Chordal{Ri}, v);
  };
  const double tol = solution_tolerance(expected, build);
  // From the identity and from 2 rad away from the answer (less than pi, so downhill from there
  // leads to the minimum: the other critical points of tr(R^T M) are at pi).
  const std::vector<SO3d> starts = {SO3d::Identity(), expected * SO3d::exp(2.0 * unit3(urbg))};
  for (const SO3d& x0 : starts) {
    ASSERT_GT(x0.rminus(expected).norm(), 1.0);
    for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
      const SO3d R = solve(solver, x0, build);
      EXPECT_LT(R.rminus(expected).norm(), tol)
          << name(solver) << " from " << x0.rminus(expected).transpose();
    }
  }
}

TEST(OptimGroups, ChordalAnalyticJacobian) {
  std::mt19937_64 urbg(12);
  const SO3d Ri = SO3d::Random(urbg), R = SO3d::Random(urbg);
  const ChordalAnalytic f{Ri};
  const auto r_of = [&](const SO3d& x) {
    Vector9d r;
    f(x, r, nullptr);
    return r;
  };
  const Eigen::Matrix<double, 9, 3> Jn = liekit::numerical_jacobian(r_of, R);
  Vector9d r;
  Eigen::Matrix<double, 9, 3> J;
  ASSERT_TRUE(f(R, r, &J));
  EXPECT_LT((J - Jn).norm(), kNumericalTol * Jn.norm());

  // Through the Problem (the row-major write of the analytic block) and against the Jet one.
  SO3d x = R;
  Eigen::VectorXd ra, rj;
  Eigen::MatrixXd Ja, Jj;
  {
    Problem p;
    p.add_analytic_residual<9>(f, p.add_variable(x));
    ASSERT_TRUE(liekit::optim::evaluate(p, ra, &Ja));
  }
  {
    Problem p;
    add_autodiff_residual<9>(p, Chordal{Ri}, p.add_variable(x));
    ASSERT_TRUE(liekit::optim::evaluate(p, rj, &Jj));
  }
  EXPECT_EQ(ra, r);
  EXPECT_LT((Ja - J).norm(), kExactTol);
  EXPECT_LT((Jj - J).norm(), kExactTol);

  // The analytic residuals solve the averaging problem as well.
  const std::vector<SO3d> Rs = noisy_rotations(Ri, 10, 0.3, urbg);
  const SO3d expected = chordal_mean(Rs);
  const auto build = [&](Problem& p, Var<SO3d> v) {
    for (const SO3d& Rk : Rs) p.add_analytic_residual<9>(ChordalAnalytic{Rk}, v);
  };
  const double tol = solution_tolerance(expected, build);
  for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
    EXPECT_LT(solve(solver, R, build).rminus(expected).norm(), tol) << name(solver);
  }
}

// ---- quaternion averaging on S3 --------------------------------------------------------------

// r = q - q_i in the coefficients (x, y, z, w).
struct QuaternionDifference {
  Vector4d qi;
  template <class T>
  bool operator()(const Rebind<S3d, T>& q, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 4, 1>> out(r);
    out = q.coeffs() - qi.cast<T>();
    return true;
  }
};

// By hand: q exp(d) = q (d/2, 1) to first order, so column k is (q (e_k / 2, 0)).coeffs().
struct QuaternionDifferenceAnalytic {
  Vector4d qi;
  bool operator()(const S3d& q, Vector4d& r, Eigen::Matrix<double, 4, 3>* J) const {
    r = q.coeffs() - qi;
    if (J != nullptr) {
      const Eigen::Quaterniond qe(q.coeffs()(3), q.coeffs()(0), q.coeffs()(1), q.coeffs()(2));
      for (int k = 0; k < 3; ++k) {
        const Vector3d e = 0.5 * Vector3d::Unit(k);
        J->col(k) = (qe * Eigen::Quaterniond(0.0, e.x(), e.y(), e.z())).coeffs();
      }
    }
    return true;
  }
};

// The q_i, sign-aligned to the hemisphere of the first.
std::vector<Vector4d> aligned(const std::vector<Vector4d>& qs) {
  std::vector<Vector4d> out;
  for (const Vector4d& q : qs) out.push_back(q.dot(qs.front()) < 0 ? Vector4d(-q) : q);
  return out;
}

// argmin over |q| = 1 of sum |q - q_i|^2 = argmax q . sum q_i: the normalized sum.
S3d quaternion_mean(const std::vector<Vector4d>& qs) {
  Vector4d s = Vector4d::Zero();
  for (const Vector4d& q : qs) s += q;
  return S3d::from_coeffs_unchecked(s / s.norm());
}

TEST(OptimGroups, QuaternionAveraging) {
  std::mt19937_64 urbg(21);
  const S3d C = S3d::Random(urbg);
  std::bernoulli_distribution flip(0.5);
  std::vector<Vector4d> raw;
  for (int i = 0; i < 20; ++i) {
    const Vector4d q = (C * S3d::exp(0.3 * gaussian3(urbg))).coeffs();
    raw.push_back(flip(urbg) ? Vector4d(-q) : q);  // both signs of each rotation occur
  }
  const std::vector<Vector4d> qs = aligned(raw);
  const S3d expected = quaternion_mean(qs);
  const auto build = [&](Problem& p, Var<S3d> v) {
    for (const Vector4d& qi : qs) add_autodiff_residual<4>(p, QuaternionDifference{qi}, v);
  };
  const double tol = solution_tolerance(expected, build);
  // The identity, 1.25 rad away on the sphere (a rotation of 2.5 rad), and 2.8 rad away (in the
  // far hemisphere, near the maximum -q*, which the solver must leave for q*, not -q*).  The
  // error is measured in S3, where q and -q are 2 pi apart.
  const std::vector<S3d> starts = {S3d::Identity(), expected * S3d::exp(2.5 * unit3(urbg)),
                                   expected * S3d::exp(5.6 * unit3(urbg))};
  for (const S3d& x0 : starts) {
    for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
      const S3d q = solve(solver, x0, build);
      EXPECT_LT(q.rminus(expected).norm(), tol)
          << name(solver) << " from " << x0.coeffs().transpose();
      EXPECT_NEAR(q.coeffs().norm(), 1.0, 1e-15);  // steps are on the sphere
    }
  }

  // The analytic Jacobian against numerical_jacobian, and the analytic problem's solution.
  const QuaternionDifferenceAnalytic f{qs[3]};
  const S3d q0 = starts[1];
  const auto r_of = [&](const S3d& x) {
    Vector4d r;
    f(x, r, nullptr);
    return r;
  };
  const Eigen::Matrix<double, 4, 3> Jn = liekit::numerical_jacobian(r_of, q0);
  Vector4d r;
  Eigen::Matrix<double, 4, 3> J;
  ASSERT_TRUE(f(q0, r, &J));
  EXPECT_LT((J - Jn).norm(), kNumericalTol * Jn.norm());
  S3d x = q0;
  Problem p;
  add_autodiff_residual<4>(p, QuaternionDifference{qs[3]}, p.add_variable(x));
  Eigen::VectorXd rj;
  Eigen::MatrixXd Jj;
  ASSERT_TRUE(liekit::optim::evaluate(p, rj, &Jj));
  EXPECT_LT((Jj - J).norm(), kExactTol);

  const auto build_analytic = [&](Problem& pa, Var<S3d> v) {
    for (const Vector4d& qi : qs) {
      pa.add_analytic_residual<4>(QuaternionDifferenceAnalytic{qi}, v);
    }
  };
  for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
    EXPECT_LT(solve(solver, q0, build_analytic).rminus(expected).norm(), tol) << name(solver);
  }
}

// ---- geodesic (Karcher) mean on SO3 ----------------------------------------------------------

// r = log(R_i^-1 R).
struct Geodesic {
  SO3d Ri;
  template <class T>
  bool operator()(const Rebind<SO3d, T>& R, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = (Ri.cast<T>().inverse() * R).log();
    return true;
  }
};

TEST(OptimGroups, KarcherMeanOfASymmetricSample) {
  // R = C exp(+-v_k): at C the residuals are -+v_k with Jacobians dr_expinv(-+v_k), and
  // dr_expinv(v)^T v = dr_expinv(-v) v = v, so the gradient sum_k (-v_k + v_k) vanishes: C is the
  // mean, exactly (and the only one, all samples being within pi/2 of C).
  std::mt19937_64 urbg(31);
  const SO3d C = SO3d::Random(urbg);
  std::vector<SO3d> Rs;
  for (const double angle : {0.3, 0.7, 1.1, 0.5}) {
    const Vector3d v = angle * unit3(urbg);
    Rs.push_back(C * SO3d::exp(v));
    Rs.push_back(C * SO3d::exp(-v));
  }
  const auto build = [&](Problem& p, Var<SO3d> v) {
    for (const SO3d& Ri : Rs) add_autodiff_residual<3>(p, Geodesic{Ri}, v);
  };
  const double tol = solution_tolerance(C, build);
  const std::vector<SO3d> starts = {SO3d::Identity(), C * SO3d::exp(2.0 * unit3(urbg))};
  for (const SO3d& x0 : starts) {
    for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
      EXPECT_LT(solve(solver, x0, build).rminus(C).norm(), tol)
          << name(solver) << " from " << x0.rminus(C).transpose();
    }
  }
}

// ---- point-set registration on SE3 -----------------------------------------------------------

// r = T p - q.
struct Registration {
  Vector3d p, q;
  template <class T>
  bool operator()(const Rebind<SE3d, T>& x, T* r) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out = x * p.cast<T>() - q.cast<T>();
    return true;
  }
};

// Kabsch / Horn without scale: t = q_bar - R p_bar and R maximizes tr(R H), H = sum p'_i q'_i^T
// over the centred sets; with H = U S V^T, R = V diag(1, 1, det(V U^T)) U^T.
SE3d kabsch(const std::vector<Vector3d>& P, const std::vector<Vector3d>& Q) {
  Vector3d p_bar = Vector3d::Zero(), q_bar = Vector3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i) {
    p_bar += P[i];
    q_bar += Q[i];
  }
  p_bar /= static_cast<double>(P.size());
  q_bar /= static_cast<double>(Q.size());
  Matrix3d H = Matrix3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i) H += (P[i] - p_bar) * (Q[i] - q_bar).transpose();
  const Eigen::JacobiSVD<Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix3d U = svd.matrixU(), V = svd.matrixV();
  const double d = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Matrix3d R = V * Vector3d(1.0, 1.0, d).asDiagonal() * U.transpose();
  const Eigen::Quaterniond q(R);
  Eigen::Matrix<double, 7, 1> c;
  c << q_bar - R * p_bar, q.coeffs();
  return SE3d::from_coeffs_unchecked(c);
}

TEST(OptimGroups, PointSetRegistration) {
  std::mt19937_64 urbg(41);
  std::uniform_real_distribution<double> cube(-1.0, 1.0);  // a 2 m cube
  std::normal_distribution<double> noise(0.0, 0.01);
  Vector6d a;
  a << 0.5, -0.3, 0.8, 2.0 * unit3(urbg);  // a rotation of 2 rad
  const SE3d T_true = SE3d::exp(a);
  std::vector<Vector3d> P, Q;
  for (int i = 0; i < 30; ++i) {
    const Vector3d p(cube(urbg), cube(urbg), cube(urbg));
    const double n1 = noise(urbg), n2 = noise(urbg), n3 = noise(urbg);
    P.push_back(p);
    Q.push_back(T_true * p + Vector3d(n1, n2, n3));
  }
  const SE3d expected = kabsch(P, Q);
  ASSERT_LT(expected.rminus(T_true).norm(), 0.05);  // the noise moves the answer by ~0.01
  const auto build = [&](Problem& p, Var<SE3d> v) {
    for (std::size_t i = 0; i < P.size(); ++i) {
      add_autodiff_residual<3>(p, Registration{P[i], Q[i]}, v);
    }
  };
  const double tol = solution_tolerance(expected, build);
  // From the identity (2 rad of rotation and 1 m of translation off) and from 2.5 rad of rotation
  // off the answer.
  Vector6d off;
  off << 0.0, 0.0, 0.0, 2.5 * unit3(urbg);
  const std::vector<SE3d> starts = {SE3d::Identity(), expected * SE3d::exp(off)};
  for (const SE3d& x0 : starts) {
    SE3d solutions[2];
    for (const Solver solver : {Solver::Dense, Solver::Sparse}) {
      const SE3d T = solve(solver, x0, build);
      EXPECT_LT(T.rminus(expected).norm(), tol)
          << name(solver) << " from " << x0.rminus(expected).transpose();
      solutions[solver == Solver::Dense ? 0 : 1] = T;
    }
    // Both within tol of the closed form, so within twice that of each other.
    EXPECT_LT(solutions[0].rminus(solutions[1]).norm(), 2 * tol);
  }
}

}  // namespace test_optim_groups

// SGal(3) (sgal3.hpp) against references that do not use its formulas: the matrix exponential
// of hat (Eigen's MatrixFunctions), products, inverses, conjugations and commutators of the
// 5 x 5 matrices, central differences, ceres::Jet derivatives, and long-double series of exp
// and dr_exp built from the commutators of this file's own hat.  (The group's run through the
// test kit's typed suites comes with its entry in test_kit.hpp's list.)
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/sgal3.hpp"
#include "test_throws.hpp"

namespace test_sgal3 {

using liekit::SE23d;
using liekit::SE3d;
using liekit::SGal3d;
using liekit::SGal3f;
using liekit_test::ThrowsNaming;
using Tangent = SGal3d::Tangent;
using Jacobian = SGal3d::Jacobian;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec10l = Eigen::Matrix<long double, 10, 1>;
using Mat5l = Eigen::Matrix<long double, 5, 5>;
using Mat10l = Eigen::Matrix<long double, 10, 10>;

template <class Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) {
  return static_cast<double>(m.cwiseAbs().maxCoeff());
}
// ||got - ref||_F / ||ref||_F, in long double.
template <class A, class B>
double rel(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<B>& ref) {
  const auto g = got.template cast<long double>().eval();
  const auto r = ref.template cast<long double>().eval();
  return static_cast<double>((g - r).norm() / r.norm());
}

// A tangent with rotation angle `angle` along a random axis, the other entries in [-1, 1].
Tangent tangent_at(std::mt19937& rng, double angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tangent a;
  for (int j = 0; j < 10; ++j) a(j) = u(rng);
  a.segment<3>(6) *= angle / a.segment<3>(6).norm();
  return a;
}

// Angles from 1e-9 (the Taylor branches) to 3 (near pi).
std::vector<Tangent> samples(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Tangent> out;
  for (const double angle : {1e-9, 1e-5, 1e-3, 0.1, 1.0, 2.0, 3.0}) {
    for (int n = 0; n < 4; ++n) out.push_back(tangent_at(rng, angle));
  }
  return out;
}

// The angles of the precision goal: 1e-10 .. pi, and both sides (1 -+ 1e-6 in theta^2) of every
// threshold of the coefficients SGal3 uses (numerics.hpp's and galilean.hpp's, all on theta^2).
// Those beyond pi (the half-angle switch at 11, the cosc4 derivative at 16) are for exp and its
// derivatives only: log returns angles up to pi.
std::vector<double> goal_angles() {
  std::vector<double> out = {1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 0.1, 0.5, 1.0, 2.0, 3.0, 3.14159};
  auto both_sides = [&](double limit) {
    out.push_back(std::sqrt(limit * (1 - 1e-6)));
    out.push_back(std::sqrt(limit * (1 + 1e-6)));
  };
  for (const auto& th : liekit::detail::kAngleThresholds<double>) both_sides(th.limit);
  for (const auto& th : liekit::detail::kGalileanThresholds<double>) both_sides(th.limit);
  return out;
}

// ---- the long-double references: this file's own hat, the commutator, the series -----------
Mat5l hat_l(const Vec10l& a) {
  Mat5l A = Mat5l::Zero();
  A(0, 1) = -a(8), A(0, 2) = a(7), A(1, 0) = a(8), A(1, 2) = -a(6), A(2, 0) = -a(7);
  A(2, 1) = a(6);
  for (int i = 0; i < 3; ++i) A(i, 3) = a(3 + i), A(i, 4) = a(i);
  A(3, 4) = a(9);
  return A;
}
Vec10l vee_l(const Mat5l& A) {
  Vec10l a;
  for (int i = 0; i < 3; ++i) a(i) = A(i, 4), a(3 + i) = A(i, 3);
  a(6) = A(2, 1), a(7) = A(0, 2), a(8) = A(1, 0), a(9) = A(3, 4);
  return a;
}
// Products by loops: Eigen's long-double product kernels cost compile time for nothing here.
template <int N>
Eigen::Matrix<long double, N, N> mul(const Eigen::Matrix<long double, N, N>& A,
                                     const Eigen::Matrix<long double, N, N>& B) {
  Eigen::Matrix<long double, N, N> C = Eigen::Matrix<long double, N, N>::Zero();
  for (int i = 0; i < N; ++i) {
    for (int k = 0; k < N; ++k) {
      for (int j = 0; j < N; ++j) C(i, j) += A(i, k) * B(k, j);
    }
  }
  return C;
}
// ad(a) column by column: vee(hat(a) hat(e_j) - hat(e_j) hat(a)).
Mat10l ad_l(const Vec10l& a) {
  Mat10l M;
  const Mat5l A = hat_l(a);
  for (int j = 0; j < 10; ++j) {
    const Mat5l B = hat_l(Vec10l::Unit(j));
    M.col(j) = vee_l(mul<5>(A, B) - mul<5>(B, A));
  }
  return M;
}
// sum_k X^k / (k + m)! (m = 0: exp; with X = -ad a and m = 1: dr_exp), to convergence.
template <int N>
Eigen::Matrix<long double, N, N> series(const Eigen::Matrix<long double, N, N>& X, int m) {
  using M = Eigen::Matrix<long double, N, N>;
  long double f = 1;
  for (int i = 2; i <= m; ++i) f *= i;
  M term = M::Identity() / f, sum = term;
  for (int k = 1; k < 200 && term.norm() > 1e-40L * sum.norm(); ++k) {
    term = mul<N>(term, X) / static_cast<long double>(k + m);
    sum += term;
  }
  return sum;
}
Mat5l exp_reference(const Vec10l& a) {
  return series<5>(hat_l(a), 0);
}
Mat10l dr_exp_reference(const Vec10l& a) {
  return series<10>(Mat10l(-ad_l(a)), 1);
}
// Gauss-Jordan with partial pivoting (dr_exp is well conditioned for angles below 2 pi).
Mat10l inverse_l(Mat10l A) {
  Mat10l B = Mat10l::Identity();
  for (int k = 0; k < 10; ++k) {
    int p = k;
    for (int i = k + 1; i < 10; ++i) {
      if (std::fabs(A(i, k)) > std::fabs(A(p, k))) p = i;
    }
    A.row(k).swap(A.row(p));
    B.row(k).swap(B.row(p));
    const long double pivot = A(k, k);
    A.row(k) /= pivot;
    B.row(k) /= pivot;
    for (int i = 0; i < 10; ++i) {
      if (i == k) continue;
      const long double f = A(i, k);
      A.row(i) -= f * A.row(k);
      B.row(i) -= f * B.row(k);
    }
  }
  return B;
}

// The reference series of this file agree with Eigen's matrix exponential (itself independent
// of both), so a wrong hat_l or ad_l would not pass unnoticed: 1e-13 (Pade, a few ulps).
TEST(SGal3, ReferencesAgreeWithEigen) {
  for (const auto& a : samples(11)) {
    const Vec10l al = a.cast<long double>();
    EXPECT_LT(max_abs(exp_reference(al).cast<double>() - SGal3d::hat(a).exp()), 1e-13);
    // dr_exp from the block-triangular exponential exp([[-ad, I], [0, 0]]) = [[e, dr_exp], ...]
    Eigen::Matrix<double, 20, 20> big = Eigen::Matrix<double, 20, 20>::Zero();
    big.topLeftCorner<10, 10>() = -ad_l(al).cast<double>();
    big.topRightCorner<10, 10>().setIdentity();
    const Eigen::Matrix<double, 20, 20> E = big.exp();
    EXPECT_LT(max_abs(E.topRightCorner<10, 10>() - dr_exp_reference(al).cast<double>()), 1e-13);
  }
}

// exp is the matrix exponential of hat; log inverts it (angles below pi).  Eigen's Pade
// exponential is accurate to a few ulps of the entries (at most about 4 here): 1e-13; log(exp a)
// to 1e-12 (log's condition near pi).
TEST(SGal3, ExpIsTheMatrixExponentialAndLogItsInverse) {
  for (const auto& a : samples(1)) {
    EXPECT_LT(max_abs(SGal3d::exp(a).matrix() - SGal3d::hat(a).exp()), 1e-13) << a.transpose();
    EXPECT_LT(max_abs(SGal3d::exp(a).log() - a), 1e-12) << a.transpose();
    EXPECT_EQ(SGal3d::vee(SGal3d::hat(a)), a);
  }
}

// compose, inverse, act, Ad and ad are those of the matrices: products, inverses, the product
// with the homogeneous event (y, s, 1), conjugation, commutators (entries of order one: 1e-13).
TEST(SGal3, OperationsAreThoseOfTheMatrices) {
  std::mt19937 rng(2);
  const auto a = samples(3), b = samples(4);
  for (std::size_t n = 0; n < a.size(); ++n) {
    const SGal3d x = SGal3d::exp(a[n]), y = SGal3d::Random(rng);
    const Mat5 X = x.matrix(), Y = y.matrix();
    EXPECT_LT(max_abs((x * y).matrix() - X * Y), 1e-13);
    EXPECT_LT(max_abs(x.inverse().matrix() - X.inverse()), 1e-13);
    const Eigen::Vector4d e = b[n].head<4>();
    Eigen::Matrix<double, 5, 1> eh;
    eh << e, 1.0;
    EXPECT_LT(max_abs(x.act(e) - (X * eh).head<4>()), 1e-13);
    EXPECT_LT(max_abs(SGal3d::hat(x.Ad() * b[n]) - X * SGal3d::hat(b[n]) * X.inverse()), 1e-13);
    const Mat5 A = SGal3d::hat(a[n]), B = SGal3d::hat(b[n]);
    EXPECT_LT(max_abs(SGal3d::hat(SGal3d::ad(a[n]) * b[n]) - (A * B - B * A)), 1e-13);
  }
}

// dr_exp against central differences of log(exp(a)^-1 exp(a + h e_j)) / h: truncation h^2 and
// rounding eps / h, about 1e-10 with h = 1e-6 (1e-8 stated); dr_expinv is its inverse to
// rounding (1e-13), and log's Jacobian is dr_expinv (1e-12).
TEST(SGal3, DerivativesOfExpAgainstCentralDifferences) {
  constexpr double h = 1e-6;
  for (const auto& a : samples(5)) {
    const Jacobian J = SGal3d::dr_exp(a);
    const SGal3d x_inv = SGal3d::exp(a).inverse();
    Jacobian numeric;
    for (int j = 0; j < 10; ++j) {
      const Tangent e = h * Tangent::Unit(j);
      numeric.col(j) =
          ((x_inv * SGal3d::exp(a + e)).log() - (x_inv * SGal3d::exp(a - e)).log()) / (2 * h);
    }
    EXPECT_LT(max_abs(J - numeric), 1e-8) << a.transpose();
    EXPECT_LT(max_abs(SGal3d::dr_expinv(a) * J - Jacobian::Identity()), 1e-13);
    Jacobian J_exp, J_log;
    SGal3d::exp(a, &J_exp).log(&J_log);
    EXPECT_EQ(J_exp, J);
    EXPECT_LT(max_abs(J_log * J - Jacobian::Identity()), 1e-12) << a.transpose();
  }
}

// The precision goal of issue 21: worst relative error (Frobenius) against the long-double
// series over angles 1e-10 .. pi and both sides of every threshold: dr_exp and exp 1e-14;
// dr_expinv 1e-14 (its condition is that of dr_exp, below 2 here); log(exp a) 1e-14 relative to
// |a| (below pi only).  The worst values are printed for docs/groups/sgal3.md.
TEST(SGal3, PrecisionAgainstLongDouble) {
  std::mt19937 rng(12);
  double w_exp = 0, w_log = 0, w_dr = 0, w_dri = 0;
  for (const double angle : goal_angles()) {
    for (int n = 0; n < 8; ++n) {
      const Tangent a = tangent_at(rng, angle);
      const Vec10l al = a.cast<long double>();
      const Mat10l dr_ref = dr_exp_reference(al);
      const double e_exp = rel(SGal3d::exp(a).matrix(), exp_reference(al));
      const double e_dr = rel(SGal3d::dr_exp(a), dr_ref);
      const double e_dri = rel(SGal3d::dr_expinv(a), inverse_l(dr_ref));
      EXPECT_LT(e_exp, 1e-14) << angle;
      EXPECT_LT(e_dr, 1e-14) << angle;
      EXPECT_LT(e_dri, 1e-14) << angle;
      w_exp = std::max(w_exp, e_exp), w_dr = std::max(w_dr, e_dr), w_dri = std::max(w_dri, e_dri);
      if (angle < 3.1416) {
        const double e_log = rel(SGal3d::exp(a).log(), a);
        EXPECT_LT(e_log, 1e-14) << angle;
        w_log = std::max(w_log, e_log);
      }
    }
  }
  std::printf(
      "SGal3d worst relative error: exp %.2g, log(exp a) %.2g, dr_exp %.2g, dr_expinv %.2g\n",
      w_exp, w_log, w_dr, w_dri);
}

// Float against the same references, at the float-rounded tangent: 1e-6 (eps 6e-8 and a few
// roundings).  log(exp a) from angles 1e-3, where a float quaternion resolves the angle; 1e-5
// there (log's condition in float near pi).
TEST(SGal3, Float) {
  std::mt19937 rng(13);
  double w_exp = 0, w_log = 0, w_dr = 0, w_dri = 0;
  for (const double angle : goal_angles()) {
    for (int n = 0; n < 8; ++n) {
      const Eigen::Matrix<float, 10, 1> af = tangent_at(rng, angle).cast<float>();
      const Vec10l al = af.cast<long double>();
      const Mat10l dr_ref = dr_exp_reference(al);
      const double e_exp = rel(SGal3f::exp(af).matrix(), exp_reference(al));
      const double e_dr = rel(SGal3f::dr_exp(af), dr_ref);
      const double e_dri = rel(SGal3f::dr_expinv(af), inverse_l(dr_ref));
      EXPECT_LT(e_exp, 1e-6) << angle;
      EXPECT_LT(e_dr, 1e-6) << angle;
      EXPECT_LT(e_dri, 1e-6) << angle;
      w_exp = std::max(w_exp, e_exp), w_dr = std::max(w_dr, e_dr), w_dri = std::max(w_dri, e_dri);
      if (angle >= 1e-3 && angle < 3.1416) {
        const double e_log = rel(SGal3f::exp(af).log(), af);
        EXPECT_LT(e_log, 1e-5) << angle;
        w_log = std::max(w_log, e_log);
      }
    }
  }
  std::printf(
      "SGal3f worst relative error: exp %.2g, log(exp a) %.2g, dr_exp %.2g, dr_expinv %.2g\n",
      w_exp, w_log, w_dr, w_dri);
}

// The new coefficient d/dt cosc4 on both sides of its threshold against its series in long
// double (1e-15 relative: the closed form's 2160 eps / t^2 is 1e-15 at t = 16).
TEST(SGal3, CoefficientAtItsThreshold) {
  for (const double t : {16.0 * (1 - 1e-9), 16.0 * (1 + 1e-9), 1e-20, 1.0, 9.8, 30.0}) {
    long double ref = 0, tk = 1, f = 720;  // sum (-1)^(j+1) (j+1) t^j / (2j+6)!
    for (int j = 0; j < 60; ++j) {
      ref += (j % 2 == 0 ? -1 : 1) * (j + 1) * tk / f;
      tk *= t;
      f *= (2 * j + 7) * (2 * j + 8);
    }
    const auto k = liekit::detail::RotationCoeffs<double>::from_theta2(t);
    EXPECT_LT(std::fabs((liekit::detail::cosc4_derivative(k) - ref) / ref), 1e-15) << t;
  }
}

// The Ceres Jacobians of the coefficients: plus_jacobian against central differences of
// coeffs(x exp(h e_j)) (1e-8 as above), minus_jacobian against those of (x + h e_j) (-) x, and
// their product I (1e-13).  act's Jacobians against central differences too.
TEST(SGal3, AmbientAndActJacobians) {
  constexpr double h = 1e-6;
  std::mt19937 rng(6);
  for (int n = 0; n < 10; ++n) {
    const SGal3d x = SGal3d::Random(rng);
    const auto P = x.ambient_plus_jacobian();
    const auto M = x.ambient_minus_jacobian();
    Eigen::Matrix<double, 11, 10> numeric;
    for (int j = 0; j < 10; ++j) {
      const Tangent e = h * Tangent::Unit(j);
      numeric.col(j) = ((x * SGal3d::exp(e)).coeffs() - (x * SGal3d::exp(-e)).coeffs()) / (2 * h);
    }
    EXPECT_LT(max_abs(P - numeric), 1e-8);
    Eigen::Matrix<double, 10, 11> numeric_minus;
    for (int j = 0; j < 11; ++j) {
      const SGal3d up = SGal3d::from_coeffs_unchecked(x.coeffs() + h * SGal3d::Coeffs::Unit(j));
      const SGal3d down = SGal3d::from_coeffs_unchecked(x.coeffs() - h * SGal3d::Coeffs::Unit(j));
      numeric_minus.col(j) = (up.rminus(x) - down.rminus(x)) / (2 * h);
    }
    EXPECT_LT(max_abs(M - numeric_minus), 1e-8);
    EXPECT_LT(max_abs(M * P - Jacobian::Identity()), 1e-13);

    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::Vector4d ev(u(rng), u(rng), u(rng), u(rng));
    SGal3d::PointJacobian J_x;
    SGal3d::PointMatrix J_e;
    x.act(ev, &J_x, &J_e);
    Eigen::Matrix<double, 4, 10> nx;
    for (int j = 0; j < 10; ++j) {
      const Tangent e = h * Tangent::Unit(j);
      nx.col(j) = ((x + e).act(ev) - (x + Tangent(-e)).act(ev)) / (2 * h);
    }
    Eigen::Matrix4d ne;
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector4d d = h * Eigen::Vector4d::Unit(j);
      ne.col(j) = (x.act(ev + d) - x.act(ev - d)) / (2 * h);
    }
    EXPECT_LT(max_abs(J_x - nx), 1e-8);
    EXPECT_LT(max_abs(J_e - ne), 1e-8);
  }
}

// Over ceres::Jet the kernel instantiates and differentiates through both sides of every branch:
// the Jet derivative of log(exp(a)^-1 exp(a + d)) at d = 0 is dr_exp(a) (1e-12 relative: the
// same coefficients, differentiated instead of written out), also at a = 0 exactly (no sqrt of
// zero: finite derivatives).
TEST(SGal3, JetDerivativeIsDrExp) {
  using Jet = ceres::Jet<double, 10>;
  using SGal3j = liekit::SGal3<Jet>;
  auto cases = samples(19);
  cases.push_back(Tangent::Zero());
  for (const auto& a : cases) {
    SGal3j::Tangent aj;
    for (int j = 0; j < 10; ++j) aj(j) = Jet(a(j), j);
    const SGal3j x_inv = SGal3d::exp(a).inverse().cast<Jet>();
    const SGal3j::Tangent d = (x_inv * SGal3j::exp(aj)).log();
    Jacobian J;
    for (int i = 0; i < 10; ++i) J.row(i) = d(i).v.transpose();
    EXPECT_LT(rel(J, SGal3d::dr_exp(a)), 1e-12) << a.transpose();
  }
  // Jet instantiation of the rest of the kernel
  const SGal3j y = SGal3d::Random().cast<Jet>();
  EXPECT_TRUE(std::isfinite(SGal3j::dr_expinv(y.log())(0, 0).a));
  EXPECT_TRUE(std::isfinite(y.Ad()(0, 0).a));
  EXPECT_TRUE(std::isfinite(y.act(SGal3j::Point::Zero())(0).a));
  EXPECT_TRUE(std::isfinite(y.ambient_minus_jacobian()(0, 0).a));
}

TEST(SGal3, NamesAccessorsAndFactories) {
  EXPECT_EQ(SGal3d::Kernel::name, "SGal3");
  EXPECT_EQ(liekit::group_name<SGal3f>(), "SGal3f");
  std::mt19937 rng(9);
  const SE23d xp = SE23d::Random(rng);
  const SGal3d x = SGal3d::from_extended_pose(xp, 0.25);
  EXPECT_TRUE(x.extended_pose().isApprox(xp, 1e-15));
  EXPECT_TRUE(x.pose().isApprox(xp.pose(), 1e-15));
  EXPECT_EQ(x.time(), 0.25);
  EXPECT_EQ(Eigen::Vector3d(x.velocity()), Eigen::Vector3d(xp.velocity()));
  EXPECT_EQ(Eigen::Vector3d(x.position()), Eigen::Vector3d(xp.position()));
  const Mat5 X = x.matrix();
  EXPECT_EQ(X(3, 4), 0.25);
  EXPECT_TRUE(SGal3d::from_matrix(X).isApprox(x, 1e-14));
  EXPECT_TRUE(SGal3d::from_parts(x.so3(), Eigen::Vector3d(x.position()),
                                 Eigen::Vector3d(x.velocity()), x.time())
                  .isApprox(x, 1e-14));
  Mat5 M = X;
  M.topLeftCorner<3, 3>() *= 1.001;  // not a rotation: the checked factory refuses, project fixes
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { SGal3d::from_matrix(M); }, {"SO3::from_matrix"}));
  EXPECT_TRUE(SGal3d::project(M).isApprox(x, 1e-12));
  M = X;
  M(3, 3) = 0.5;  // the last rows must be [0 1 t; 0 0 1]
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SGal3d::from_matrix(M); },
                                                  {"SGal3::from_matrix", "[0 1 t; 0 0 1]"}));
  M = X;
  M(4, 0) = 1e-3;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SGal3d::from_matrix(M); },
                                                  {"SGal3::from_matrix", "last rows"}));
  M = X;
  M(0, 4) = NAN;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SGal3d::from_matrix(M); },
                                                  {"SGal3::from_matrix", "not finite"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SGal3d::from_extended_pose(xp, INFINITY); },
                                                  {"SGal3::from_extended_pose", "not finite"}));
}

// q and -q: canonicalize picks qw >= 0, isApprox accepts both, log takes the shortest rotation.
TEST(SGal3, QuaternionSign) {
  std::mt19937 rng(14);
  const SGal3d x = SGal3d::Random(rng);
  SGal3d y = SGal3d::from_coeffs_unchecked(x.coeffs());
  y.coeffs().tail<4>() *= -1.0;
  EXPECT_TRUE(y.isApprox(x, 1e-15));
  EXPECT_LT(max_abs(y.log() - x.log()), 1e-14);
  y.canonicalize();
  EXPECT_GE(y.coeffs()(10), 0.0);
  EXPECT_TRUE(y.isApprox(x, 1e-15));
}

// A Map over raw memory (a Ceres parameter block) composes as the owned element, and its
// accessors write the documented coefficients (p, v, t, q).
TEST(SGal3, MapOverRawMemory) {
  std::mt19937 rng(10);
  const SGal3d x = SGal3d::Random(rng), y = SGal3d::Random(rng);
  std::array<double, 11> raw{};
  Eigen::Map<SGal3d> m(raw.data());
  m.coeffs() = x.coeffs();
  EXPECT_EQ((m * y).coeffs(), (x * y).coeffs());
  m.velocity() = Eigen::Vector3d(1, 2, 3);
  m.time() = 7.0;
  EXPECT_EQ(raw[3], 1.0);
  EXPECT_EQ(raw[6], 7.0);
  const Eigen::Map<const SGal3d> c(raw.data());
  EXPECT_EQ(c.time(), 7.0);
  EXPECT_EQ(c.log(), m.log());
}

}  // namespace test_sgal3

// RxSO3 (rxso3.hpp) and Sim3 (sim3.hpp) against references that do not use their formulas:
// the matrix exponential of hat (Eigen's MatrixFunctions, in double and in long double), the
// products, inverses, conjugations and commutators of the matrices, central differences, and
// the long-double matrix exponential of [[-ad a, I], [0, 0]], whose top-right block is
// sum_k (-ad a)^k / (k+1)! = dr_exp(a) (reference notes (5.31)).  (The groups' run through the
// test kit's typed suites comes with their entries in test_kit.hpp's list.)
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "liekit/liekit.hpp"
#include "liekit/rxso3.hpp"
#include "liekit/sim3.hpp"
#include "test_throws.hpp"

namespace test_sim3 {

using liekit::RxSO3d;
using liekit::RxSO3f;
using liekit::SE3d;
using liekit::Sim3d;
using liekit::Sim3f;
using liekit::SO3d;
using liekit_test::ThrowsNaming;

template <class Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) {
  return static_cast<double>(m.cwiseAbs().maxCoeff());
}
// max |x - y| / max |y|: the error relative to the size of the reference.
template <class A, class B>
double rel(const Eigen::MatrixBase<A>& x, const Eigen::MatrixBase<B>& y) {
  using T = typename B::Scalar;
  return static_cast<double>((x.template cast<T>() - y).cwiseAbs().maxCoeff() /
                             y.cwiseAbs().maxCoeff());
}

// The rotation angles (1e-9: the Taylor branches; 3: near pi) and log scales of the samples:
// sigma across [-10, 10], equal and opposite to theta, below 1e-12, and on both sides of the
// thresholds of detail/similarity.hpp (r^2 = sigma^2 + theta^2 and sigma^2).
struct AngleScale {
  double theta, sigma;
};
std::vector<AngleScale> angle_scales() {
  std::vector<AngleScale> out;
  for (const double theta : {1e-9, 1e-5, 1e-3, 0.1, 0.5, 1.0, 2.0, 3.0}) {
    for (const double sigma : {0.0, 1e-13, -3e-13, 1e-8, -1e-4, 0.3, -0.7, 1.0, 2.5, -4.0, 10.0,
                               -10.0, theta, -theta, theta * (1 + 1e-7)}) {
      out.push_back({theta, sigma});
    }
  }
  // both sides of r^2 = kSimilarityLimit (at four splits between the angle and the scale) and
  // of sigma^2 = kPhi1Limit, 1e-9 relative away
  const double r2 = liekit::detail::kSimilarityLimit<double>;
  const double s2 = liekit::detail::kPhi1Limit<double>;
  for (const double side : {1 - 1e-9, 1 + 1e-9}) {
    for (const double f : {0.0, 0.3, 0.7, 1.0}) {
      out.push_back({std::sqrt(side * r2 * f), std::sqrt(side * r2 * (1 - f))});
      out.push_back({std::sqrt(side * r2 * f), -std::sqrt(side * r2 * (1 - f))});
    }
    out.push_back({2.0, std::sqrt(side * s2)});
    out.push_back({0.01, -std::sqrt(side * s2)});
  }
  return out;
}
// Sim3 tangents [v, w, sigma]: for each (theta, sigma), two random directions, v in the unit cube.
std::vector<Sim3d::Tangent> sim3_samples(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Sim3d::Tangent> out;
  for (const auto [theta, sigma] : angle_scales()) {
    for (int n = 0; n < 2; ++n) {
      Sim3d::Tangent a;
      for (int j = 0; j < 7; ++j) a(j) = u(rng);
      if (theta == 0.0) {
        a.segment<3>(3).setZero();
      } else {
        a.segment<3>(3) *= theta / a.segment<3>(3).norm();
      }
      a(6) = sigma;
      out.push_back(a);
    }
  }
  return out;
}
std::vector<RxSO3d::Tangent> rxso3_samples(std::uint32_t seed) {
  std::vector<RxSO3d::Tangent> out;
  for (const auto& a : sim3_samples(seed)) out.push_back(a.tail<4>());
  return out;
}

using Mat4l = Eigen::Matrix<long double, 4, 4>;
using Mat7l = Eigen::Matrix<long double, 7, 7>;
using Mat14l = Eigen::Matrix<long double, 14, 14>;

// dr_exp(a) = phi_1(-ad a), the top-right block of exp([[-ad a, I], [0, 0]]), in long double.
Mat7l dr_exp_reference(const Sim3d::Tangent& a) {
  Mat14l M = Mat14l::Zero();
  M.topLeftCorner<7, 7>() = -Sim3d::ad(a).cast<long double>();
  M.topRightCorner<7, 7>().setIdentity();
  return Mat14l(M.exp()).topRightCorner<7, 7>();
}

// ---- the two-variable coefficients (detail/similarity.hpp) --------------------------------

// At the threshold r^2 = sigma^2 + theta^2 = kSimilarityLimit both branches (the Taylor
// polynomial and the closed forms) agree with the coefficients in long double, over every split
// of r^2 between sigma^2 and theta^2 and both signs of sigma: the closed forms to the error
// the header states for each (1e-14 for B, C, B_s, C_s, B_t; 3e-14 for C_t, whose error
// enters dr_exp multiplied by theta^2), the polynomial to 3e-15; so the two agree at the switch
// (no jump a Newton step would see).  The reference is the closed forms in long double: this
// measures rounding and truncation; the formulas themselves are checked against the matrix
// exponentials below.  Prints the worst errors (docs/groups/sim3.md's table).
TEST(SimilarityCoeffs, BothBranchesAtTheThreshold) {
  using liekit::detail::RotationCoeffs;
  using liekit::detail::SimilarityCoeffs;
  using L = long double;
  const double r2 = liekit::detail::kSimilarityLimit<double>;
  std::mt19937 rng(30);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::array<double, 6> worst_closed{}, worst_taylor{};
  for (int n = 0; n < 4000; ++n) {
    const double f = u(rng), sigma = (n % 2 ? 1 : -1) * std::sqrt(r2 * f), t = r2 * (1 - f);
    SimilarityCoeffs<L> ref =
        SimilarityCoeffs<L>::start(L(sigma), RotationCoeffs<L>::from_theta2(L(t)), true);
    ref.closed(RotationCoeffs<L>::from_theta2(L(t)), true);  // to ~1e-17 at r^2 = 2
    const auto k = RotationCoeffs<double>::from_theta2(t);
    auto closed = SimilarityCoeffs<double>::start(sigma, k, true), taylor = closed;
    closed.closed(k, true);
    taylor.taylor(true);
    const std::array<L, 6> want{ref.B, ref.C, ref.B_s, ref.C_s, ref.B_t, ref.C_t};
    const std::array<double, 6> c{closed.B,   closed.C,   closed.B_s,
                                  closed.C_s, closed.B_t, closed.C_t};
    const std::array<double, 6> p{taylor.B,   taylor.C,   taylor.B_s,
                                  taylor.C_s, taylor.B_t, taylor.C_t};
    for (std::size_t i = 0; i < 6; ++i) {
      worst_closed[i] =
          std::max(worst_closed[i], static_cast<double>(std::fabs((c[i] - want[i]) / want[i])));
      worst_taylor[i] =
          std::max(worst_taylor[i], static_cast<double>(std::fabs((p[i] - want[i]) / want[i])));
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_LT(worst_closed[i], i == 5 ? 3e-14 : 1e-14) << "coefficient " << i;
    EXPECT_LT(worst_taylor[i], 3e-15) << "coefficient " << i;
  }
  std::printf("at r^2 = %g, worst relative error of B, C, B_s, C_s, B_t, C_t:\n  closed:", r2);
  for (const double e : worst_closed) std::printf(" %.2g", e);
  std::printf("\n  Taylor:");
  for (const double e : worst_taylor) std::printf(" %.2g", e);
  std::printf("\n");
}

// ---- RxSO3 --------------------------------------------------------------------------------

// exp is the matrix exponential of hat (s R: entries up to e^10, relative 1e-14 to the largest,
// Eigen's Pade exponential in long double being exact to 1e-18); log inverts it.
TEST(RxSO3, ExpIsTheMatrixExponentialAndLogItsInverse) {
  for (const auto& a : rxso3_samples(1)) {
    const Eigen::Matrix<long double, 3, 3> E = RxSO3d::hat(a).cast<long double>().exp();
    EXPECT_LT(rel(RxSO3d::exp(a).matrix(), E), 1e-14) << a.transpose();
    EXPECT_LT(max_abs(RxSO3d::exp(a).log() - a), 1e-14 * a.norm()) << a.transpose();
    EXPECT_EQ(RxSO3d::vee(RxSO3d::hat(a)), a);
  }
}

// compose, inverse, act, Ad, ad against the matrices (entries up to e^2 for random elements and
// e^10 for the samples: relative 1e-13).
TEST(RxSO3, OperationsAreThoseOfTheMatrices) {
  std::mt19937 rng(2);
  const auto a = rxso3_samples(3), b = rxso3_samples(4);
  for (std::size_t n = 0; n < a.size(); ++n) {
    const RxSO3d x = RxSO3d::exp(a[n]), y = RxSO3d::Random(rng);
    const Eigen::Matrix3d X = x.matrix(), Y = y.matrix();
    EXPECT_LT(rel((x * y).matrix(), Eigen::Matrix3d(X * Y)), 1e-13);
    EXPECT_LT(rel(x.inverse().matrix(), Eigen::Matrix3d(X.inverse())), 1e-13);
    const Eigen::Vector3d p = y.rotation_matrix().col(0);  // a random unit vector
    EXPECT_LT(rel(x.act(p), Eigen::Vector3d(X * p)), 1e-13);
    const Eigen::Matrix3d B = RxSO3d::hat(b[n]), A = RxSO3d::hat(a[n]);
    EXPECT_LT(rel(RxSO3d::hat(x.Ad() * b[n]), Eigen::Matrix3d(X * B * X.inverse())), 1e-13);
    EXPECT_LT(max_abs(RxSO3d::hat(RxSO3d::ad(a[n]) * b[n]) - (A * B - B * A)), 1e-13);
  }
}

// dr_exp against central differences (truncation h^2, rounding eps / h: 1e-8 at h = 1e-6), and
// dr_expinv its inverse; the ambient Jacobians against central differences of the coefficients.
TEST(RxSO3, Derivatives) {
  constexpr double h = 1e-6;
  for (const auto& a : rxso3_samples(5)) {
    const RxSO3d x_inv = RxSO3d::exp(a).inverse();
    RxSO3d::Jacobian numeric;
    for (int j = 0; j < 4; ++j) {
      const RxSO3d::Tangent e = h * RxSO3d::Tangent::Unit(j);
      numeric.col(j) =
          ((x_inv * RxSO3d::exp(a + e)).log() - (x_inv * RxSO3d::exp(a - e)).log()) / (2 * h);
    }
    EXPECT_LT(max_abs(RxSO3d::dr_exp(a) - numeric), 1e-8) << a.transpose();
    EXPECT_LT(max_abs(RxSO3d::dr_expinv(a) * RxSO3d::dr_exp(a) - RxSO3d::Jacobian::Identity()),
              1e-13);
  }
  std::mt19937 rng(6);
  for (int n = 0; n < 10; ++n) {
    const RxSO3d x = RxSO3d::Random(rng);
    // act's Jacobians against central differences (entries of order e: 1e-8 at h = 1e-6)
    const Eigen::Vector3d p = RxSO3d::Random(rng).rotation_matrix().col(1);
    Eigen::Matrix<double, 3, 4> J_x, act_numeric;
    Eigen::Matrix3d J_p;
    x.act(p, &J_x, &J_p);
    for (int j = 0; j < 4; ++j) {
      const RxSO3d::Tangent e = h * RxSO3d::Tangent::Unit(j);
      act_numeric.col(j) = ((x + e).act(p) - (x + RxSO3d::Tangent(-e)).act(p)) / (2 * h);
    }
    EXPECT_LT(max_abs(J_x - act_numeric), 1e-8);
    EXPECT_LT(max_abs(J_p - x.matrix()), 1e-15);
    const auto P = x.ambient_plus_jacobian();
    Eigen::Matrix<double, 5, 4> numeric;
    for (int j = 0; j < 4; ++j) {
      const RxSO3d::Tangent e = h * RxSO3d::Tangent::Unit(j);
      numeric.col(j) = ((x * RxSO3d::exp(e)).coeffs() - (x * RxSO3d::exp(-e)).coeffs()) / (2 * h);
    }
    EXPECT_LT(max_abs(P - numeric), 1e-8);
    EXPECT_LT(max_abs(x.ambient_minus_jacobian() * P - RxSO3d::Jacobian::Identity()), 1e-13);
    // minus_jacobian is the derivative of y (-) x in coeffs(y) at y = x (y off the group)
    Eigen::Matrix<double, 4, 5> numeric_minus;
    for (int j = 0; j < 5; ++j) {
      const Eigen::Matrix<double, 5, 1> e = h * Eigen::Matrix<double, 5, 1>::Unit(j);
      numeric_minus.col(j) = (RxSO3d::from_coeffs_unchecked(x.coeffs() + e) - x -
                              (RxSO3d::from_coeffs_unchecked(x.coeffs() - e) - x)) /
                             (2 * h);
    }
    EXPECT_LT(max_abs(x.ambient_minus_jacobian() - numeric_minus), 1e-8);
  }
}

TEST(RxSO3, FactoriesAndAccessors) {
  std::mt19937 rng(7);
  const SO3d R = SO3d::Random(rng);
  const RxSO3d x = RxSO3d::from_rotation_scale(R, 2.5);
  EXPECT_NEAR(x.scale(), 2.5, 1e-15);
  EXPECT_TRUE(x.rotation().isApprox(R, 1e-15));
  EXPECT_TRUE(RxSO3d::from_matrix(x.matrix()).isApprox(x, 1e-14));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { RxSO3d::from_rotation_scale(R, -1.0); },
                                                  {"RxSO3::from_rotation_scale", "positive"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { RxSO3d::from_rotation_scale(R, 0.0); },
                                                  {"RxSO3::from_rotation_scale", "positive"}));
  Eigen::Matrix3d M = x.matrix();
  M(0, 0) *= 1.001;  // not a scaled rotation
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { RxSO3d::from_matrix(M); }, {"SO3::from_matrix"}));
  EXPECT_TRUE(RxSO3d::project(M).isApprox(x, 1e-3));
  // the projecting twin never throws: a reflection and zero still give an element
  EXPECT_NO_THROW(RxSO3d::project(-x.matrix()));
  EXPECT_TRUE(std::isfinite(RxSO3d::project(Eigen::Matrix3d::Zero()).log_scale()));
  // on s R itself the projection is exact to rounding
  EXPECT_TRUE(RxSO3d::project(x.matrix()).isApprox(x, 1e-14));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { RxSO3d::from_matrix(-x.matrix()); },
                                                  {"RxSO3::from_matrix", "determinant"}));
  // q and -q are the same element
  RxSO3d y = x;
  y.coeffs().head<4>() *= -1.0;
  EXPECT_TRUE(y.isApprox(x, 1e-15));
  EXPECT_LT(max_abs(y.log() - x.log()), 1e-15);
  EXPECT_GE(y.canonicalize().coeffs()(3), 0.0);
}

// ---- Sim3 ---------------------------------------------------------------------------------

// exp against the long-double matrix exponential of hat, relative to the largest entry: goal
// 1e-14 (the precision goal; the rounding of V v and of s R is a few eps).
TEST(Sim3, ExpIsTheMatrixExponential) {
  double worst = 0;
  for (const auto& a : sim3_samples(11)) {
    const Mat4l E = Sim3d::hat(a).cast<long double>().exp();
    const double err = rel(Sim3d::exp(a).matrix(), E);
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-14) << a.transpose();
    // the translation alone, relative to its own size
    EXPECT_LT(rel(Sim3d::exp(a).translation(),
                  Eigen::Matrix<long double, 3, 1>(E.topRightCorner<3, 1>())),
              1e-14)
        << a.transpose();
    // and Eigen's double Pade exponential agrees to its own accuracy (1e-12 for norms up to 13)
    EXPECT_LT(rel(Sim3d::exp(a).matrix(), Eigen::Matrix4d(Sim3d::hat(a).exp())), 1e-12);
    EXPECT_EQ(Sim3d::vee(Sim3d::hat(a)), a);
  }
  std::printf("Sim3 exp: worst relative error against long double %.3g\n", worst);
}

// log(exp(a)) = a to 1e-12 relative (the goal; sigma is stored, so exact), angles 1e-9 .. 3.
TEST(Sim3, LogInvertsExp) {
  double worst = 0;
  for (const auto& a : sim3_samples(12)) {
    const double err = max_abs(Sim3d::exp(a).log() - a) / a.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-12) << a.transpose();
    EXPECT_EQ(Sim3d::exp(a).log()(6), a(6));
  }
  std::printf("Sim3 log(exp(a)): worst relative error %.3g\n", worst);
}

// compose, inverse, act, Ad and ad are those of the matrices (relative 1e-13 to the largest entry).
TEST(Sim3, OperationsAreThoseOfTheMatrices) {
  std::mt19937 rng(13);
  const auto a = sim3_samples(14), b = sim3_samples(15);
  for (std::size_t n = 0; n < a.size(); ++n) {
    const Sim3d x = Sim3d::exp(a[n]), y = Sim3d::Random(rng);
    const Eigen::Matrix4d X = x.matrix(), Y = y.matrix();
    EXPECT_LT(rel((x * y).matrix(), Eigen::Matrix4d(X * Y)), 1e-13);
    EXPECT_LT(rel(x.inverse().matrix(), Eigen::Matrix4d(X.inverse())), 1e-13);
    EXPECT_LT(rel(x.between(y).matrix(), Eigen::Matrix4d(X.inverse() * Y)), 1e-13);
    const Eigen::Vector3d p = b[n].head<3>();
    EXPECT_LT(rel(x.act(p), Eigen::Vector3d((X * p.homogeneous()).head<3>())), 1e-13);
    const Eigen::Matrix4d B = Sim3d::hat(b[n]), A = Sim3d::hat(a[n]);
    EXPECT_LT(rel(Sim3d::hat(x.Ad() * b[n]), Eigen::Matrix4d(X * B * X.inverse())), 1e-13);
    EXPECT_LT(rel(Sim3d::hat(Sim3d::ad(a[n]) * b[n]), Eigen::Matrix4d(A * B - B * A)), 1e-13);
    // act's Jacobians against central differences: the rounding eps |x . p| / h (|x . p| <= 1 +
    // e^10) dominates, 1e-8 (1 + max |J|) at h = 1e-6
    Eigen::Matrix<double, 3, 7> J_x;
    Eigen::Matrix3d J_p;
    x.act(p, &J_x, &J_p);
    Eigen::Matrix<double, 3, 7> numeric;
    for (int j = 0; j < 7; ++j) {
      const Sim3d::Tangent e = 1e-6 * Sim3d::Tangent::Unit(j);
      numeric.col(j) = ((x + e).act(p) - (x + Sim3d::Tangent(-e)).act(p)) / 2e-6;
    }
    EXPECT_LT(max_abs(J_x - numeric), 1e-8 * (1 + max_abs(J_x))) << a[n].transpose();
    EXPECT_LT(rel(J_p, Eigen::Matrix3d(X.topLeftCorner<3, 3>())), 1e-15);
  }
}

// dr_exp against the long-double series phi_1(-ad a): goal 1e-14 relative to the largest entry.
TEST(Sim3, DrExpAgainstLongDouble) {
  double worst = 0, worst_inv = 0;
  for (const auto& a : sim3_samples(16)) {
    const Mat7l J = dr_exp_reference(a);
    const double err = rel(Sim3d::dr_exp(a), J);
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-14) << a.transpose();
    // block by block, each of [Jv Jw Js] relative to its own size (the same goal)
    const Sim3d::Jacobian Jd = Sim3d::dr_exp(a);
    for (const auto& [col, n] : {std::pair{0, 3}, {3, 3}, {6, 1}}) {
      EXPECT_LT(rel(Jd.block(0, col, 3, n), J.block(0, col, 3, n)), 1e-14) << a.transpose();
    }
    // the kernel instantiates over long double; numerics.hpp's rotation polynomials are sized
    // for double (truncation ~1e-17 near pi), so it agrees to 1e-15, not to long double's eps
    const Eigen::Matrix<long double, 7, 1> al = a.cast<long double>();
    EXPECT_LT(rel(liekit::Sim3<long double>::dr_exp(al), J), 1e-15) << a.transpose();
    const Mat7l Jinv = J.inverse();
    const double err_inv = rel(Sim3d::dr_expinv(a), Jinv);
    worst_inv = std::max(worst_inv, err_inv);
    EXPECT_LT(err_inv, 1e-13) << a.transpose();  // one inversion more: J's condition (<= e^20)
  }
  std::printf("Sim3 dr_exp: worst relative error against long double %.3g (dr_expinv %.3g)\n",
              worst, worst_inv);
}

// dr_exp against central differences of log(exp(a)^-1 exp(a + h e_j)) / h: truncation h^2 and
// rounding eps / h times the entries' size (up to e^10): 1e-7 relative at h = 1e-6.  dr_expinv
// is its inverse and exp's and log's out-parameters are dr_exp and dr_expinv.
TEST(Sim3, DrExpAgainstCentralDifferences) {
  constexpr double h = 1e-6;
  for (const auto& a : sim3_samples(17)) {
    const Sim3d::Jacobian J = Sim3d::dr_exp(a);
    const Sim3d x_inv = Sim3d::exp(a).inverse();
    Sim3d::Jacobian numeric;
    for (int j = 0; j < 7; ++j) {
      const Sim3d::Tangent e = h * Sim3d::Tangent::Unit(j);
      numeric.col(j) =
          ((x_inv * Sim3d::exp(a + e)).log() - (x_inv * Sim3d::exp(a - e)).log()) / (2 * h);
    }
    EXPECT_LT(rel(J, numeric), 1e-7) << a.transpose();
    Sim3d::Jacobian J_exp, J_log;
    Sim3d::exp(a, &J_exp).log(&J_log);
    EXPECT_EQ(J_exp, J);
    EXPECT_LT(rel(J_log, Sim3d::Jacobian(Sim3d::dr_expinv(a))), 1e-13);
  }
}

// The Ceres Jacobians of the coefficients against central differences (1e-8 at h = 1e-6,
// entries of order one), minus_jacobian a left inverse of plus_jacobian to rounding.
TEST(Sim3, AmbientJacobians) {
  constexpr double h = 1e-6;
  std::mt19937 rng(18);
  for (int n = 0; n < 20; ++n) {
    const Sim3d x = Sim3d::Random(rng);
    const auto P = x.ambient_plus_jacobian();
    Eigen::Matrix<double, 8, 7> numeric;
    for (int j = 0; j < 7; ++j) {
      const Sim3d::Tangent e = h * Sim3d::Tangent::Unit(j);
      numeric.col(j) = ((x * Sim3d::exp(e)).coeffs() - (x * Sim3d::exp(-e)).coeffs()) / (2 * h);
    }
    EXPECT_LT(max_abs(P - numeric), 1e-8);
    EXPECT_LT(max_abs(x.ambient_minus_jacobian() * P - Sim3d::Jacobian::Identity()), 1e-13);
    Eigen::Matrix<double, 7, 8> numeric_minus;
    for (int j = 0; j < 8; ++j) {
      const Eigen::Matrix<double, 8, 1> e = h * Eigen::Matrix<double, 8, 1>::Unit(j);
      numeric_minus.col(j) = (Sim3d::from_coeffs_unchecked(x.coeffs() + e) - x -
                              (Sim3d::from_coeffs_unchecked(x.coeffs() - e) - x)) /
                             (2 * h);
    }
    EXPECT_LT(max_abs(x.ambient_minus_jacobian() - numeric_minus), 1e-8);
  }
}

// Over ceres::Jet the kernel instantiates and differentiates through both sides of every
// branch: the Jet derivative of log(exp(a)^-1 exp(a + d)) at d = 0 is dr_exp(a) (1e-12
// relative: the same coefficients, differentiated instead of written out).
TEST(Sim3, JetDerivativeIsDrExp) {
  using Jet = ceres::Jet<double, 7>;
  using Sim3j = liekit::Sim3<Jet>;
  for (const auto& a : sim3_samples(19)) {
    Sim3j::Tangent aj;
    for (int j = 0; j < 7; ++j) aj(j) = Jet(a(j), j);
    const Sim3j x_inv = Sim3d::exp(a).inverse().cast<Jet>();
    const Sim3j::Tangent d = (x_inv * Sim3j::exp(aj)).log();
    Sim3d::Jacobian J;
    for (int i = 0; i < 7; ++i) J.row(i) = d(i).v.transpose();
    EXPECT_LT(rel(J, Sim3d::dr_exp(a)), 1e-12) << a.transpose();
    // RxSO3 too
    liekit::RxSO3<Jet>::Tangent r;
    for (int j = 0; j < 4; ++j) r(j) = Jet(a(3 + j), j);
    EXPECT_NEAR(liekit::RxSO3<Jet>::exp(r).log()(3).v(3), 1.0, 1e-15);
  }
}

// Float: exp, log and dr_exp to the goal 1e-6 against the long-double references (float's
// eps 6e-8, a few roundings; angles from 1e-3, where log of a float quaternion resolves them).
TEST(Sim3, Float) {
  double worst = 0;
  for (const auto& a : sim3_samples(20)) {
    if (a.segment<3>(3).norm() < 1e-3) continue;
    const Eigen::Matrix<float, 7, 1> af = a.cast<float>();
    const Eigen::Matrix<long double, 7, 1> al = af.cast<long double>();
    const Mat4l E = Sim3d::hat(al.cast<double>()).cast<long double>().exp();
    const double e_exp = rel(Sim3f::exp(af).matrix(), E);
    const double e_dr = rel(Sim3f::dr_exp(af), dr_exp_reference(al.cast<double>()));
    const double e_log = max_abs(Sim3f::exp(af).log() - af) / af.norm();
    worst = std::max({worst, e_exp, e_dr});
    EXPECT_LT(e_exp, 1e-6) << a.transpose();
    EXPECT_LT(e_dr, 1e-6) << a.transpose();
    EXPECT_LT(e_log, 1e-5) << a.transpose();  // log(exp) in float: the condition of log, 1e-5
    EXPECT_TRUE(RxSO3f::exp(af.tail<4>()).isApprox(Sim3f::exp(af).rxso3(), 1e-6f));
  }
  std::printf("Sim3f exp, dr_exp: worst relative error %.3g\n", worst);
}

TEST(Sim3, FactoriesAndAccessors) {
  std::mt19937 rng(21);
  const SE3d pose = SE3d::Random(rng);
  const Sim3d x = Sim3d::from_pose_scale(pose, 0.25);
  EXPECT_NEAR(x.scale(), 0.25, 1e-16);
  EXPECT_TRUE(x.pose().isApprox(pose, 1e-15));
  EXPECT_EQ(Eigen::Vector3d(x.translation()), Eigen::Vector3d(pose.translation()));
  EXPECT_TRUE(x.rotation().isApprox(pose.so3(), 1e-15));
  EXPECT_NEAR(x.rxso3().scale(), 0.25, 1e-16);
  const Eigen::Vector3d p(0.3, -1.0, 2.0);
  EXPECT_LT(max_abs(x * p - (0.25 * (pose.so3().act(p)) + pose.translation())), 1e-15);
  EXPECT_TRUE(Sim3d::from_matrix(x.matrix()).isApprox(x, 1e-14));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::from_pose_scale(pose, -2.0); },
                                                  {"RxSO3::from_rotation_scale", "positive"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { Sim3d::from_pose_scale(pose, std::nan("")); }, {"positive and finite"}));
  Eigen::Matrix4d M = x.matrix();
  M(3, 0) = 0.5;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::from_matrix(M); },
                                                  {"Sim3::from_matrix", "last row"}));
  M = x.matrix();
  M.topLeftCorner<3, 3>().col(0) *= 1.01;
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { Sim3d::from_matrix(M); }, {"SO3::from_matrix"}));
  EXPECT_TRUE(Sim3d::project(M).isApprox(x, 1e-2));
  M(0, 0) = NAN;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::from_matrix(M); },
                                                  {"Sim3::from_matrix", "not finite"}));
  // q and -q are the same element; canonicalize picks qw >= 0
  Sim3d y = x;
  y.coeffs().segment<4>(3) *= -1.0;
  EXPECT_TRUE(y.isApprox(x, 1e-15));
  EXPECT_LT(max_abs(y.log() - x.log()), 1e-14);
  EXPECT_GE(y.canonicalize().coeffs()(6), 0.0);
  // normalize projects a drifted quaternion back, canonicalize keeps the element
  Sim3d z = x;
  z.coeffs().segment<4>(3) *= 1.01;
  EXPECT_TRUE(z.normalize().isApprox(x, 1e-15));
  EXPECT_EQ(Sim3d::Kernel::name, "Sim3");
  static_assert(Sim3d::Kernel::scale.offset == 6 && RxSO3d::Kernel::scale.offset == 3);
  EXPECT_EQ(liekit::group_name<liekit::Sim3f>(), "Sim3f");
  EXPECT_EQ(liekit::group_name<RxSO3d>(), "RxSO3d");
}

// A Map over raw memory (a Ceres parameter block) composes as the owned element.
TEST(Sim3, MapOverRawMemory) {
  std::mt19937 rng(22);
  const Sim3d x = Sim3d::Random(rng), y = Sim3d::Random(rng);
  std::array<double, 8> raw{};
  Eigen::Map<Sim3d> m(raw.data());
  m.coeffs() = x.coeffs();
  EXPECT_EQ((m * y).coeffs(), (x * y).coeffs());
  m.translation() = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(raw[1], 2.0);
  const Eigen::Map<const Sim3d> c(raw.data());
  EXPECT_EQ(c.log(), Sim3d(c).log());
  std::array<double, 5> r{};
  Eigen::Map<RxSO3d> mr(r.data());
  mr = RxSO3d::exp(RxSO3d::Tangent(0.1, 0.2, 0.3, 0.4));
  EXPECT_EQ(r[4], 0.4);
}

// ---- Umeyama alignment: Sim3::align ---------------------------------------------------------
// The reference: Horn's closed form with unit quaternions (Horn, "Closed-form solution of
// absolute orientation using unit quaternions", JOSA A 4(4), 1987): the rotation is the
// eigenvector of the largest eigenvalue of a symmetric 4 x 4 matrix built from the cross
// covariance, a method independent of the SVD; given the rotation, the least-squares scale is
// sum y'^T R x' / sum |x'|^2 and t = mean(y) - s R mean(x).
liekit::Sim3d horn_alignment(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  const Eigen::Vector3d mx = from.rowwise().mean(), my = to.rowwise().mean();
  const Eigen::Matrix3Xd x = from.colwise() - mx, y = to.colwise() - my;
  const Eigen::Matrix3d M = x * y.transpose();  // M(a, b) = sum x_a y_b
  const double sxx = M(0, 0), sxy = M(0, 1), sxz = M(0, 2), syx = M(1, 0), syy = M(1, 1),
               syz = M(1, 2), szx = M(2, 0), szy = M(2, 1), szz = M(2, 2);
  Eigen::Matrix4d N;
  N << sxx + syy + szz, syz - szy, szx - sxz, sxy - syx,  //
      syz - szy, sxx - syy - szz, sxy + syx, szx + sxz,   //
      szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy,  //
      sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  const Eigen::Vector4d e = eig.eigenvectors().col(3);  // (w, x, y, z), largest eigenvalue
  const Eigen::Quaterniond q(e(0), e(1), e(2), e(3));
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double s = (y.array() * (R * x).array()).sum() / x.squaredNorm();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = s * R;
  T.topRightCorner<3, 1>() = my - s * R * mx;
  return liekit::Sim3d::from_matrix(T);
}

// Random points, their image under a known similarity, and optional noise.
struct PointPairs {
  Eigen::Matrix3Xd from, to;
};
PointPairs point_pairs(const Sim3d& x, int n, double noise, std::mt19937& rng) {
  std::normal_distribution<double> g;
  PointPairs p{Eigen::Matrix3Xd(3, n), Eigen::Matrix3Xd(3, n)};
  for (int i = 0; i < n; ++i) {
    p.from.col(i) = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 2.0;
    p.to.col(i) =
        x.act(Eigen::Vector3d(p.from.col(i))) + noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  return p;
}

// Without noise the similarity itself comes back (to rounding: 1e-12 on entries of order 10);
// with noise the least-squares optimum, which Horn's quaternion method (another algorithm)
// finds too: the two agree to rounding amplified by the conditioning, 1e-9 here (noise 0.1 on a
// spread of 2, 20 points).  Scales from 0.05 to 20.
TEST(Sim3, AlignIsTheLeastSquaresSimilarity) {
  std::mt19937 rng(31);
  for (const double scale : {0.05, 0.7, 1.0, 3.0, 20.0}) {
    const Sim3d truth = Sim3d::from_pose_scale(SE3d::Random(rng), scale);
    const PointPairs exact = point_pairs(truth, 20, 0.0, rng);
    EXPECT_TRUE(Sim3d::align(exact.from, exact.to).isApprox(truth, 1e-12)) << scale;
    const PointPairs noisy = point_pairs(truth, 20, 0.1, rng);
    const Sim3d fit = Sim3d::align(noisy.from, noisy.to);
    const Sim3d horn = horn_alignment(noisy.from, noisy.to);
    EXPECT_LT(max_abs(fit.matrix() - horn.matrix()), 1e-9) << scale;
  }
}

// Mirrored targets: the best orthogonal matrix is a reflection; the answer must still be a
// rotation, the best one, which Horn's method (over unit quaternions, rotations only) gives.
TEST(Sim3, AlignOfMirroredPointsIsARotation) {
  std::mt19937 rng(32);
  const PointPairs p = point_pairs(Sim3d(), 12, 0.0, rng);
  Eigen::Matrix3Xd mirrored = p.from;
  mirrored.row(2) *= -1.0;
  const Sim3d fit = Sim3d::align(p.from, mirrored);
  EXPECT_NEAR(fit.rotation_matrix().determinant(), 1.0, 1e-14);
  EXPECT_LT(max_abs(fit.matrix() - horn_alignment(p.from, mirrored).matrix()), 1e-9);
}

TEST(Sim3, AlignRejectsBadInput) {
  std::mt19937 rng(33);
  const PointPairs p = point_pairs(Sim3d(), 5, 0.0, rng);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::align(p.from, p.to.leftCols(4)); },
                                                  {"Sim3::align", "differ in size"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { Sim3d::align(p.from.leftCols(2), p.to.leftCols(2)); }, {"at least 3 pairs"}));
  Eigen::Matrix3Xd bad = p.to;
  bad(1, 3) = std::nan("");
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { Sim3d::align(p.from, bad); }, {"not finite"}));
  Eigen::Matrix3Xd line(3, 5), point = Eigen::Matrix3Xd::Ones(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(1.0, 2.0, -1.0) * i;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::align(line, p.to); },
                                                  {"collinear or coincide"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { Sim3d::align(p.from, point); },
                                                  {"collinear or coincide"}));
}

}  // namespace test_sim3

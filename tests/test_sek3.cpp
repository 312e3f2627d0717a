// SE_K(3) (sek3.hpp) against references that do not use its formulas: the matrix exponential of
// hat (Eigen's MatrixFunctions), products and inverses of the (3+K) x (3+K) matrices, central
// differences, and SE3 for K = 1.  (The group's run through the test kit's typed suites comes
// with its entry in test_kit.hpp's list.)
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "liekit/liekit.hpp"
#include "liekit/sek3.hpp"
#include "test_throws.hpp"

namespace test_sek3 {

using liekit::SE23d;
using liekit::SE3d;
using liekit_test::ThrowsNaming;

template <int K>
using G = liekit::LieGroup<liekit::SEK3Kernel<double, K>>;

// Tangents with rotation angles from 1e-9 (the Taylor branches) to 3 (near pi), vectors in the
// unit cube.
template <class Group>
std::vector<typename Group::Tangent> samples(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<typename Group::Tangent> out;
  for (const double angle : {1e-9, 1e-5, 1e-3, 0.1, 1.0, 2.0, 3.0}) {
    for (int n = 0; n < 4; ++n) {
      typename Group::Tangent a;
      for (int j = 0; j < Group::Dof; ++j) a(j) = u(rng);
      a.template tail<3>() *= angle / a.template tail<3>().norm();
      out.push_back(a);
    }
  }
  return out;
}

template <class Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().maxCoeff();
}

template <class T>
class SEK3Test : public ::testing::Test {};
using Ks = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(SEK3Test, Ks);

// exp is the matrix exponential of hat; log inverts it (angles below pi).  Eigen's Pade
// exponential is accurate to a few ulps of the entries (at most about 4 here): 1e-13.
TYPED_TEST(SEK3Test, ExpIsTheMatrixExponentialAndLogItsInverse) {
  using Group = G<TypeParam::value>;
  for (const auto& a : samples<Group>(1)) {
    const typename Group::MatrixType E = Group::hat(a).exp();
    EXPECT_LT(max_abs(Group::exp(a).matrix() - E), 1e-13) << a.transpose();
    EXPECT_LT(max_abs(Group::exp(a).log() - a), 1e-12) << a.transpose();
    EXPECT_EQ(Group::vee(Group::hat(a)), a);
  }
}

// compose, inverse, act, Ad and ad are those of the matrices: products, inverses, conjugation,
// commutators (entries of order one: 1e-13).
TYPED_TEST(SEK3Test, OperationsAreThoseOfTheMatrices) {
  using Group = G<TypeParam::value>;
  constexpr int D = Group::Dim;
  std::mt19937 rng(2);
  const auto a = samples<Group>(3), b = samples<Group>(4);
  for (std::size_t n = 0; n < a.size(); ++n) {
    const Group x = Group::exp(a[n]), y = Group::Random(rng);
    const auto X = x.matrix(), Y = y.matrix();
    EXPECT_LT(max_abs((x * y).matrix() - X * Y), 1e-13);
    EXPECT_LT(max_abs(x.inverse().matrix() - X.inverse()), 1e-13);
    const Eigen::Vector3d p = b[n].template head<3>();
    Eigen::Matrix<double, D, 1> ph = Eigen::Matrix<double, D, 1>::Zero();
    ph.template head<3>() = p;
    ph(3) = 1.0;  // a point takes the first vector, the position
    EXPECT_LT(max_abs(x.act(p) - (X * ph).template head<3>()), 1e-13);
    EXPECT_LT(max_abs(Group::hat(x.Ad() * b[n]) - X * Group::hat(b[n]) * X.inverse()), 1e-13);
    const auto A = Group::hat(a[n]), B = Group::hat(b[n]);
    EXPECT_LT(max_abs(Group::hat(Group::ad(a[n]) * b[n]) - (A * B - B * A)), 1e-13);
  }
}

// dr_exp against central differences of log(exp(a)^-1 exp(a + h e_j)) / h: truncation h^2 and
// rounding eps / h, about 1e-10 with h = 1e-6 (1e-8 stated); dr_expinv is its inverse to
// rounding.
TYPED_TEST(SEK3Test, DerivativesOfExpAgainstCentralDifferences) {
  using Group = G<TypeParam::value>;
  constexpr double h = 1e-6;
  for (const auto& a : samples<Group>(5)) {
    const typename Group::Jacobian J = Group::Kernel::dr_exp(a);
    const Group x_inv = Group::exp(a).inverse();
    typename Group::Jacobian numeric;
    for (int j = 0; j < Group::Dof; ++j) {
      const typename Group::Tangent e = h * Group::Tangent::Unit(j);
      numeric.col(j) =
          ((x_inv * Group::exp(a + e)).log() - (x_inv * Group::exp(a - e)).log()) / (2 * h);
    }
    EXPECT_LT(max_abs(J - numeric), 1e-8) << a.transpose();
    EXPECT_LT(max_abs(Group::Kernel::dr_expinv(a) * J - Group::Jacobian::Identity()), 1e-13);
    typename Group::Jacobian J_log;
    Group::exp(a).log(&J_log);
    EXPECT_LT(max_abs(J_log * J - Group::Jacobian::Identity()), 1e-12) << a.transpose();
  }
}

// The Ceres Jacobians of the coefficients: plus_jacobian against central differences of
// coeffs(x exp(h e_j)), and minus_jacobian its left inverse.
TYPED_TEST(SEK3Test, AmbientJacobians) {
  using Group = G<TypeParam::value>;
  constexpr double h = 1e-6;
  std::mt19937 rng(6);
  for (int n = 0; n < 10; ++n) {
    const Group x = Group::Random(rng);
    const auto P = Group::Kernel::plus_jacobian(x.coeffs());
    Eigen::Matrix<double, Group::RepSize, Group::Dof> numeric;
    for (int j = 0; j < Group::Dof; ++j) {
      const typename Group::Tangent e = h * Group::Tangent::Unit(j);
      numeric.col(j) = ((x * Group::exp(e)).coeffs() - (x * Group::exp(-e)).coeffs()) / (2 * h);
    }
    EXPECT_LT(max_abs(P - numeric), 1e-8);
    EXPECT_LT(max_abs(Group::Kernel::minus_jacobian(x.coeffs()) * P - Group::Jacobian::Identity()),
              1e-13);
  }
}

// With one vector the formula sheet is SE3's: every operation agrees to rounding (1e-14), so
// SEK3<S, 1> can be SE3 itself.
TEST(SEK3, OneVectorIsSE3) {
  static_assert(std::is_same_v<liekit::SEK3<double, 1>, SE3d>);
  using G1 = G<1>;
  std::mt19937 rng(7);
  for (const auto& a : samples<G1>(8)) {
    const G1 x = G1::exp(a), y = G1::Random(rng);
    const SE3d xs = SE3d::exp(a), ys = SE3d::from_coeffs_unchecked(y.coeffs());
    EXPECT_LT(max_abs(x.coeffs() - xs.coeffs()), 1e-14);
    EXPECT_LT(max_abs((x * y).coeffs() - (xs * ys).coeffs()), 1e-14);
    EXPECT_LT(max_abs(y.inverse().coeffs() - ys.inverse().coeffs()), 1e-14);
    EXPECT_LT(max_abs(x.log() - xs.log()), 1e-14);
    EXPECT_LT(max_abs(x.Ad() - xs.Ad()), 1e-14);
    EXPECT_LT(max_abs(G1::ad(a) - SE3d::ad(a)), 1e-14);
    EXPECT_LT(max_abs(G1::Kernel::dr_exp(a) - SE3d::Kernel::dr_exp(a)), 1e-14);
    EXPECT_LT(max_abs(G1::Kernel::dr_expinv(a) - SE3d::Kernel::dr_expinv(a)), 1e-14);
  }
}

TEST(SEK3, NamesAndFactories) {
  EXPECT_EQ(SE23d::Kernel::name, "SE23");
  EXPECT_EQ((liekit::SEK3<double, 3>::Kernel::name), "SE33");
  std::mt19937 rng(9);
  const SE3d pose = SE3d::Random(rng);
  const Eigen::Vector3d v(0.5, -2.0, 3.0);
  const SE23d x = SE23d::from_pose_velocity(pose, v);
  EXPECT_TRUE(x.pose().isApprox(pose, 1e-15));
  EXPECT_EQ(Eigen::Vector3d(x.velocity()), v);
  EXPECT_EQ(Eigen::Vector3d(x.position()), Eigen::Vector3d(pose.translation()));
  EXPECT_TRUE(SE23d::from_matrix(x.matrix()).isApprox(x, 1e-14));
  Eigen::Matrix<double, 5, 5> M = x.matrix();
  M.topLeftCorner<3, 3>() *= 1.001;  // not a rotation: the checked factory refuses, project fixes
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([&] { SE23d::from_matrix(M); }, {"SO3::from_matrix"}));
  EXPECT_TRUE(SE23d::project(M).isApprox(x, 1e-12));
  M = x.matrix();
  M(4, 3) = 0.5;  // the last rows must be [0 I]
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SE23d::from_matrix(M); },
                                                  {"SEK3::from_matrix", "[0 I]"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { SE23d::from_pose_velocity(pose, Eigen::Vector3d(0, NAN, 0)); },
      {"SE23::from_pose_velocity", "not finite"}));
}

// A Map over raw memory (a Ceres parameter block) composes as the owned element.
TEST(SEK3, MapOverRawMemory) {
  std::mt19937 rng(10);
  const SE23d x = SE23d::Random(rng), y = SE23d::Random(rng);
  std::array<double, 10> raw{};
  Eigen::Map<SE23d> m(raw.data());
  m.coeffs() = x.coeffs();
  EXPECT_EQ((m * y).coeffs(), (x * y).coeffs());
  m.velocity() = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(raw[3], 1.0);
}

}  // namespace test_sek3

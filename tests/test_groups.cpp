// Group axioms, exp/log, adjoint identities, the matrix Lie algebra, BCH and interpolation,
// run as typed tests over every group and scalar (test_kit.hpp).
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "test_kit.hpp"

namespace test_groups {

using namespace liekit_test;

template <class G>
class Groups : public ::testing::Test {
 public:
  using S = typename G::Scalar;
  using Tangent = typename G::Tangent;
  static constexpr double tol = Tol<S>::identity;
};
TYPED_TEST_SUITE(Groups, AllGroups, liekit_test::GroupNames);

constexpr int kSamples = 10000;

TYPED_TEST(Groups, Axioms) {
  using G = TypeParam;
  const auto xs = group_samples<G>(3 * 300, 11);
  const G e = G::Identity();
  for (std::size_t i = 0; i + 2 < xs.size(); i += 3) {
    const G &x = xs[i], &y = xs[i + 1], &z = xs[i + 2];
    EXPECT_TRUE(GroupNear((x * y) * z, x * (y * z), this->tol)) << "associativity";
    EXPECT_TRUE(GroupNear(x * e, x, this->tol)) << "right identity";
    EXPECT_TRUE(GroupNear(e * x, x, this->tol)) << "left identity";
    EXPECT_TRUE(GroupNear(x * x.inverse(), e, this->tol)) << "right inverse";
    EXPECT_TRUE(GroupNear(x.inverse() * x, e, this->tol)) << "left inverse";
    EXPECT_TRUE(GroupNear((x * y).inverse(), y.inverse() * x.inverse(), this->tol));
    EXPECT_TRUE(GroupNear(x.between(y), x.inverse() * y, this->tol)) << "between";
    G w = x;
    w *= y;
    EXPECT_TRUE(GroupNear(w, x * y, this->tol)) << "operator*=";
    // the action is a group action: (x y) . p = x . (y . p), e . p = p
    typename G::Point p = G::Point::Random();
    EXPECT_TRUE(MatrixNear((x * y).act(p), x.act(y.act(p)), this->tol));
    EXPECT_TRUE(MatrixNear(x.inverse().act(x.act(p)), p, this->tol));
    EXPECT_TRUE(MatrixNear(e.act(p), p, this->tol));
    EXPECT_TRUE(MatrixNear(x * p, x.act(p), 0.0)) << "operator* on points is act";
  }
}

TYPED_TEST(Groups, IdentityIsExpOfZero) {
  using G = TypeParam;
  EXPECT_TRUE(SameCoeffs(G::exp(G::Tangent::Zero()), G::Identity()));
  EXPECT_TRUE(MatrixNear(G::Identity().log(), G::Tangent::Zero(), 0.0));
  EXPECT_TRUE(MatrixNear(G::Identity().matrix(), G::MatrixType::Identity(), 0.0));
  EXPECT_TRUE(MatrixNear(G::Identity().Ad(), G::Jacobian::Identity(), 0.0));
}

TYPED_TEST(Groups, ExpOfLogIsIdentityMap) {
  using G = TypeParam;
  for (const G& g : group_samples<G>(kSamples, 12)) {
    ASSERT_TRUE(GroupNear(G::exp(g.log()), g, this->tol)) << "log g = " << g.log().transpose();
  }
}

// log(exp a) = a inside the principal ball (angle < pi; < 2 pi for S3), edge angles included.
// Relative without a floor: tiny angles must come back to their own relative precision.
TYPED_TEST(Groups, LogOfExpInsidePrincipalBall) {
  using G = TypeParam;
  using S = typename G::Scalar;
  for (const auto& a : tangent_samples<G>(kSamples, 3, 13)) {
    const auto b = G::exp(a).log();
    const double e = strict_rel_err(b, a);
    ASSERT_LE(e, this->tol) << "a = " << a.transpose() << "\nlog(exp a) = " << b.transpose()
                            << "\nangle " << static_cast<double>(angle<G>(a));
    (void)S();
  }
}

// S3 is the double cover: its log reaches angles in (pi, 2 pi).
TYPED_TEST(Groups, S3LogBeyondPi) {
  using G = TypeParam;
  using S = typename G::Scalar;
  if constexpr (std::is_same_v<typename G::Kernel, liekit::S3Kernel<S>>) {
    auto urbg = make_rng(14);
    std::uniform_real_distribution<double> u(kPi, 2 * kPi - 1e-3);
    for (int i = 0; i < 1000; ++i) {
      const auto a = tangent_with_angle<G>(urbg, S(u(urbg)));
      // the log condition number grows as 1 / sin(theta/2) towards 2 pi: 1e3 at the end
      ASSERT_LE(strict_rel_err(G::exp(a).log(), a), 1e3 * this->tol) << a.transpose();
    }
    // -1 is a full turn; any axis is a logarithm, its norm must be 2 pi
    const G minus_one = G::from_coeffs_unchecked(typename G::Coeffs(0, 0, 0, -1));
    EXPECT_NEAR(static_cast<double>(minus_one.log().norm()), 2 * kPi, 1e-6);
    EXPECT_TRUE(GroupNear(G::exp(minus_one.log()), minus_one, this->tol));
  } else {
    GTEST_SKIP() << "only S3 has logarithms beyond pi";
  }
}

// Reference notes (4.15a-d).
TYPED_TEST(Groups, AdjointIdentities) {
  using G = TypeParam;
  using Tangent = typename G::Tangent;
  const auto xs = group_samples<G>(400, 15);
  auto urbg = make_rng(16);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    const Tangent a = random_tangent<G>(urbg);
    EXPECT_TRUE(MatrixNear(x.inverse().Ad(), x.Ad().inverse(), this->tol)) << "(4.15a)";
    EXPECT_TRUE(MatrixNear(x.Ad() * y.Ad(), (x * y).Ad(), this->tol)) << "(4.15b)";
    EXPECT_TRUE(GroupNear(G::exp(x.Ad() * a), x * G::exp(a) * x.inverse(), this->tol)) << "(4.15c)";
    EXPECT_TRUE(GroupNear(x.rplus(a), x.lplus(x.Ad() * a), this->tol)) << "(4.15d)";
    EXPECT_TRUE(GroupNear(x + a, x * G::exp(a), this->tol)) << "x + a = x exp(a)";
    G z = x;
    z += a;
    EXPECT_TRUE(GroupNear(z, x + a, this->tol)) << "operator+=";
    EXPECT_TRUE(MatrixNear((x + a) - x, a, this->tol)) << "(x + a) - x = a";
    EXPECT_TRUE(MatrixNear(y - x, (x.inverse() * y).log(), this->tol)) << "rminus";
    EXPECT_TRUE(MatrixNear(y.lminus(x), (y * x.inverse()).log(), this->tol)) << "lminus";
  }
}

// hat / vee against the matrix Lie algebra, with Eigen's matrix exponential.
TYPED_TEST(Groups, MatrixLieAlgebra) {
  using G = TypeParam;
  using S = typename G::Scalar;
  using Tangent = typename G::Tangent;
  using M = typename G::MatrixType;
  const double mtol = Tol<S>::matrix_exp;
  auto urbg = make_rng(17);
  const auto xs = group_samples<G>(200, 18);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    const Tangent a = random_tangent<G>(urbg), b = random_tangent<G>(urbg);
    EXPECT_TRUE(MatrixNear(G::vee(G::hat(a)), a, 0.0)) << "vee(hat(a)) = a";
    EXPECT_TRUE(MatrixNear(G::hat(a + b), G::hat(a) + G::hat(b), this->tol)) << "hat is linear";
    const M A = G::hat(a);
    EXPECT_TRUE(MatrixNear(G::exp(a).matrix(), A.exp().eval(), mtol)) << "exp(a) = e^hat(a)";
    EXPECT_TRUE(MatrixNear((x * y).matrix(), (x.matrix() * y.matrix()).eval(), this->tol));
    EXPECT_TRUE(MatrixNear(x.inverse().matrix(), x.matrix().inverse().eval(), this->tol));
    const M B = G::hat(b);
    EXPECT_TRUE(MatrixNear(G::ad(a) * b, G::vee(A * B - B * A), this->tol)) << "ad = [., .]";
    EXPECT_TRUE(MatrixNear(G::bracket(a, b), G::vee(A * B - B * A), this->tol));
    EXPECT_TRUE(MatrixNear(G::bracket(a, b), (-G::bracket(b, a)).eval(), this->tol));
    const typename G::Jacobian ad = G::ad(a);
    EXPECT_TRUE(MatrixNear(G::exp(a).Ad(), ad.exp().eval(), mtol)) << "Ad(exp a) = e^ad(a)";
    // Ad_x hat: hat(Ad_x a) = X hat(a) X^-1
    EXPECT_TRUE(
        MatrixNear(G::hat(x.Ad() * a), (x.matrix() * A * x.matrix().inverse()).eval(), this->tol));
  }
}

// BCH (4.10) to third order: the remainder is O(t^4), so it shrinks ~16-fold when t halves.
TYPED_TEST(Groups, BchIsThirdOrder) {
  using G = TypeParam;
  using S = typename G::Scalar;
  using Tangent = typename G::Tangent;
  auto urbg = make_rng(19);
  auto remainder = [](const Tangent& a, const Tangent& b, double t) {
    const Tangent ta = S(t) * a, tb = S(t) * b;
    return static_cast<double>(((G::exp(ta) * G::exp(tb)).log() - G::bch(ta, tb)).norm());
  };
  for (int i = 0; i < 20; ++i) {
    const Tangent a = tangent_with_angle<G>(urbg, S(1)), b = tangent_with_angle<G>(urbg, S(1));
    if constexpr (Spec<G>::abelian) {
      // exp(a) exp(b) = exp(a + b): the remainder is rounding only
      EXPECT_LE(remainder(a, b, 0.5), 10 * this->tol);
    } else {
      // t = 0.2 -> 0.1 in double; 0.4 -> 0.2 in float, whose rounding (~eps |t a|) would
      // otherwise be a tenth of the remainder at t = 0.1
      const double t = std::is_same_v<S, float> ? 0.4 : 0.2;
      const double r1 = remainder(a, b, t), r2 = remainder(a, b, t / 2);
      // the remainder must stay well above the rounding of an O(t) result, or the ratio
      // would measure noise
      ASSERT_GT(r2, 50 * Tol<S>::eps * t);
      const double ratio = r1 / r2;
      // 16 for a pure t^4 remainder; the t^5 term moves it by ~+-30% at these t
      EXPECT_GT(ratio, 11.0) << "r(t) = " << r1 << ", r(t/2) = " << r2;
      EXPECT_LT(ratio, 22.0) << "r(t) = " << r1 << ", r(t/2) = " << r2;
    }
  }
}

TYPED_TEST(Groups, Interpolate) {
  using G = TypeParam;
  using S = typename G::Scalar;
  const auto xs = group_samples<G>(400, 20);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    EXPECT_TRUE(GroupNear(x.interpolate(y, S(0)), x, this->tol));
    EXPECT_TRUE(GroupNear(x.interpolate(y, S(1)), y, this->tol));
    const G m = x.interpolate(y, S(0.5));
    // the midpoint halves the geodesic: m (-) x = y (-) m = (y (-) x) / 2
    const auto d = y - x;
    EXPECT_TRUE(MatrixNear(m - x, (S(0.5) * d).eval(), this->tol));
    EXPECT_TRUE(MatrixNear(y - m, (S(0.5) * d).eval(), this->tol));
    // and s -> interpolate(s) is the one-parameter subgroup: x^-1 g(s) = exp(s d)
    EXPECT_TRUE(GroupNear(x.interpolate(y, S(0.25)), x + (S(0.25) * d).eval(), this->tol));
  }
}

TYPED_TEST(Groups, CastRoundTrip) {
  using G = TypeParam;
  using S = typename G::Scalar;
  for (const G& x : group_samples<G>(50, 21)) {
    const auto xd = x.template cast<double>();
    EXPECT_TRUE(MatrixNear(xd.coeffs(), x.coeffs().template cast<double>().eval(), 0.0));
    const auto back = xd.template cast<S>();
    EXPECT_TRUE(MatrixNear(back.coeffs(), x.coeffs(), 0.0)) << "widening then narrowing is exact";
    EXPECT_TRUE(x.isApprox(back));
  }
}

TYPED_TEST(Groups, NormalizeProjectsBackOntoTheGroup) {
  using G = TypeParam;
  using S = typename G::Scalar;
  auto urbg = make_rng(22);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (const G& x : group_samples<G>(100, 23)) {
    typename G::Coeffs c = x.coeffs();
    for (int i = 0; i < c.size(); ++i) c(i) += S(u(urbg)) * (S(1) + c(i));
    G y = G::from_coeffs_unchecked(c);
    y.normalize();
    const G z = G::from_coeffs_unchecked(c).normalized();
    EXPECT_TRUE(MatrixNear(y.coeffs(), z.coeffs(), 0.0));
    // the result is on the group (matrix(y^-1 y) = I) and within the perturbation of x
    EXPECT_TRUE(
        MatrixNear((y.inverse() * y).matrix(), G::MatrixType::Identity().eval(), 10 * this->tol));
    EXPECT_LE(static_cast<double>((y - x).norm()), 1e-2);
    // normalize is idempotent
    G w = y;
    w.normalize();
    EXPECT_TRUE(GroupNear(w, y, this->tol));
  }
}

TYPED_TEST(Groups, RandomIsSeededAndOnTheGroup) {
  using G = TypeParam;
  auto u1 = make_rng(24), u2 = make_rng(24);
  for (int i = 0; i < 20; ++i) {
    const G a = G::Random(u1), b = G::Random(u2);
    EXPECT_TRUE(MatrixNear(a.coeffs(), b.coeffs(), 0.0)) << "the same seed, the same element";
    EXPECT_TRUE(
        MatrixNear((a.inverse() * a).matrix(), G::MatrixType::Identity().eval(), this->tol));
  }
}

}  // namespace test_groups

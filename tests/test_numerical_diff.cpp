// liekit/numerical_diff.hpp against derivatives known in closed form: a vector function with
// its exact Jacobian, the action of a rotation, and the left/right relation (5.7).
#include <gtest/gtest.h>

#include <cmath>

#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"

namespace test_numerical_diff {

using liekit::Side;

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;

// f(x) = (sin(x0) x1, exp(x2 / 2), x0 x1 x2), with its exact Jacobian.
template <class S>
Vec3<S> f(const Vec3<S>& x) {
  using std::exp;
  using std::sin;
  return Vec3<S>(sin(x(0)) * x(1), exp(x(2) / 2), x(0) * x(1) * x(2));
}
template <class S>
Eigen::Matrix<S, 3, 3> df(const Vec3<S>& x) {
  using std::cos;
  using std::exp;
  using std::sin;
  Eigen::Matrix<S, 3, 3> J;
  J << cos(x(0)) * x(1), sin(x(0)), S(0),  //
      S(0), S(0), exp(x(2) / 2) / 2,       //
      x(1) * x(2), x(0) * x(2), x(0) * x(1);
  return J;
}

// The error of the extrapolated central difference is ~eps^(4/5) times the size of the
// derivatives (numerical_diff.hpp): 3e-13 in double, 3e-6 in float.  Bounds: 1e-11 and 1e-4,
// relative to max(1, |J|), for these inputs of size <= 3 and derivatives up to the 5th of
// moderate size.
template <class S>
constexpr double kTol = std::is_same_v<S, float> ? 1e-4 : 1e-11;

template <class S>
class NumericalDiff : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(NumericalDiff, Scalars);

TYPED_TEST(NumericalDiff, VectorFunctionMatchesItsExactJacobian) {
  using S = TypeParam;
  for (const Vec3<S>& x : {Vec3<S>(S(0.3), S(-1.2), S(0.7)), Vec3<S>(S(2.5), S(0.1), S(-3.0)),
                           Vec3<S>(S(0), S(0), S(0))}) {
    const auto J = liekit::numerical_jacobian([](const Vec3<S>& v) { return f<S>(v); }, x);
    const Eigen::Matrix<S, 3, 3> ref = df<S>(x);
    const double scale = std::max(1.0, static_cast<double>(ref.norm()));
    EXPECT_LT(static_cast<double>((J - ref).norm()) / scale, kTol<S>) << x.transpose();
  }
}

// d/dR (R p) = -R hat(p) on the right and -hat(R p) on the left (reference notes 5.5).
TYPED_TEST(NumericalDiff, RotationActionBothSides) {
  using S = TypeParam;
  using SO3 = liekit::SO3<S>;
  std::mt19937_64 urbg(11);
  for (int k = 0; k < 20; ++k) {
    const SO3 R = SO3::Random(urbg);
    const Vec3<S> p(S(0.5), S(-2), S(1));
    const auto act = [&](const SO3& X) { return Vec3<S>(X * p); };
    const Eigen::Matrix<S, 3, 3> right = -R.matrix() * SO3::hat(p);
    const Eigen::Matrix<S, 3, 3> left = -SO3::hat(Vec3<S>(R * p));
    EXPECT_LT(static_cast<double>((liekit::numerical_jacobian(act, R) - right).norm()), kTol<S>);
    EXPECT_LT(static_cast<double>((liekit::numerical_jacobian<Side::Left>(act, R) - left).norm()),
              kTol<S>);
  }
}

// For f between groups, J_left = Ad(f(x)) J_right Ad(x)^-1 (5.7), here for f(X) = X^2 Y on SE3.
TYPED_TEST(NumericalDiff, LeftAndRightAgreeThroughAdjoints) {
  using S = TypeParam;
  using SE3 = liekit::SE3<S>;
  std::mt19937_64 urbg(12);
  for (int k = 0; k < 20; ++k) {
    const SE3 X = SE3::Random(urbg), Y = SE3::Random(urbg);
    const auto g = [&](const SE3& A) { return SE3(A * A * Y); };
    const auto Jr = liekit::numerical_jacobian(g, X);
    const auto Jl = liekit::numerical_jacobian<Side::Left, Side::Left>(g, X);
    const Eigen::Matrix<S, 6, 6> expected = g(X).Ad() * Jr * X.Ad().inverse();
    const double scale = std::max(1.0, static_cast<double>(expected.norm()));
    EXPECT_LT(static_cast<double>((Jl - expected).norm()) / scale, 10 * kTol<S>);
  }
}

}  // namespace test_numerical_diff

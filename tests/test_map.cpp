// Eigen::Map<G> and Eigen::Map<const G> over raw arrays: reading, writing through the view,
// read-only views, owning copies, and one algorithm written on LieGroupBase<D> run on both.
#include <gtest/gtest.h>

#include <array>

#include "test_kit.hpp"

namespace {

using namespace liekit_test;

template <class G>
class Maps : public ::testing::Test {};
TYPED_TEST_SUITE(Maps, AllGroups);

// An algorithm written once on the base: a few steps of the geodesic from x towards y, with
// the Jacobian of the result with respect to x (chain rule through rplus and rminus).
template <class D1, class D2>
auto walk(const liekit::LieGroupBase<D1>& x, const liekit::LieGroupBase<D2>& y,
          typename D1::Jacobian* J) {
  using G = typename D1::Group;
  using Scalar = typename D1::Scalar;
  G g(x);
  typename D1::Jacobian Jg = D1::Jacobian::Identity();
  for (int i = 0; i < 3; ++i) {
    typename D1::Jacobian Jd_g;
    const auto d = y.rminus(g, nullptr, &Jd_g);  // d(y (-) g)/dg
    typename D1::Jacobian Jp_g, Jp_d;
    g = g.rplus(Scalar(0.25) * d, &Jp_g, &Jp_d);
    Jg = (Jp_g + Scalar(0.25) * Jp_d * Jd_g) * Jg;
  }
  if (J) *J = Jg;
  return g;
}

TYPED_TEST(Maps, ReadWriteAndConst) {
  using G = TypeParam;
  using S = typename G::Scalar;
  const double tol = Tol<S>::identity;
  const auto xs = group_samples<G>(40, 61);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    // a raw block with a guard value on both sides
    std::array<S, G::RepSize + 2> raw{};
    raw.front() = S(-7);
    raw.back() = S(-7);
    S* data = raw.data() + 1;
    for (int k = 0; k < G::RepSize; ++k) data[k] = x.coeffs()(k);

    Eigen::Map<G> m(data);
    Eigen::Map<const G> c(data);
    EXPECT_EQ(m.data(), data) << "a view, not a copy";
    EXPECT_EQ(c.data(), data);
    // every operation reads the same values as on the owning element
    EXPECT_TRUE(MatrixNear(m.coeffs(), x.coeffs(), 0.0));
    EXPECT_TRUE(MatrixNear(c.log(), x.log(), 0.0));
    EXPECT_TRUE(MatrixNear(c.Ad(), x.Ad(), 0.0));
    EXPECT_TRUE(MatrixNear(c.matrix(), x.matrix(), 0.0));
    EXPECT_TRUE(SameCoeffs(c * y, x * y));
    EXPECT_TRUE(SameCoeffs(y * c, y * x));
    EXPECT_TRUE(MatrixNear(y - c, y - x, 0.0));
    EXPECT_TRUE(SameCoeffs(c.inverse(), x.inverse()));
    EXPECT_TRUE(c.isApprox(x));

    // writing through the Map changes the memory and only the memory of the block
    m = y;
    EXPECT_TRUE(MatrixNear(Eigen::Map<const typename G::Coeffs>(data), y.coeffs(), 0.0));
    EXPECT_TRUE(MatrixNear(c.coeffs(), y.coeffs(), 0.0)) << "the const view sees the write";
    m *= x;
    EXPECT_TRUE(GroupNear(c, y * x, tol));
    auto urbg = make_rng(63 + i);
    const auto a = random_tangent<G>(urbg);
    m += a;
    EXPECT_TRUE(GroupNear(c, (y * x) + a, tol));
    m.normalize();
    EXPECT_TRUE(GroupNear(c, ((y * x) + a).normalized(), tol));
    EXPECT_EQ(raw.front(), S(-7)) << "no write before the block";
    EXPECT_EQ(raw.back(), S(-7)) << "no write after the block";

    // an owning copy is independent of the memory
    const G owned(c);
    EXPECT_TRUE(MatrixNear(owned.coeffs(), c.coeffs(), 0.0));
    m = G::Identity();
    EXPECT_TRUE(SameCoeffs(c, G::Identity()));
    EXPECT_FALSE(MatrixNear(owned.coeffs(), c.coeffs(), 0.0)) << "the copy did not follow";

    // one Map assigned from another copies values, not the pointer
    std::array<S, G::RepSize> other{};
    Eigen::Map<G> m2(other.data());
    m2 = Eigen::Map<const G>(xs[i].data());
    EXPECT_EQ(m2.data(), other.data());
    EXPECT_TRUE(MatrixNear(m2.coeffs(), x.coeffs(), 0.0));
  }
}

TYPED_TEST(Maps, AlgorithmOnBaseRunsOnOwnedAndMapped) {
  using G = TypeParam;
  using S = typename G::Scalar;
  const auto xs = group_samples<G>(20, 62);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    std::array<S, G::RepSize> bx{}, by{};
    Eigen::Map<typename G::Coeffs>(bx.data()) = x.coeffs();
    Eigen::Map<typename G::Coeffs>(by.data()) = y.coeffs();
    typename G::Jacobian J1, J2, J3;
    const G r1 = walk(x, y, &J1);
    const G r2 = walk(Eigen::Map<const G>(bx.data()), Eigen::Map<const G>(by.data()), &J2);
    const G r3 = walk(Eigen::Map<G>(bx.data()), y, &J3);
    EXPECT_TRUE(MatrixNear(r1.coeffs(), r2.coeffs(), 0.0)) << "same values, same results";
    EXPECT_TRUE(MatrixNear(r1.coeffs(), r3.coeffs(), 0.0));
    EXPECT_TRUE(MatrixNear(J1, J2, 0.0));
    EXPECT_TRUE(MatrixNear(J1, J3, 0.0));
    // and the chained Jacobian is right: compare with the numerical derivative
    if (static_cast<double>(angle<G>(y - x)) < Spec<G>::max_angle - 0.1) {
      EXPECT_TRUE(MatrixNear(
          J1, numerical_jacobian([&](const G& u) { return walk(u, y, nullptr); }, x), Tol<S>::fd));
    }
  }
}

}  // namespace

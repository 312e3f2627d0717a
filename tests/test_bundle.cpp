// Bundle<G1, ..., Gk>: the direct product.  Every operation must act part by part, so each is
// compared block by block with the part's own operation; Jacobians must be block diagonal
// and match a central-difference right derivative; part views must alias the right memory.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <tuple>
#include <type_traits>
#include <utility>

#include "liekit/liekit.hpp"
#include "liekit/numerical_diff.hpp"

namespace test_bundle {

using namespace liekit;  // the group aliases (SE3d, ...) read as in user code

using PoseVel = Bundle<SE3d, R3d>;
using Mixed = Bundle<SO3d, S3d, SE2d, R2d>;
using Single = Bundle<U1d>;

// ---- sizes, written out by hand ----------------------------------------------------------
static_assert(PoseVel::Dof == 6 + 3 && PoseVel::RepSize == 7 + 3 && PoseVel::Dim == 4 + 4 &&
              PoseVel::PointDim == 3 + 3);
static_assert(Mixed::Dof == 3 + 3 + 3 + 2 && Mixed::RepSize == 9 + 4 + 4 + 2 &&
              Mixed::Dim == 3 + 4 + 3 + 3 && Mixed::PointDim == 3 + 3 + 2 + 2);
static_assert(Single::Dof == 1 && Single::RepSize == 2 && Single::Dim == 2 &&
              Single::PointDim == 2);
static_assert(std::is_same_v<decltype(PoseVel().cast<float>()), Bundle<liekit::SE3f, liekit::R3f>>);

// ---- the parts of a bundle type, and their offsets (computed here, not by the kernel) ----
template <class B>
struct PartsOf;
template <class... P>
struct PartsOf<liekit::LieGroup<liekit::BundleKernel<P...>>> {
  using tuple = std::tuple<P...>;
  static constexpr std::size_t count = sizeof...(P);
};
template <class B, std::size_t I>
using PartT = std::tuple_element_t<I, typename PartsOf<B>::tuple>;

// sum over the parts before I of size(part)
template <class B, std::size_t I, class Size>
constexpr int offset(Size size) {
  return [&]<std::size_t... J>(std::index_sequence<J...>) {
    return (0 + ... + size(std::type_identity<PartT<B, J>>{}));
  }
  (std::make_index_sequence<I>{});
}
template <class B, std::size_t I>
constexpr int kDofOff = offset<B, I>([](auto t) { return decltype(t)::type::Dof; });
template <class B, std::size_t I>
constexpr int kRepOff = offset<B, I>([](auto t) { return decltype(t)::type::RepSize; });
template <class B, std::size_t I>
constexpr int kDimOff = offset<B, I>([](auto t) { return decltype(t)::type::Dim; });
template <class B, std::size_t I>
constexpr int kPointOff = offset<B, I>([](auto t) { return decltype(t)::type::PointDim; });

// f(std::integral_constant<std::size_t, I>) for every part I
template <class B, class F>
void for_parts(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}), ...);
  }
  (std::make_index_sequence<PartsOf<B>::count>{});
}

// The part I's segment of a bundle tangent / coefficient vector / point, as a plain vector.
template <class B, std::size_t I, class V>
typename PartT<B, I>::Tangent tangent_part(const V& a) {
  return a.template segment<PartT<B, I>::Dof>(kDofOff<B, I>);
}
template <class B, std::size_t I, class V>
typename PartT<B, I>::Coeffs coeffs_part(const V& c) {
  return c.template segment<PartT<B, I>::RepSize>(kRepOff<B, I>);
}
template <class B, std::size_t I, class V>
typename PartT<B, I>::Point point_part(const V& p) {
  return p.template segment<PartT<B, I>::PointDim>(kPointOff<B, I>);
}
template <class B, std::size_t I, class V>
PartT<B, I> group_part(const V& x) {
  return PartT<B, I>::from_coeffs_unchecked(coeffs_part<B, I>(x.coeffs()));
}

// ---- comparison helpers --------------------------------------------------------------------
template <class A, class R>
double rel_err(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<R>& ref) {
  const auto g = got.template cast<double>().eval();
  const auto r = ref.template cast<double>().eval();
  return (g - r).norm() / std::max(1.0, r.norm());
}

template <class A, class R>
::testing::AssertionResult Near(const Eigen::MatrixBase<A>& got, const Eigen::MatrixBase<R>& ref,
                                double tol) {
  const double e = rel_err(got.eval(), ref.eval());
  if (e <= tol) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", ";\n", "[", "]");
  return ::testing::AssertionFailure() << "relative error " << e << " > " << tol << "\ngot:\n"
                                       << got.format(fmt) << "\nref:\n"
                                       << ref.format(fmt);
}

// The bundle evaluates each part with that part's own kernel formula on the same numbers, so
// results agree to the last bits; 1e-15 (about 4 eps) only allows for a different
// vectorization or FMA contraction of the two instantiations.
constexpr double kSameFormula = 1e-15;

// Every block (I, K) with I != K of a (rows by part) x (cols by part) matrix is exactly zero;
// RowOff / ColOff give the offsets and sizes of the parts.
template <class B, class M, class RowOff, class ColOff>
::testing::AssertionResult BlockDiagonal(const Eigen::MatrixBase<M>& J, RowOff rows, ColOff cols) {
  ::testing::AssertionResult result = ::testing::AssertionSuccess();
  for_parts<B>([&](auto i) {
    for_parts<B>([&](auto k) {
      if constexpr (i() != k()) {
        const auto [r0, nr] = rows(i);
        const auto [c0, nc] = cols(k);
        if (!J.block(r0, c0, nr, nc).isZero(0.0) && result) {
          result = ::testing::AssertionFailure()
                   << "off-diagonal block (" << i() << ", " << k() << ") is not zero:\n"
                   << J.block(r0, c0, nr, nc);
        }
      }
    });
  });
  return result;
}
template <class B>
auto dof_blocks() {
  return [](auto i) { return std::pair{kDofOff<B, i()>, PartT<B, i()>::Dof}; };
}
template <class B>
auto point_blocks() {
  return [](auto i) { return std::pair{kPointOff<B, i()>, PartT<B, i()>::PointDim}; };
}

// ---- numerical right derivative --------------------------------------------------------------
// liekit/numerical_diff.hpp: central differences at h and 2h extrapolated (Richardson), error
// ~eps^(4/5) ~ 3e-13 times the size of the derivatives; the O(1) Jacobians of the samples below
// (angles under sqrt(3)) are checked to 1e-10, a factor ~300 above it.
using liekit::numerical_jacobian;
constexpr double kFd = 1e-10;

// ---- samples ---------------------------------------------------------------------------------
template <class B>
std::mt19937_64 rng_for(std::uint64_t salt) {
  return std::mt19937_64(0x62756e646c65ULL ^ (salt * 0x9e3779b97f4a7c15ULL) ^
                         static_cast<std::uint64_t>(B::RepSize * 977 + B::Dof));
}
// Components uniform in [-1, 1]: rotation angles below sqrt(3) < pi, away from the cut locus
// of log, where the numerical derivative would lose its accuracy.
template <class V, class Urbg>
V uniform_vector(Urbg& urbg, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  V v;
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = u(urbg);
  return v;
}

template <class B>
class BundleTest : public ::testing::Test {};
using Bundles = ::testing::Types<PoseVel, Mixed, Single>;
TYPED_TEST_SUITE(BundleTest, Bundles);

TYPED_TEST(BundleTest, SizesAreSumsOfParts) {
  using B = TypeParam;
  constexpr std::size_t n = PartsOf<B>::count;
  constexpr int dof = kDofOff<B, n>, rep = kRepOff<B, n>, dim = kDimOff<B, n>,
                point = kPointOff<B, n>;
  EXPECT_EQ(B::Dof, dof);
  EXPECT_EQ(B::RepSize, rep);
  EXPECT_EQ(B::Dim, dim);
  EXPECT_EQ(B::PointDim, point);
  EXPECT_EQ(B::Tangent::RowsAtCompileTime, dof);
  EXPECT_EQ(B::Coeffs::RowsAtCompileTime, rep);
  EXPECT_EQ(B::MatrixType::RowsAtCompileTime, dim);
  EXPECT_EQ(B::Point::RowsAtCompileTime, point);
}

TYPED_TEST(BundleTest, IdentityAndExpLogArePartwise) {
  using B = TypeParam;
  using J = typename B::Jacobian;
  auto urbg = rng_for<B>(1);
  const B e = B::Identity();
  for_parts<B>([&](auto i) {
    using P = PartT<B, i()>;
    EXPECT_TRUE(Near(coeffs_part<B, i()>(e.coeffs()), P::Identity().coeffs(), 0.0));
  });
  for (int n = 0; n < 50; ++n) {
    const typename B::Tangent a = uniform_vector<typename B::Tangent>(urbg);
    J Jexp, Jlog;
    const B x = B::exp(a, &Jexp);
    const typename B::Tangent l = x.log(&Jlog);
    const J Dr = B::dr_exp(a), Dri = B::dr_expinv(a);
    EXPECT_TRUE(BlockDiagonal<B>(Jexp, dof_blocks<B>(), dof_blocks<B>()));
    EXPECT_TRUE(BlockDiagonal<B>(Jlog, dof_blocks<B>(), dof_blocks<B>()));
    EXPECT_TRUE(BlockDiagonal<B>(Dr, dof_blocks<B>(), dof_blocks<B>()));
    EXPECT_TRUE(BlockDiagonal<B>(Dri, dof_blocks<B>(), dof_blocks<B>()));
    for_parts<B>([&](auto i) {
      using P = PartT<B, i()>;
      constexpr int o = kDofOff<B, i()>, d = P::Dof;
      const typename P::Tangent ai = tangent_part<B, i()>(a);
      typename P::Jacobian Jpe, Jpl;
      const P xi = P::exp(ai, &Jpe);
      EXPECT_TRUE(Near(coeffs_part<B, i()>(x.coeffs()), xi.coeffs(), kSameFormula)) << "exp";
      EXPECT_TRUE(Near(Jexp.template block<d, d>(o, o), Jpe, kSameFormula)) << "exp Jacobian";
      EXPECT_TRUE(Near(tangent_part<B, i()>(l), xi.log(&Jpl), kSameFormula)) << "log";
      EXPECT_TRUE(Near(Jlog.template block<d, d>(o, o), Jpl, kSameFormula)) << "log Jacobian";
      EXPECT_TRUE(Near(Dr.template block<d, d>(o, o), P::dr_exp(ai), kSameFormula));
      EXPECT_TRUE(Near(Dri.template block<d, d>(o, o), P::dr_expinv(ai), kSameFormula));
    });
  }
}

TYPED_TEST(BundleTest, GroupOperationsArePartwise) {
  using B = TypeParam;
  using J = typename B::Jacobian;
  auto urbg = rng_for<B>(2);
  for (int n = 0; n < 50; ++n) {
    const B x = B::Random(urbg), y = B::Random(urbg);
    const typename B::Point p = uniform_vector<typename B::Point>(urbg, 2.0);
    const typename B::Tangent a = uniform_vector<typename B::Tangent>(urbg);
    const typename B::Tangent b = uniform_vector<typename B::Tangent>(urbg);
    J Jcx, Jcy, Jinv, Jbx, Jby, Jpx, Jpa, Jmx, Jmy;
    const B xy = x.compose(y, &Jcx, &Jcy);
    const B xi = x.inverse(&Jinv);
    const B bt = x.between(y, &Jbx, &Jby);
    const B xa = x.rplus(a, &Jpx, &Jpa);
    const B yb = x + b;  // close to x, so that rminus stays inside the principal ball
    const typename B::Tangent diff = yb.rminus(x, &Jmx, &Jmy);
    typename B::PointJacobian Jax;
    typename B::PointMatrix Jap;
    const typename B::Point q = x.act(p, &Jax, &Jap);
    const J Ad = x.Ad(), ad = B::ad(a);
    const typename B::MatrixType X = x.matrix(), A = B::hat(a);
    for (const J* M : std::initializer_list<const J*>{&Jcx, &Jcy, &Jinv, &Jbx, &Jby, &Jpx, &Jpa,
                                                      &Jmx, &Jmy, &Ad, &ad}) {
      EXPECT_TRUE(BlockDiagonal<B>(*M, dof_blocks<B>(), dof_blocks<B>()));
    }
    EXPECT_TRUE(BlockDiagonal<B>(Jax, point_blocks<B>(), dof_blocks<B>()));
    EXPECT_TRUE(BlockDiagonal<B>(Jap, point_blocks<B>(), point_blocks<B>()));
    auto dim_blocks = [](auto i) { return std::pair{kDimOff<B, i()>, PartT<B, i()>::Dim}; };
    EXPECT_TRUE(BlockDiagonal<B>(X, dim_blocks, dim_blocks));
    EXPECT_TRUE(BlockDiagonal<B>(A, dim_blocks, dim_blocks));
    EXPECT_TRUE(Near(B::vee(A), a, kSameFormula));

    for_parts<B>([&](auto i) {
      using P = PartT<B, i()>;
      constexpr int o = kDofOff<B, i()>, d = P::Dof;
      constexpr int po = kPointOff<B, i()>, pd = P::PointDim;
      constexpr int mo = kDimOff<B, i()>, md = P::Dim;
      const P xp = group_part<B, i()>(x), yp = group_part<B, i()>(y);
      const typename P::Tangent ap = tangent_part<B, i()>(a), bp = tangent_part<B, i()>(b);
      typename P::Jacobian Kx, Ky;
      auto blk = [&](const J& M) { return M.template block<d, d>(o, o); };

      EXPECT_TRUE(
          Near(coeffs_part<B, i()>(xy.coeffs()), xp.compose(yp, &Kx, &Ky).coeffs(), kSameFormula))
          << "compose";
      EXPECT_TRUE(Near(blk(Jcx), Kx, kSameFormula));
      EXPECT_TRUE(Near(blk(Jcy), Ky, kSameFormula));
      EXPECT_TRUE(Near(coeffs_part<B, i()>(xi.coeffs()), xp.inverse(&Kx).coeffs(), kSameFormula))
          << "inverse";
      EXPECT_TRUE(Near(blk(Jinv), Kx, kSameFormula));
      EXPECT_TRUE(
          Near(coeffs_part<B, i()>(bt.coeffs()), xp.between(yp, &Kx, &Ky).coeffs(), kSameFormula))
          << "between";
      EXPECT_TRUE(Near(blk(Jbx), Kx, kSameFormula));
      EXPECT_TRUE(Near(blk(Jby), Ky, kSameFormula));
      EXPECT_TRUE(
          Near(coeffs_part<B, i()>(xa.coeffs()), xp.rplus(ap, &Kx, &Ky).coeffs(), kSameFormula))
          << "rplus";
      EXPECT_TRUE(Near(blk(Jpx), Kx, kSameFormula));
      EXPECT_TRUE(Near(blk(Jpa), Ky, kSameFormula));
      const P ybp = xp + bp;
      EXPECT_TRUE(Near(coeffs_part<B, i()>(yb.coeffs()), ybp.coeffs(), kSameFormula));
      EXPECT_TRUE(Near(tangent_part<B, i()>(diff), ybp.rminus(xp, &Kx, &Ky), kSameFormula))
          << "rminus";
      EXPECT_TRUE(Near(blk(Jmx), Kx, kSameFormula));
      EXPECT_TRUE(Near(blk(Jmy), Ky, kSameFormula));

      typename P::PointJacobian Px;
      typename P::PointMatrix Pp;
      EXPECT_TRUE(
          Near(point_part<B, i()>(q), xp.act(point_part<B, i()>(p), &Px, &Pp), kSameFormula))
          << "act";
      EXPECT_TRUE(Near(Jax.template block<pd, d>(po, o), Px, kSameFormula));
      EXPECT_TRUE(Near(Jap.template block<pd, pd>(po, po), Pp, kSameFormula));

      EXPECT_TRUE(Near(blk(Ad), xp.Ad(), kSameFormula)) << "Ad";
      EXPECT_TRUE(Near(blk(ad), P::ad(ap), kSameFormula)) << "ad";
      EXPECT_TRUE(Near(X.template block<md, md>(mo, mo), xp.matrix(), kSameFormula)) << "matrix";
      EXPECT_TRUE(Near(A.template block<md, md>(mo, mo), P::hat(ap), kSameFormula)) << "hat";
    });
  }
}

// The analytic Jacobians against the central-difference right derivative.
TYPED_TEST(BundleTest, JacobiansMatchNumericalDerivatives) {
  using B = TypeParam;
  using T = typename B::Tangent;
  using J = typename B::Jacobian;
  auto urbg = rng_for<B>(3);
  for (int n = 0; n < 20; ++n) {
    const T a = uniform_vector<T>(urbg), b = uniform_vector<T>(urbg);
    const B x = B::exp(a), y = x + b;  // y (-) x = b: inside the principal ball
    const typename B::Point p = uniform_vector<typename B::Point>(urbg, 2.0);
    J Ja, Jb;

    B::exp(a, &Ja);
    EXPECT_TRUE(Near(numerical_jacobian([](const T& v) { return B::exp(v); }, a), Ja, kFd))
        << "exp";
    x.log(&Ja);
    EXPECT_TRUE(Near(numerical_jacobian([](const B& g) { return g.log(); }, x), Ja, kFd)) << "log";
    x.inverse(&Ja);
    EXPECT_TRUE(Near(numerical_jacobian([](const B& g) { return g.inverse(); }, x), Ja, kFd))
        << "inverse";
    x.compose(y, &Ja, &Jb);
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return g * y; }, x), Ja, kFd))
        << "compose d/dx";
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return x * g; }, y), Jb, kFd))
        << "compose d/dy";
    x.between(y, &Ja, &Jb);
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return g.between(y); }, x), Ja, kFd))
        << "between d/dx";
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return x.between(g); }, y), Jb, kFd))
        << "between d/dy";
    x.rplus(b, &Ja, &Jb);
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return g + b; }, x), Ja, kFd))
        << "rplus d/dx";
    EXPECT_TRUE(Near(numerical_jacobian([&](const T& v) { return x + v; }, b), Jb, kFd))
        << "rplus d/da";
    y.rminus(x, &Ja, &Jb);
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return g.rminus(x); }, y), Ja, kFd))
        << "rminus d/dx";
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return y.rminus(g); }, x), Jb, kFd))
        << "rminus d/dy";
    typename B::PointJacobian Jx;
    typename B::PointMatrix Jp;
    x.act(p, &Jx, &Jp);
    EXPECT_TRUE(Near(numerical_jacobian([&](const B& g) { return g.act(p); }, x), Jx, kFd))
        << "act d/dx";
    EXPECT_TRUE(
        Near(numerical_jacobian([&](const typename B::Point& v) { return x.act(v); }, p), Jp, kFd))
        << "act d/dp";
  }
}

TYPED_TEST(BundleTest, PartViewsAliasTheRightMemory) {
  using B = TypeParam;
  auto urbg = rng_for<B>(4);
  B x = B::Random(urbg);
  const B& cx = x;
  std::array<double, B::RepSize> raw{};
  Eigen::Map<typename B::Coeffs>(raw.data()) = x.coeffs();
  Eigen::Map<B> mx(raw.data());
  const Eigen::Map<const B> cmx(static_cast<const double*>(raw.data()));

  for_parts<B>([&](auto i) {
    using P = PartT<B, i()>;
    constexpr int o = kRepOff<B, i()>;
    // writable views on mutable bundles, const views on const ones
    static_assert(std::is_same_v<decltype(x.template get<i()>()), Eigen::Map<P>>);
    static_assert(std::is_same_v<decltype(cx.template get<i()>()), Eigen::Map<const P>>);
    static_assert(std::is_same_v<decltype(mx.template get<i()>()), Eigen::Map<P>>);
    static_assert(std::is_same_v<decltype(cmx.template get<i()>()), Eigen::Map<const P>>);
    EXPECT_EQ(x.template get<i()>().data(), x.data() + o);
    EXPECT_EQ(cx.template get<i()>().data(), x.data() + o);
    EXPECT_EQ(mx.template get<i()>().data(), raw.data() + o);
    EXPECT_EQ(cmx.template get<i()>().data(), raw.data() + o);
    EXPECT_TRUE(Near(cx.template get<i()>().coeffs(), coeffs_part<B, i()>(x.coeffs()), 0.0));
    EXPECT_TRUE(Near(cmx.template get<i()>().coeffs(), coeffs_part<B, i()>(x.coeffs()), 0.0));
  });

  // writing part i through a view changes exactly that segment
  for_parts<B>([&](auto i) {
    using P = PartT<B, i()>;
    const P value = P::Random(urbg);
    const typename B::Coeffs before = x.coeffs();
    x.template get<i()>() = value;
    typename B::Coeffs expected = before;
    expected.template segment<P::RepSize>(kRepOff<B, i()>) = value.coeffs();
    EXPECT_TRUE(Near(x.coeffs(), expected, 0.0)) << "owning bundle, part " << i();
    EXPECT_TRUE(Near(group_part<B, i()>(x).coeffs(), value.coeffs(), 0.0));

    const typename B::Coeffs raw_before = Eigen::Map<const typename B::Coeffs>(raw.data());
    mx.template get<i()>() *= value;  // through a view of a view of raw memory
    typename B::Coeffs raw_expected = raw_before;
    raw_expected.template segment<P::RepSize>(kRepOff<B, i()>) =
        (group_part<B, i()>(B::from_coeffs_unchecked(raw_before)) * value).coeffs();
    EXPECT_TRUE(Near(Eigen::Map<const typename B::Coeffs>(raw.data()), raw_expected, 0.0))
        << "mapped bundle, part " << i();
  });
}

TEST(BundleParts, SE3TranslationThroughPartView) {
  PoseVel x = PoseVel::Identity();
  x.get<0>().translation() = Eigen::Vector3d(1, 2, 3);
  x.get<1>().vector() = Eigen::Vector3d(4, 5, 6);
  Eigen::Matrix<double, 10, 1> expected;
  expected << 1, 2, 3, 0, 0, 0, 1, 4, 5, 6;
  EXPECT_TRUE(Near(x.coeffs(), expected, 0.0));
}

TYPED_TEST(BundleTest, FromParts) {
  using B = TypeParam;
  auto urbg = rng_for<B>(5);
  const B x = B::Random(urbg);
  // from owning parts
  const B y = [&]<std::size_t... I>(std::index_sequence<I...>) {
    return B::from_parts(group_part<B, I>(x)...);
  }
  (std::make_index_sequence<PartsOf<B>::count>{});
  EXPECT_TRUE(Near(y.coeffs(), x.coeffs(), 0.0));
  // from part views (Maps) of another bundle
  const B z = [&]<std::size_t... I>(std::index_sequence<I...>) {
    return B::from_parts(x.template get<I>()...);
  }
  (std::make_index_sequence<PartsOf<B>::count>{});
  EXPECT_TRUE(Near(z.coeffs(), x.coeffs(), 0.0));
  for_parts<B>([&](auto i) {
    EXPECT_TRUE(Near(y.template get<i()>().coeffs(), group_part<B, i()>(x).coeffs(), 0.0));
  });
}

TEST(BundleParts, FromPartsOrder) {
  const SO3d r = SO3d::exp(Eigen::Vector3d(0.1, 0.2, 0.3));
  const S3d q = S3d::exp(Eigen::Vector3d(-0.3, 0.5, 0.1));
  const SE2d m = SE2d::from_xy_theta(1, 2, 0.4);
  const R2d v = R2d::from_vector(Eigen::Vector2d(7, 8));
  const Mixed b = Mixed::from_parts(r, q, m, v);
  Eigen::Matrix<double, 19, 1> expected;
  expected << r.coeffs(), q.coeffs(), m.coeffs(), v.coeffs();
  EXPECT_TRUE(Near(b.coeffs(), expected, 0.0));
}

TYPED_TEST(BundleTest, CastToFloat) {
  using B = TypeParam;
  auto urbg = rng_for<B>(6);
  const B x = B::Random(urbg);
  const auto xf = x.template cast<float>();
  using Bf = std::remove_cvref_t<decltype(xf)>;
  static_assert(std::is_same_v<typename Bf::Scalar, float>);
  static_assert(Bf::Dof == B::Dof && Bf::RepSize == B::RepSize);
  // Compared in float: each coefficient is rounded once, so the results are identical.  (Not
  // through a cast back to double: GCC 12.2 at -O3 folds the float -> double widening of a
  // value it has just narrowed from double, see the report.)
  const Eigen::Matrix<float, B::RepSize, 1> expected = x.coeffs().template cast<float>();
  EXPECT_TRUE((xf.coeffs().array() == expected.array()).all());
  for_parts<B>([&](auto i) {
    using Pf = decltype(group_part<B, i()>(x).template cast<float>());
    static_assert(std::is_same_v<decltype(xf.template get<i()>()), Eigen::Map<const Pf>>);
    const Pf part = group_part<B, i()>(x).template cast<float>();
    EXPECT_TRUE((xf.template get<i()>().coeffs().array() == part.coeffs().array()).all());
    // the float bundle works part by part: its log is the float part's log (same formulas;
    // 1e-6, about 8 float eps, allows only for a different evaluation order)
    EXPECT_TRUE(Near(tangent_part<Bf, i()>(xf.log()), part.log(), 1e-6));
  });
}

TEST(BundleParts, IsApproxIsPartwise) {
  // SE3 identifies q and -q, S3 does not: the bundle must follow each part's rule
  PoseVel x = PoseVel::Random();
  PoseVel y = x;
  y.get<0>().coeffs().tail<4>() *= -1.0;
  EXPECT_TRUE(y.isApprox(x)) << "the same pose with the other quaternion sign";
  Mixed m = Mixed::Random();
  Mixed n = m;
  n.get<1>().coeffs() *= -1.0;
  EXPECT_FALSE(n.isApprox(m)) << "q and -q are different elements of S3";
  n = m;
  n.get<3>().coeffs()(0) += 1e-3;
  EXPECT_FALSE(n.isApprox(m));
  EXPECT_TRUE(m.isApprox(m, 0.0));
}

TEST(BundleParts, NormalizeIsPartwise) {
  Mixed m = Mixed::Random();
  const Mixed ref = m;
  m.get<1>().coeffs() *= 1.01;
  m.get<2>().coeffs().tail<2>() *= 0.99;
  m.get<3>().coeffs() *= 3.0;  // a vector: normalize leaves it alone
  const Eigen::Vector2d v = m.get<3>().coeffs();
  m.normalize();
  // the unit-norm parts are divided back by their norm (a few eps)
  EXPECT_TRUE(Near(m.get<1>().coeffs(), ref.get<1>().coeffs(), 1e-15));
  EXPECT_TRUE(Near(m.get<2>().coeffs(), ref.get<2>().coeffs(), 1e-15));
  EXPECT_TRUE(Near(m.get<3>().coeffs(), v, 0.0));
  // a rotation matrix is projected to the nearest rotation (SVD: ~10 eps)
  EXPECT_TRUE(Near(m.get<0>().coeffs(), ref.get<0>().coeffs(), 1e-14));
}

}  // namespace test_bundle

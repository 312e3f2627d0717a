// Eigen::Map<G> and Eigen::Map<const G>: views of raw memory (a Ceres parameter block) as group
// elements.  A view must read the same element as the owning type, write through to the
// memory (and only to its RepSize scalars), give bit-identical results for every const
// operation (it runs the same kernel formulas on the same numbers), copy into an owning
// element, run generic code written on LieGroupBase<D>, and use the documented layout.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <type_traits>

#include "liekit/liekit.hpp"
#include "test_kit.hpp"

namespace test_map {

using namespace liekit;  // the group aliases (SE3d, ...) read as in user code

// ---- local helpers ------------------------------------------------------------------------

// Bitwise equality of two double matrices (same shape, same bits in every entry).
template <class A, class B>
::testing::AssertionResult BitEqual(const Eigen::MatrixBase<A>& a_in,
                                    const Eigen::MatrixBase<B>& b_in) {
  const auto a = a_in.eval();
  const auto b = b_in.eval();
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shapes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      if (std::bit_cast<std::uint64_t>(double(a(i, j))) !=
          std::bit_cast<std::uint64_t>(double(b(i, j)))) {
        Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", ";\n", "[", "]");
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << ") differs: " << a(i, j) << " vs " << b(i, j)
               << "\n"
               << a.format(fmt) << "\nvs\n"
               << b.format(fmt);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// ||a - b|| <= tol ||b||, for the layout checks against independently computed values.
template <class A, class B>
::testing::AssertionResult RelNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                   double tol) {
  const double e = (a - b).norm(), n = b.norm();
  if (e <= tol * n) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "|a - b| = " << e << " > " << tol << " |b| = " << tol * n
                                       << "\na = " << a.transpose() << "\nb = " << b.transpose();
}

// A raw block of RepSize scalars with one sentinel on each side, so that a view writing
// outside its RepSize scalars is caught.  The view starts at data() = storage + 1, which is
// not 16-byte aligned when storage is (views must not assume alignment).
template <class G>
struct Raw {
  static constexpr double kSentinel = -12345.678;
  alignas(16) std::array<double, G::RepSize + 2> storage;

  explicit Raw(const typename G::Coeffs& c) {
    storage.fill(kSentinel);
    for (int i = 0; i < G::RepSize; ++i) storage[static_cast<std::size_t>(i) + 1] = c(i);
  }
  double* data() { return storage.data() + 1; }
  const double* data() const { return storage.data() + 1; }
  typename G::Coeffs coeffs() const { return Eigen::Map<const typename G::Coeffs>(data()); }
  bool sentinels_intact() const {
    return storage.front() == kSentinel && storage.back() == kSentinel;
  }
};

template <class G>
std::mt19937_64 rng_for(std::uint64_t salt) {
  return std::mt19937_64(0x6d61702d74657374ULL ^ (salt * 0x9e3779b97f4a7c15ULL) ^
                         static_cast<std::uint64_t>(G::RepSize * 131 + G::Dof));
}

// A tangent vector with every component uniform in [-1, 1].
template <class G, class Urbg>
typename G::Tangent random_tangent(Urbg& urbg) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  typename G::Tangent a;
  for (int i = 0; i < G::Dof; ++i) a(i) = u(urbg);
  return a;
}
template <class G, class Urbg>
typename G::Point random_point(Urbg& urbg) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  typename G::Point p;
  for (int i = 0; i < G::PointDim; ++i) p(i) = u(urbg);
  return p;
}

// normalize() leaves a group without a rotation (a vector space) untouched.
template <class G>
constexpr bool kNormalizeIsNoop = !is_bundle_v<G> && G::Kernel::rotation.size == 0;

// ---- typed tests over every group -----------------------------------------------------------

template <class G>
class MapTest : public ::testing::Test {};
// Every group over double (the sanitizer build's shorter list: see test_kit.hpp).
TYPED_TEST_SUITE(MapTest, liekit_test::DoubleGroups, liekit_test::GroupNames);

TYPED_TEST(MapTest, StaticProperties) {
  using G = TypeParam;
  using M = Eigen::Map<G>;
  using CM = Eigen::Map<const G>;
  static_assert(liekit::LieGroupType<M> && liekit::LieGroupType<CM>);
  static_assert(liekit::SameGroup<M, G> && liekit::SameGroup<CM, G>);
  static_assert(std::is_same_v<typename M::Group, G> && std::is_same_v<typename CM::Group, G>);
  static_assert(M::Dof == G::Dof && M::RepSize == G::RepSize && CM::RepSize == G::RepSize);
  // a const view hands out const memory only and cannot be assigned to
  static_assert(std::is_same_v<decltype(std::declval<CM&>().data()), const double*>);
  static_assert(std::is_same_v<decltype(std::declval<M&>().data()), double*>);
  static_assert(!std::is_assignable_v<CM&, const G&>);
  static_assert(!std::is_assignable_v<CM&, const CM&>);
  static_assert(std::is_assignable_v<M&, const G&>);
  static_assert(std::is_assignable_v<M&, const CM&>);
  // views are built from a pointer explicitly, never implicitly, and never mutable from const
  static_assert(!std::is_convertible_v<double*, M>);
  static_assert(!std::is_convertible_v<const double*, CM>);
  static_assert(!std::is_constructible_v<M, const double*>);
  // owning elements are built from views implicitly (copying)
  static_assert(std::is_convertible_v<const M&, G> && std::is_convertible_v<const CM&, G>);
  SUCCEED();
}

TYPED_TEST(MapTest, ReadsTheSameElement) {
  using G = TypeParam;
  auto urbg = rng_for<G>(1);
  for (int n = 0; n < 20; ++n) {
    const G g = G::Random(urbg);
    Raw<G> raw(g.coeffs());
    Eigen::Map<G> m(raw.data());
    const Eigen::Map<const G> cm(static_cast<const double*>(raw.data()));
    EXPECT_EQ(m.data(), raw.data()) << "a view, not a copy";
    EXPECT_EQ(cm.data(), raw.data());
    EXPECT_TRUE(BitEqual(m.coeffs(), g.coeffs()));
    EXPECT_TRUE(BitEqual(cm.coeffs(), g.coeffs()));
    EXPECT_TRUE(m.isApprox(g, 0.0) && cm.isApprox(g, 0.0) && g.isApprox(cm, 0.0));
    // a copy of a view is a view of the same memory
    Eigen::Map<G> m2(m);
    EXPECT_EQ(m2.data(), raw.data());
    const Eigen::Map<const G> cm2(cm);
    EXPECT_EQ(cm2.data(), raw.data());
  }
}

TYPED_TEST(MapTest, WritesGoToMemory) {
  using G = TypeParam;
  auto urbg = rng_for<G>(2);
  for (int n = 0; n < 20; ++n) {
    const G g = G::Random(urbg), y = G::Random(urbg), z = G::Random(urbg);
    const typename G::Tangent a = random_tangent<G>(urbg);
    Raw<G> raw(g.coeffs());
    Eigen::Map<G> m(raw.data());

    // assignment from an owning element writes the memory; the view keeps its pointer
    Eigen::Map<G>& r1 = (m = y);
    EXPECT_EQ(&r1, &m);
    EXPECT_EQ(m.data(), raw.data());
    EXPECT_TRUE(BitEqual(raw.coeffs(), y.coeffs()));

    // operator*= composes in place, exactly as the owning operator*
    Eigen::Map<G>& r2 = (m *= z);
    EXPECT_EQ(&r2, &m);
    EXPECT_TRUE(BitEqual(raw.coeffs(), (y * z).coeffs()));

    // operator+= is x exp(a) in place
    const G before = G(m);
    Eigen::Map<G>& r3 = (m += a);
    EXPECT_EQ(&r3, &m);
    EXPECT_TRUE(BitEqual(raw.coeffs(), (before + a).coeffs()));
    EXPECT_TRUE(BitEqual(raw.coeffs(), before.rplus(a).coeffs()));

    // Map = Map copies the coefficients (deep), it does not rebind the view
    Raw<G> other(z.coeffs());
    Eigen::Map<G> mo(other.data());
    m = mo;
    EXPECT_EQ(m.data(), raw.data());
    EXPECT_TRUE(BitEqual(raw.coeffs(), z.coeffs()));
    const Eigen::Map<const G> co(static_cast<const double*>(other.data()));
    m = g;
    m = co;  // from a const view
    EXPECT_TRUE(BitEqual(raw.coeffs(), z.coeffs()));

    // an owning element assigned from a view copies it
    G w;
    w = m;
    EXPECT_TRUE(BitEqual(w.coeffs(), z.coeffs()));

    EXPECT_TRUE(raw.sentinels_intact()) << "a write went past the RepSize scalars";
    EXPECT_TRUE(other.sentinels_intact());
  }
}

TYPED_TEST(MapTest, NormalizeWritesMemory) {
  using G = TypeParam;
  auto urbg = rng_for<G>(3);
  std::uniform_real_distribution<double> noise(-1e-3, 1e-3);
  for (int n = 0; n < 20; ++n) {
    typename G::Coeffs c = G::Random(urbg).coeffs();
    for (int i = 0; i < G::RepSize; ++i) c(i) *= 1.0 + noise(urbg);  // off the group
    Raw<G> raw(c);
    Eigen::Map<G> m(raw.data());
    const G reference = G::from_coeffs_unchecked(c).normalized();
    Eigen::Map<G>& r = m.normalize();
    EXPECT_EQ(&r, &m);
    EXPECT_TRUE(BitEqual(raw.coeffs(), reference.coeffs()));
    if constexpr (kNormalizeIsNoop<G>) {
      EXPECT_TRUE(BitEqual(raw.coeffs(), c));
    } else {
      EXPECT_FALSE(BitEqual(raw.coeffs(), c)) << "normalize did not change the memory";
    }
    // normalized() through a const view returns a new element and leaves the memory alone
    Raw<G> raw2(c);
    const Eigen::Map<const G> cm(static_cast<const double*>(raw2.data()));
    EXPECT_TRUE(BitEqual(cm.normalized().coeffs(), reference.coeffs()));
    EXPECT_TRUE(BitEqual(raw2.coeffs(), c));
    EXPECT_TRUE(raw.sentinels_intact() && raw2.sentinels_intact());
  }
}

// Every const operation through a const view equals the owning type's, bit for bit: the
// kernels run the same formulas on the same numbers.
TYPED_TEST(MapTest, ConstViewOperationsAreBitIdentical) {
  using G = TypeParam;
  using Jacobian = typename G::Jacobian;
  using PointJacobian = typename G::PointJacobian;
  using PointMatrix = typename G::PointMatrix;
  auto urbg = rng_for<G>(4);
  for (int n = 0; n < 50; ++n) {
    const G x = G::Random(urbg), y = G::Random(urbg);
    const typename G::Tangent a = random_tangent<G>(urbg);
    const typename G::Point p = random_point<G>(urbg);
    const Raw<G> rx(x.coeffs()), ry(y.coeffs());
    const Eigen::Map<const G> mx(rx.data()), my(ry.data());
    Raw<G> ryw(y.coeffs());
    const Eigen::Map<G> myw(ryw.data());  // a mutable view used through a const reference

    {  // log
      Jacobian J1, J2;
      EXPECT_TRUE(BitEqual(mx.log(&J1), x.log(&J2)));
      EXPECT_TRUE(BitEqual(J1, J2));
      EXPECT_TRUE(BitEqual(mx.log(), x.log()));
    }
    {  // inverse
      Jacobian J1, J2;
      EXPECT_TRUE(BitEqual(mx.inverse(&J1).coeffs(), x.inverse(&J2).coeffs()));
      EXPECT_TRUE(BitEqual(J1, J2));
    }
    {  // compose with an owning element, a const view and a mutable view, on either side
      Jacobian Jx1, Jy1, Jx2, Jy2;
      const G ref = x.compose(y, &Jx2, &Jy2);
      EXPECT_TRUE(BitEqual(mx.compose(y, &Jx1, &Jy1).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jy1, Jy2));
      EXPECT_TRUE(BitEqual(mx.compose(my, &Jx1, &Jy1).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(x.compose(my, &Jx1).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(mx.compose(myw).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual((mx * my).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual((x * my).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual((mx * y).coeffs(), ref.coeffs()));
      EXPECT_TRUE(BitEqual((myw * mx).coeffs(), (y * x).coeffs()));
    }
    {  // between
      Jacobian Jx1, Jy1, Jx2, Jy2;
      EXPECT_TRUE(BitEqual(mx.between(my, &Jx1, &Jy1).coeffs(), x.between(y, &Jx2, &Jy2).coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jy1, Jy2));
    }
    {  // act
      PointJacobian Jx1, Jx2;
      PointMatrix Jp1, Jp2;
      EXPECT_TRUE(BitEqual(mx.act(p, &Jx1, &Jp1), x.act(p, &Jx2, &Jp2)));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jp1, Jp2));
      EXPECT_TRUE(BitEqual(mx.act(p), x.act(p)));
      EXPECT_TRUE(BitEqual(mx * p, x * p));
    }
    // Ad and matrix
    EXPECT_TRUE(BitEqual(mx.Ad(), x.Ad()));
    EXPECT_TRUE(BitEqual(mx.matrix(), x.matrix()));
    {  // rminus / lminus with both Jacobians, against owning and view arguments
      Jacobian Jx1, Jy1, Jx2, Jy2;
      const typename G::Tangent ref = x.rminus(y, &Jx2, &Jy2);
      EXPECT_TRUE(BitEqual(mx.rminus(my, &Jx1, &Jy1), ref));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jy1, Jy2));
      EXPECT_TRUE(BitEqual(mx.rminus(y, &Jx1, &Jy1), ref));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jy1, Jy2));
      EXPECT_TRUE(BitEqual(mx - my, ref));
      EXPECT_TRUE(BitEqual(x - my, ref));
      EXPECT_TRUE(BitEqual(mx.lminus(my, &Jx1, &Jy1), x.lminus(y, &Jx2, &Jy2)));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Jy1, Jy2));
    }
    {  // rplus / lplus with Jacobians
      Jacobian Jx1, Ja1, Jx2, Ja2;
      EXPECT_TRUE(BitEqual(mx.rplus(a, &Jx1, &Ja1).coeffs(), x.rplus(a, &Jx2, &Ja2).coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Ja1, Ja2));
      EXPECT_TRUE(BitEqual((mx + a).coeffs(), (x + a).coeffs()));
      EXPECT_TRUE(BitEqual(mx.lplus(a, &Jx1, &Ja1).coeffs(), x.lplus(a, &Jx2, &Ja2).coeffs()));
      EXPECT_TRUE(BitEqual(Jx1, Jx2));
      EXPECT_TRUE(BitEqual(Ja1, Ja2));
    }
    // interpolation, comparison, casting
    EXPECT_TRUE(BitEqual(mx.interpolate(my, 0.3).coeffs(), x.interpolate(y, 0.3).coeffs()));
    EXPECT_EQ(mx.isApprox(my), x.isApprox(y));
    EXPECT_TRUE(mx.isApprox(x, 0.0));
    {  // compared in float (a widening back to double is folded away by GCC 12 at -O3)
      const auto cf = mx.template cast<float>(), xf = x.template cast<float>();
      EXPECT_TRUE((cf.coeffs().array() == xf.coeffs().array()).all());
    }
    EXPECT_TRUE(rx.sentinels_intact() && ry.sentinels_intact());
    // nothing above wrote to the const memory
    EXPECT_TRUE(BitEqual(rx.coeffs(), x.coeffs()));
    EXPECT_TRUE(BitEqual(ry.coeffs(), y.coeffs()));
  }
}

TYPED_TEST(MapTest, OwningFromViewCopies) {
  using G = TypeParam;
  auto urbg = rng_for<G>(5);
  const G g = G::Random(urbg), other = G::Random(urbg);
  Raw<G> raw(g.coeffs());
  Eigen::Map<G> m(raw.data());
  const Eigen::Map<const G> cm(static_cast<const double*>(raw.data()));
  G from_map(m);
  G from_const(cm);
  const G implicit = cm;  // the converting constructor is implicit
  EXPECT_NE(from_map.data(), raw.data());
  EXPECT_TRUE(BitEqual(from_map.coeffs(), g.coeffs()));
  EXPECT_TRUE(BitEqual(from_const.coeffs(), g.coeffs()));
  EXPECT_TRUE(BitEqual(implicit.coeffs(), g.coeffs()));
  // changing the memory afterwards does not reach the copies
  m = other;
  EXPECT_TRUE(BitEqual(cm.coeffs(), other.coeffs()));
  EXPECT_TRUE(BitEqual(from_map.coeffs(), g.coeffs()));
  EXPECT_TRUE(BitEqual(from_const.coeffs(), g.coeffs()));
  EXPECT_TRUE(BitEqual(implicit.coeffs(), g.coeffs()));
  // and changing a copy does not reach the memory
  from_map *= other;
  EXPECT_TRUE(BitEqual(raw.coeffs(), other.coeffs()));
}

// Generic code written once against LieGroupBase runs on owning elements and on views.
struct Summary {
  Eigen::VectorXd log, log_jacobian, inverse, square, ad, action, difference;
};

template <class D>
Summary summarize(const liekit::LieGroupBase<D>& x, const typename D::Point& p) {
  using Base = liekit::LieGroupBase<D>;
  // NaN until log writes it (checked by the caller)
  typename Base::Jacobian J =
      Base::Jacobian::Constant(std::numeric_limits<typename Base::Scalar>::quiet_NaN());
  Summary s;
  s.log = x.log(&J);
  s.log_jacobian = J.reshaped();
  s.inverse = x.inverse().coeffs();
  s.square = (x * x).coeffs();
  s.ad = x.Ad().reshaped();
  s.action = x.act(p);
  s.difference = x.rminus(Base::Identity());
  return s;
}

// A generic mutating algorithm: one retraction step followed by a projection.
template <class D>
void step(liekit::LieGroupBase<D>& x, const typename liekit::LieGroupBase<D>::Tangent& a) {
  x += a;
  x.normalize();
}

TYPED_TEST(MapTest, GenericFunctionsAgree) {
  using G = TypeParam;
  auto urbg = rng_for<G>(6);
  for (int n = 0; n < 20; ++n) {
    const G g = G::Random(urbg);
    const typename G::Point p = random_point<G>(urbg);
    const typename G::Tangent a = random_tangent<G>(urbg);
    Raw<G> raw(g.coeffs());
    Eigen::Map<G> m(raw.data());
    const Eigen::Map<const G> cm(static_cast<const double*>(raw.data()));
    const Summary so = summarize(g, p), sm = summarize(m, p), sc = summarize(cm, p);
    EXPECT_TRUE(so.log_jacobian.allFinite()) << "log wrote its Jacobian";
    for (const Summary* s : {&sm, &sc}) {
      EXPECT_TRUE(BitEqual(s->log, so.log));
      EXPECT_TRUE(BitEqual(s->log_jacobian, so.log_jacobian));
      EXPECT_TRUE(BitEqual(s->inverse, so.inverse));
      EXPECT_TRUE(BitEqual(s->square, so.square));
      EXPECT_TRUE(BitEqual(s->ad, so.ad));
      EXPECT_TRUE(BitEqual(s->action, so.action));
      EXPECT_TRUE(BitEqual(s->difference, so.difference));
    }
    G owned = g;
    step(owned, a);
    step(m, a);
    EXPECT_TRUE(BitEqual(raw.coeffs(), owned.coeffs()));
    EXPECT_TRUE(raw.sentinels_intact());
  }
}

// ---- documented storage layouts -----------------------------------------------------------
// Values built independently (Eigen quaternions, std::cos/sin) agree with liekit's own
// formulas to a few roundings: 1e-15 relative (~4.5 eps) is the tolerance of these checks.
constexpr double kTheta = 0.7;
constexpr double kFewEps = 1e-15;

TEST(MapLayout, SE3IsTranslationThenQuaternionXyzw) {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(kTheta, Eigen::Vector3d(1, -2, 0.5).normalized()));
  const Eigen::Vector3d t(0.25, -1.5, 3.0);
  const std::array<double, 7> raw = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  const Eigen::Map<const SE3d> m(raw.data());
  EXPECT_TRUE(BitEqual(m.translation(), t));
  EXPECT_TRUE(BitEqual(m.quaternion().coeffs(), q.coeffs()));
  EXPECT_TRUE(BitEqual(m.s3().coeffs(), q.coeffs()));
  // the element is p -> R p + t with R the rotation of the quaternion
  const Eigen::Vector3d p(0.3, 0.2, -0.9);
  EXPECT_TRUE(RelNear(m.act(p), (q * p + t).eval(), kFewEps));
  EXPECT_TRUE(RelNear(m.rotation_matrix(), q.toRotationMatrix(), kFewEps));
  EXPECT_TRUE(RelNear(m.log().tail<3>(), (kTheta * Eigen::Vector3d(1, -2, 0.5).normalized()).eval(),
                      kFewEps))
      << "the rotation vector is the tail of the tangent";
  // the factories write the same layout
  const SE3d g = SE3d::from_parts(S3d::from_quaternion(q), t);
  EXPECT_TRUE(RelNear(g.coeffs(), Eigen::Map<const Eigen::Matrix<double, 7, 1>>(raw.data()),
                      kFewEps));  // from_quaternion renormalizes
  const SE3d g2 = SE3d::from_xyz_qxyzw(t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  EXPECT_TRUE(RelNear(g2.coeffs(), g.coeffs(), kFewEps));
}

TEST(MapLayout, SE2IsTranslationThenComplex) {
  const std::array<double, 4> raw = {0.5, -2.0, std::cos(kTheta), std::sin(kTheta)};
  const Eigen::Map<const SE2d> m(raw.data());
  EXPECT_TRUE(BitEqual(m.translation(), Eigen::Vector2d(0.5, -2.0)));
  EXPECT_NEAR(m.angle(), kTheta, kFewEps * kTheta);
  EXPECT_NEAR(m.log()(2), kTheta, kFewEps * kTheta) << "the tangent is (vx, vy, w)";
  const Eigen::Vector2d expected(0.5 + std::cos(kTheta), -2.0 + std::sin(kTheta));
  EXPECT_TRUE(RelNear(m.act(Eigen::Vector2d(1.0, 0.0)), expected, kFewEps));
  const SE2d g = SE2d::from_xy_theta(0.5, -2.0, kTheta);
  EXPECT_TRUE(RelNear(g.coeffs(), Eigen::Map<const Eigen::Vector4d>(raw.data()), kFewEps));
}

TEST(MapLayout, S3IsEigenQuaternionCoeffs) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.9, -0.4).normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(kTheta, axis));
  // Eigen's own storage order is (x, y, z, w): a view over q.coeffs().data() is that element
  const Eigen::Map<const S3d> m(q.coeffs().data());
  EXPECT_EQ(m.x(), q.x());
  EXPECT_EQ(m.y(), q.y());
  EXPECT_EQ(m.z(), q.z());
  EXPECT_EQ(m.w(), q.w());
  EXPECT_TRUE(BitEqual(m.quaternion().coeffs(), q.coeffs()));
  EXPECT_TRUE(RelNear(m.rotation_matrix(), q.toRotationMatrix(), kFewEps));
  EXPECT_TRUE(RelNear(m.log(), (kTheta * axis).eval(), kFewEps));
  EXPECT_TRUE(RelNear(S3d::from_quaternion(q).coeffs(), q.coeffs(), kFewEps));
  // writing through a view over an Eigen quaternion's storage changes the quaternion
  Eigen::Quaterniond target = Eigen::Quaterniond::Identity();
  Eigen::Map<S3d> w(target.coeffs().data());
  w = S3d::exp(kTheta * axis);
  EXPECT_TRUE(RelNear(target.coeffs(), q.coeffs(), kFewEps));
}

TEST(MapLayout, SO3IsColumnMajorMatrix) {
  // a quarter turn about z, R e_x = e_y and R e_y = -e_x, stored column by column
  const std::array<double, 9> raw = {0, 1, 0, -1, 0, 0, 0, 0, 1};
  const Eigen::Map<const SO3d> m(raw.data());
  EXPECT_TRUE(BitEqual(m.act(Eigen::Vector3d::UnitX()), Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(BitEqual(m.act(Eigen::Vector3d::UnitY()), Eigen::Vector3d(-1, 0, 0)));
  // the angle is +pi/2 about +z (a row-major reading would give -pi/2)
  EXPECT_TRUE(RelNear(m.log(), Eigen::Vector3d(0, 0, std::numbers::pi / 2), kFewEps));
  // coeffs(r + 3 c) = R(r, c) for any element
  const SO3d g = SO3d::exp(Eigen::Vector3d(0.3, -0.2, 0.5));
  const Eigen::Matrix3d R = g.matrix();
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) EXPECT_EQ(g.coeffs()(r + 3 * c), R(r, c));
  }
  EXPECT_EQ(g.rotation_matrix().data(), g.data()) << "rotation_matrix() views the storage";
}

TEST(MapLayout, SO2IsColumnMajorMatrix) {
  const double c = std::cos(kTheta), s = std::sin(kTheta);
  const std::array<double, 4> raw = {c, s, -s, c};
  const Eigen::Map<const SO2d> m(raw.data());
  EXPECT_NEAR(m.angle(), kTheta, kFewEps * kTheta);
  EXPECT_TRUE(BitEqual(m.act(Eigen::Vector2d::UnitX()), Eigen::Vector2d(c, s)));
  EXPECT_TRUE(BitEqual(m.act(Eigen::Vector2d::UnitY()), Eigen::Vector2d(-s, c)));
  EXPECT_TRUE(BitEqual(m.rotation_matrix(), m.matrix()));
  EXPECT_EQ(m.matrix()(0, 1), -s);
  const SO2d g = SO2d::from_angle(kTheta);
  EXPECT_TRUE(RelNear(g.coeffs(), Eigen::Map<const Eigen::Vector4d>(raw.data()), kFewEps));
}

TEST(MapLayout, U1IsRealThenImaginary) {
  const std::array<double, 2> raw = {std::cos(kTheta), std::sin(kTheta)};
  const Eigen::Map<const U1d> m(raw.data());
  EXPECT_EQ(m.real(), raw[0]);
  EXPECT_EQ(m.imag(), raw[1]);
  EXPECT_NEAR(m.angle(), kTheta, kFewEps * kTheta);
  const U1d g = U1d::from_angle(kTheta);
  EXPECT_TRUE(RelNear(g.coeffs(), Eigen::Map<const Eigen::Vector2d>(raw.data()), kFewEps));
}

TEST(MapLayout, BundleIsPartsInOrder) {
  using B = Bundle<SE3d, R3d>;
  const SE3d pose = SE3d::exp((Eigen::Matrix<double, 6, 1>() << 1, 2, 3, 0.1, 0.2, 0.3).finished());
  const R3d vel = R3d::from_vector(Eigen::Vector3d(-4, 5, -6));
  std::array<double, 10> raw{};
  Eigen::Map<Eigen::Matrix<double, 7, 1>>(raw.data()) = pose.coeffs();
  Eigen::Map<Eigen::Vector3d>(raw.data() + 7) = vel.coeffs();
  const Eigen::Map<const B> m(raw.data());
  EXPECT_TRUE(BitEqual(m.get<0>().coeffs(), pose.coeffs()));
  EXPECT_TRUE(BitEqual(m.get<1>().coeffs(), vel.coeffs()));
  EXPECT_EQ(m.get<1>().data(), raw.data() + 7);
}

// ---- writable accessors through a view -------------------------------------------------

TEST(MapAccessors, SE3TranslationWritesMemory) {
  const SE3d g = SE3d::Random();
  Raw<SE3d> raw(g.coeffs());
  Eigen::Map<SE3d> m(raw.data());
  m.translation() = Eigen::Vector3d(1.5, -2.5, 3.5);
  EXPECT_EQ(raw.data()[0], 1.5);
  EXPECT_EQ(raw.data()[1], -2.5);
  EXPECT_EQ(raw.data()[2], 3.5);
  m.translation().z() += 1.0;
  EXPECT_EQ(raw.data()[2], 4.5);
  // the rotation is untouched
  EXPECT_TRUE(BitEqual(raw.coeffs().tail<4>(), g.coeffs().tail<4>()));
  EXPECT_TRUE(raw.sentinels_intact());
  // and the view reads back what was written
  EXPECT_TRUE(BitEqual(m.translation(), Eigen::Vector3d(1.5, -2.5, 4.5)));
}

TEST(MapAccessors, SE2TranslationAndRnVectorWriteMemory) {
  const SE2d g = SE2d::Random();
  Raw<SE2d> raw(g.coeffs());
  Eigen::Map<SE2d> m(raw.data());
  m.translation() = Eigen::Vector2d(7.0, -8.0);
  EXPECT_EQ(raw.data()[0], 7.0);
  EXPECT_EQ(raw.data()[1], -8.0);
  EXPECT_TRUE(BitEqual(raw.coeffs().tail<2>(), g.coeffs().tail<2>()));

  Raw<R3d> rv(Eigen::Vector3d(1, 2, 3));
  Eigen::Map<R3d> v(rv.data());
  v.vector()(1) = -9.0;
  EXPECT_EQ(rv.data()[1], -9.0);
  EXPECT_TRUE(raw.sentinels_intact() && rv.sentinels_intact());
}

}  // namespace test_map

// Conversions and checked factories: S3 <-> SO3, SO2 <-> U1, SE2 / SE3 parts, from_two_vectors,
// from_matrix / project, quaternion orders, Eigen interop.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <limits>
#include <stdexcept>

#include "test_kit.hpp"

namespace test_conversions {

using namespace liekit_test;
using liekit::S3d;
using liekit::SO3d;

template <class S>
class Conversions : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(Conversions, Scalars);

TYPED_TEST(Conversions, S3AndSO3) {
  using S = TypeParam;
  using S3 = liekit::S3<S>;
  using SO3 = liekit::SO3<S>;
  const double tol = Tol<S>::identity;
  for (const S3& q : group_samples<S3>(500, 51)) {
    const SO3 R = SO3::from_s3(q);
    // both represent the same rotation: the same action and the same Ad
    EXPECT_TRUE(MatrixNear(R.matrix(), q.rotation_matrix(), tol));
    EXPECT_TRUE(MatrixNear(R.Ad(), q.Ad(), tol));
    // -q is the same rotation
    const S3 mq = S3::from_coeffs_unchecked(-q.coeffs());
    EXPECT_TRUE(MatrixNear(SO3::from_s3(mq).matrix(), R.matrix(), tol));
    // to_s3 returns the representative with w >= 0
    const S3 back = R.to_s3();
    EXPECT_GE(back.w(), S(0));
    const S3& same = q.w() >= S(0) ? q : mq;
    EXPECT_TRUE(MatrixNear(back.coeffs(), same.coeffs(), tol));
    EXPECT_TRUE(MatrixNear(R.quaternion().coeffs(), same.coeffs(), tol));
    // the map S3 -> SO3 is a homomorphism and commutes with exp for |a| < pi
    const auto a = q.log();
    if (a.norm() < S(kPi - 1e-3)) {
      EXPECT_TRUE(MatrixNear(R.log(), a, tol)) << "log agrees below pi";
    }
  }
}

TYPED_TEST(Conversions, SO2AndU1) {
  using S = TypeParam;
  using U1 = liekit::U1<S>;
  using SO2 = liekit::SO2<S>;
  const double tol = Tol<S>::identity;
  for (const U1& z : group_samples<U1>(500, 52)) {
    const SO2 R = SO2::from_u1(z);
    EXPECT_TRUE(MatrixNear(R.matrix(), z.matrix(), tol));
    EXPECT_TRUE(MatrixNear(R.to_u1().coeffs(), z.coeffs(), 0.0));
    EXPECT_NEAR(static_cast<double>(R.angle()), static_cast<double>(z.angle()), tol);
    EXPECT_NEAR(static_cast<double>(z.angle()), std::atan2(double(z.imag()), double(z.real())),
                tol);
    EXPECT_TRUE(MatrixNear(R.rotation2d().toRotationMatrix(), R.matrix(), tol));
    EXPECT_TRUE(MatrixNear(U1::from_rotation2d(z.rotation2d()).coeffs(), z.coeffs(), tol));
  }
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([] { U1::from_complex(S(0), S(0)); },
                                                  {"U1::from_complex", "is zero"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { U1::from_complex(std::numeric_limits<S>::quiet_NaN(), S(1)); },
      {"U1::from_complex", "not finite"}));
  const U1 n = U1::from_complex(S(3), S(4));
  EXPECT_TRUE(MatrixNear(n.coeffs(), Eigen::Matrix<S, 2, 1>(S(0.6), S(0.8)), tol));
}

TYPED_TEST(Conversions, FromTwoVectors) {
  using S = TypeParam;
  using S3 = liekit::S3<S>;
  using SO3 = liekit::SO3<S>;
  using V = Eigen::Matrix<S, 3, 1>;
  const double tol = 10 * Tol<S>::identity;
  auto urbg = make_rng(53);
  std::uniform_real_distribution<double> scale(0.1, 10.0);
  // The shortest rotation is ill-conditioned for nearly opposite vectors: its axis is the
  // direction of u x v, whose components cancel to |u||v| sin(theta) with an absolute error
  // ~eps |u||v|, so in floating point nothing better than eps / sin(theta) is possible.  The
  // bound is tol + 10 eps / sin(theta) (sin(theta) in long double from the given vectors);
  // exactly opposite vectors take the half-turn branch and get tol alone.
  auto check = [&](const V& u, const V& v, bool exactly_opposite = false) {
    using Lv = Eigen::Matrix<long double, 3, 1>;
    const Lv ul = u.template cast<long double>().normalized();
    const Lv vl = v.template cast<long double>().normalized();
    const long double sin_uv = ul.cross(vl).norm(), cos_uv = ul.dot(vl);
    const double angle_uv = static_cast<double>(std::atan2(sin_uv, cos_uv));
    const double bound =
        exactly_opposite ? tol
                         : tol + 10 * Tol<S>::eps / std::max(static_cast<double>(sin_uv), 1e-300);
    const S3 q = S3::from_two_vectors(u, v);
    EXPECT_NEAR(static_cast<double>(q.coeffs().norm()), 1.0, tol) << "unit quaternion";
    EXPECT_TRUE(MatrixNear(q.act(u.normalized()), v.normalized().eval(), bound))
        << "u = " << u.transpose() << ", v = " << v.transpose();
    // the shortest rotation: its angle is the angle between u and v, its axis normal to u
    const V a = q.log();
    EXPECT_NEAR(static_cast<double>(a.norm()), angle_uv, 10 * bound);
    EXPECT_NEAR(static_cast<double>(a.normalized().dot(u.normalized())), 0.0, 10 * bound);
    const SO3 R = SO3::from_two_vectors(u, v);
    EXPECT_TRUE(MatrixNear((R.matrix() * u.normalized()).eval(), v.normalized().eval(), bound));
  };
  for (int i = 0; i < 200; ++i) {
    const V u = S(scale(urbg)) * random_unit<S>(urbg, 3).template head<3>();
    const V v = S(scale(urbg)) * random_unit<S>(urbg, 3).template head<3>();
    check(u, v);
    check(u, u);                                   // identity
    check(u, (-S(2) * u).eval(), true);            // opposite: a half turn about a normal axis
    check(u, (-u + V::Constant(S(1e-9))).eval());  // nearly opposite
  }
  check(V::UnitX(), (-V::UnitX()).eval(), true);
  check(V::UnitZ(), (-V::UnitZ()).eval(), true);
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>([] { S3::from_two_vectors(V::Zero(), V::UnitX()); },
                                          {"S3::from_two_vectors", "finite and non-zero"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { S3::from_two_vectors(V::UnitX(), V::Constant(std::numeric_limits<S>::infinity())); },
      {"S3::from_two_vectors", "finite and non-zero"}));
}

TYPED_TEST(Conversions, SO3FromMatrixAndProject) {
  using S = TypeParam;
  using SO3 = liekit::SO3<S>;
  using M = Eigen::Matrix<S, 3, 3>;
  const double tol = Tol<S>::identity;
  auto urbg = make_rng(54);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const SO3& R : group_samples<SO3>(200, 55)) {
    EXPECT_TRUE(MatrixNear(SO3::from_matrix(R.matrix()).matrix(), R.matrix(), tol));
    // a small perturbation (below the factory tolerance) is accepted and made orthonormal
    M P = R.matrix();
    for (int i = 0; i < 9; ++i) P(i) += S(1e-8 * u(urbg));
    const SO3 Rp = SO3::from_matrix(P);
    EXPECT_TRUE(MatrixNear((Rp.matrix().transpose() * Rp.matrix()).eval(), M::Identity(), tol));
    // project gives the nearest rotation in the Frobenius norm: U V^T of the SVD (det > 0)
    M A = R.matrix();
    for (int i = 0; i < 9; ++i) A(i) += S(0.3 * u(urbg));
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A.template cast<double>(),
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1 : -1;
    const Eigen::Matrix3d nearest = svd.matrixU() * D * svd.matrixV().transpose();
    EXPECT_TRUE(MatrixNear(SO3::project(A).matrix(), nearest, 100 * tol));
    // and no random rotation is nearer
    const double dist = (SO3::project(A).matrix() - A).norm();
    for (const SO3& Q : group_samples<SO3>(5, 56 + static_cast<unsigned>(dist * 1000))) {
      EXPECT_LE(dist, (Q.matrix() - A).norm() * (1 + tol));
    }
  }
  M bad = M::Identity();
  bad(0, 1) = S(0.1);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SO3::from_matrix(bad); },
                                                  {"SO3::from_matrix", "not orthonormal"}));
  M reflection = M::Identity();
  reflection(2, 2) = S(-1);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SO3::from_matrix(reflection); },
                                                  {"SO3::from_matrix", "reflection (det < 0)"}));
  M nan = M::Identity();
  nan(1, 1) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SO3::from_matrix(nan); },
                                                  {"SO3::from_matrix", "not finite"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([] { SO3::from_matrix(M::Zero()); },
                                                  {"SO3::from_matrix", "not orthonormal"}));
}

TYPED_TEST(Conversions, QuaternionOrders) {
  using S = TypeParam;
  using S3 = liekit::S3<S>;
  const double tol = Tol<S>::identity;
  const S x = S(0.1), y = S(-0.2), z = S(0.3), w = S(0.9);
  const S3 a = S3::from_xyzw(x, y, z, w);
  const S3 b = S3::from_wxyz(w, x, y, z);
  EXPECT_TRUE(MatrixNear(a.coeffs(), b.coeffs(), 0.0)) << "the same quaternion";
  // storage is (x, y, z, w) like Eigen's coeffs(); non-unit input is normalized
  const Eigen::Matrix<S, 4, 1> expect = Eigen::Matrix<S, 4, 1>(x, y, z, w).normalized();
  EXPECT_TRUE(MatrixNear(a.coeffs(), expect, tol));
  EXPECT_NEAR(static_cast<double>(a.w()), static_cast<double>(expect(3)), tol);
  EXPECT_NEAR(static_cast<double>(a.x()), static_cast<double>(expect(0)), tol);
  EXPECT_TRUE(MatrixNear(a.vec(), expect.template head<3>().eval(), tol));
  // an Eigen quaternion built with the (w, x, y, z) constructor is the same element
  const Eigen::Quaternion<S> qe(w, x, y, z);
  EXPECT_TRUE(MatrixNear(S3::from_quaternion(qe).coeffs(), expect, tol));
  EXPECT_TRUE(MatrixNear(a.quaternion().coeffs(), expect, tol));
  EXPECT_TRUE(MatrixNear(a.rotation_matrix(), qe.normalized().toRotationMatrix(), tol));
  // the order matters: swapping w and x gives another rotation
  EXPECT_FALSE(S3::from_xyzw(w, y, z, x).isApprox(a));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([] { S3::from_xyzw(S(0), S(0), S(0), S(0)); },
                                                  {"S3::from_xyzw", "quaternion is zero"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { S3::from_wxyz(std::numeric_limits<S>::quiet_NaN(), S(0), S(0), S(1)); },
      {"S3::from_xyzw", "quaternion is not finite"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { liekit::SO3<S>::from_quaternion(Eigen::Quaternion<S>(S(0), S(0), S(0), S(0))); },
      {"quaternion is zero"}));
}

TYPED_TEST(Conversions, EigenAngleAxisInterop) {
  using S = TypeParam;
  using S3 = liekit::S3<S>;
  using SO3 = liekit::SO3<S>;
  using V = Eigen::Matrix<S, 3, 1>;
  const double tol = Tol<S>::identity;
  auto urbg = make_rng(57);
  for (int i = 0; i < 100; ++i) {
    const V axis = random_unit<S>(urbg, 3).template head<3>();
    const S angle = S(3.0 * (i + 0.5) / 100);
    const Eigen::AngleAxis<S> aa(angle, axis);
    const Eigen::Matrix<S, 3, 3> R = aa.toRotationMatrix();
    EXPECT_TRUE(MatrixNear(SO3::from_angle_axis(aa).matrix(), R, tol));
    EXPECT_TRUE(MatrixNear(S3::from_angle_axis(aa).rotation_matrix(), R, tol));
    EXPECT_TRUE(
        MatrixNear(S3::from_angle_axis(aa).coeffs(), Eigen::Quaternion<S>(aa).coeffs(), tol));
    EXPECT_TRUE(MatrixNear(SO3::from_quaternion(Eigen::Quaternion<S>(aa)).matrix(), R, tol));
    EXPECT_TRUE(MatrixNear(SO3::exp(angle * axis).matrix(), R, tol));
    const V p = V(S(1), S(-2), S(0.5));
    EXPECT_TRUE(MatrixNear(S3::from_angle_axis(aa).act(p), (R * p).eval(), tol));
  }
}

TYPED_TEST(Conversions, RigidMotionParts) {
  using S = TypeParam;
  using SE3 = liekit::SE3<S>;
  using SE2 = liekit::SE2<S>;
  using V3 = Eigen::Matrix<S, 3, 1>;
  const double tol = Tol<S>::identity;
  for (const SE3& T : group_samples<SE3>(100, 58)) {
    const SE3 a = SE3::from_parts(T.s3(), V3(T.translation()));
    const SE3 b = SE3::from_parts(T.so3(), V3(T.translation()));
    EXPECT_TRUE(GroupNear(a, T, tol));
    EXPECT_TRUE(GroupNear(b, T, tol));
    const auto c = T.coeffs();
    // storage (x, y, z, qx, qy, qz, qw)
    EXPECT_TRUE(GroupNear(SE3::from_xyz_qxyzw(c(0), c(1), c(2), c(3), c(4), c(5), c(6)), T, tol));
    EXPECT_TRUE(GroupNear(SE3::from_matrix(T.matrix()), T, tol));
    EXPECT_TRUE(GroupNear(SE3::from_isometry(T.isometry()), T, tol));
    EXPECT_TRUE(MatrixNear(T.isometry().matrix(), T.matrix(), tol));
    // the quaternion and its negative are the same pose
    SE3 flipped = T;
    flipped.coeffs().template tail<4>() *= S(-1);
    EXPECT_TRUE(flipped.isApprox(T));
    EXPECT_TRUE(MatrixNear(flipped.matrix(), T.matrix(), tol));
    EXPECT_TRUE(MatrixNear(flipped.log(), T.log(), tol)) << "log takes the shortest rotation";
  }
  Eigen::Matrix<S, 4, 4> M = Eigen::Matrix<S, 4, 4>::Identity();
  M(3, 0) = S(0.5);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SE3::from_matrix(M); },
                                                  {"SE3::from_matrix", "last row"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [] { SE3::from_xyz_qxyzw(S(0), S(0), S(0), S(0), S(0), S(0), S(0)); },
      {"quaternion is zero"}));
  for (const SE2& T : group_samples<SE2>(100, 59)) {
    const auto t = T.translation();
    // storage (x, y, re, im)
    EXPECT_TRUE(GroupNear(SE2::from_xy_theta(t(0), t(1), T.angle()), T, tol));
    EXPECT_TRUE(GroupNear(SE2::from_parts(T.u1(), Eigen::Matrix<S, 2, 1>(t)), T, tol));
    EXPECT_TRUE(GroupNear(SE2::from_parts(T.so2(), Eigen::Matrix<S, 2, 1>(t)), T, tol));
    EXPECT_TRUE(GroupNear(SE2::from_matrix(T.matrix()), T, tol));
    EXPECT_NEAR(static_cast<double>(T.coeffs()(2)), std::cos(static_cast<double>(T.angle())), tol);
    EXPECT_NEAR(static_cast<double>(T.coeffs()(3)), std::sin(static_cast<double>(T.angle())), tol);
  }
  Eigen::Matrix<S, 3, 3> reflection = Eigen::Matrix<S, 3, 3>::Identity();
  reflection(1, 1) = S(-1);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SE2::from_matrix(reflection); },
                                                  {"from_matrix", "reflection (det < 0)"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { liekit::SO2<S>::from_matrix(reflection.template topLeftCorner<2, 2>()); },
      {"SO2::from_matrix", "reflection (det < 0)"}));
}

}  // namespace test_conversions

// Every analytic right Jacobian against the numerical derivative of the kit (reference notes
// 5.1), at random points and at the edge angles; the derivatives of exp against their
// defining series (5.31) and (5.33) summed in long double; left_jacobian() against a
// numerical left derivative.
#include <gtest/gtest.h>

#include <sstream>

#include "test_kit.hpp"

namespace test_jacobians {

using namespace liekit_test;

template <class G>
class Jacobians : public ::testing::Test {
 public:
  using S = typename G::Scalar;
  using Tangent = typename G::Tangent;
  static constexpr double fd = Tol<S>::fd;
  static constexpr double tol = Tol<S>::identity;

  // The tangents where the Jacobians are checked: every edge angle (two random axes and
  // translations each) and 40 random ones.
  static std::vector<Tangent> tangents() { return tangent_samples<G>(40, 2, 31); }

  // Functions whose output is a logarithm jump where the angle crosses the cut of log
  // (pi; 2 pi for S3); their central differences need the stencil (+-2h) inside the ball.
  static bool inside_cut(const Tangent& a) {
    return static_cast<double>(angle<G>(a)) + 4 * static_cast<double>(numerical_diff_step<S>()) <
           Spec<G>::max_angle;
  }

  static std::string where(const Tangent& a) {
    std::ostringstream o;
    o << "at a = " << a.transpose() << " (angle " << static_cast<double>(angle<G>(a)) << ")";
    return o.str();
  }
};
TYPED_TEST_SUITE(Jacobians, AllGroups, liekit_test::GroupNames);

TYPED_TEST(Jacobians, Exp) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  auto exp = [](const typename G::Tangent& b) { return G::exp(b); };
  for (const auto& a : this->tangents()) {
    J Jexp;
    const G x = G::exp(a, &Jexp);
    EXPECT_TRUE(SameCoeffs(x, G::exp(a))) << "the Jacobian does not change exp";
    const J num = numerical_jacobian(exp, a);
    EXPECT_TRUE(MatrixNear(Jexp, num, this->fd)) << "exp(a, &J) " << this->where(a);
    EXPECT_TRUE(MatrixNear(G::dr_exp(a), num, this->fd)) << "dr_exp " << this->where(a);
    EXPECT_TRUE(MatrixNear(G::dr_exp(a), Jexp, this->tol)) << this->where(a);
    const J num_left = numerical_jacobian<Side::Right, Side::Left>(exp, a);
    EXPECT_TRUE(MatrixNear(G::dl_exp(a), num_left, this->fd)) << "dl_exp " << this->where(a);
  }
}

TYPED_TEST(Jacobians, Log) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  auto log = [](const G& y) { return y.log(); };
  for (const auto& a : this->tangents()) {
    if (!this->inside_cut(a)) continue;
    const G x = G::exp(a);
    J Jlog;
    const auto b = x.log(&Jlog);
    EXPECT_TRUE(MatrixNear(b, x.log(), 0.0)) << "the Jacobian does not change log";
    const J num = numerical_jacobian(log, x);
    EXPECT_TRUE(MatrixNear(Jlog, num, this->fd)) << "log(&J) " << this->where(a);
    // d log / dx at x = exp(a) is dr_expinv(a) (5.42); its left twin is dl_expinv(a)
    EXPECT_TRUE(MatrixNear(G::dr_expinv(a), num, this->fd)) << "dr_expinv " << this->where(a);
    const J num_left = numerical_jacobian<Side::Left, Side::Right>(log, x);
    EXPECT_TRUE(MatrixNear(G::dl_expinv(a), num_left, this->fd)) << "dl_expinv " << this->where(a);
  }
}

TYPED_TEST(Jacobians, ExpDerivativeRelations) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  const J I = J::Identity();
  for (const auto& a : this->tangents()) {
    EXPECT_TRUE(MatrixNear((G::dr_exp(a) * G::dr_expinv(a)).eval(), I, this->tol))
        << this->where(a);
    EXPECT_TRUE(MatrixNear((G::dl_exp(a) * G::dl_expinv(a)).eval(), I, this->tol))
        << this->where(a);
    // (5.7) for exp: dl_exp(a) = Ad(exp a) dr_exp(a)
    EXPECT_TRUE(MatrixNear(G::dl_exp(a), (G::exp(a).Ad() * G::dr_exp(a)).eval(), this->tol))
        << this->where(a);
    // (5.34): dl_expinv(a) = dr_expinv(a) - ad(a)
    EXPECT_TRUE(MatrixNear(G::dl_expinv(a), (G::dr_expinv(a) - G::ad(a)).eval(), this->tol))
        << this->where(a);
    // (5.35): dr_exp(a) a = a
    EXPECT_TRUE(MatrixNear((G::dr_exp(a) * a).eval(), a, this->tol)) << this->where(a);
  }
}

// The closed forms against the series (5.31) and (5.33) summed in long double, with B_0 = 1.
TYPED_TEST(Jacobians, MatchTheDefiningSeries) {
  using G = TypeParam;
  using S = typename G::Scalar;
  // the closed forms are accurate to a few eps (test_accuracy checks 1e-14 / 1e-6 on the
  // groups of the precision goal); here every group, with the identity tolerance
  const double tol = Tol<S>::identity;
  for (const auto& a : this->tangents()) {
    const auto ad = ad_l<G>(a);
    EXPECT_TRUE(MatrixNear(G::dr_exp(a), series_dr_exp<G::Dof>(ad), tol)) << this->where(a);
    EXPECT_TRUE(MatrixNear(G::dl_exp(a), series_dl_exp<G::Dof>(ad), tol)) << this->where(a);
    EXPECT_TRUE(MatrixNear(G::dr_expinv(a), series_dr_expinv<G::Dof>(ad), tol)) << this->where(a);
    EXPECT_TRUE(MatrixNear(G::dl_expinv(a), series_dl_expinv<G::Dof>(ad), tol)) << this->where(a);
  }
}

TYPED_TEST(Jacobians, InverseComposeBetween) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  const auto xs = group_samples<G>(60, 32);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    J Ji, Jx, Jy;
    EXPECT_TRUE(SameCoeffs(x.inverse(&Ji), x.inverse()));
    EXPECT_TRUE(
        MatrixNear(Ji, numerical_jacobian([](const G& u) { return u.inverse(); }, x), this->fd))
        << "inverse";
    EXPECT_TRUE(SameCoeffs(x.compose(y, &Jx, &Jy), x * y));
    EXPECT_TRUE(MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u * y; }, x), this->fd))
        << "compose d/dx";
    EXPECT_TRUE(MatrixNear(Jy, numerical_jacobian([&](const G& u) { return x * u; }, y), this->fd))
        << "compose d/dy";
    EXPECT_TRUE(SameCoeffs(x.between(y, &Jx, &Jy), x.inverse() * y));
    EXPECT_TRUE(MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u.inverse() * y; }, x),
                           this->fd))
        << "between d/dx";
    EXPECT_TRUE(MatrixNear(Jy, numerical_jacobian([&](const G& u) { return x.inverse() * u; }, y),
                           this->fd))
        << "between d/dy";
  }
}

TYPED_TEST(Jacobians, Act) {
  using G = TypeParam;
  using Point = typename G::Point;
  auto urbg = make_rng(33);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const G& x : group_samples<G>(30, 34)) {
    Point p;
    for (int i = 0; i < p.size(); ++i) p(i) = typename G::Scalar(u(urbg));
    typename G::PointJacobian Jx;
    typename G::PointMatrix Jp;
    EXPECT_TRUE(MatrixNear(x.act(p, &Jx, &Jp), x.act(p), this->tol));
    EXPECT_TRUE(
        MatrixNear(Jx, numerical_jacobian([&](const G& v) { return v.act(p); }, x), this->fd))
        << "act d/dx";
    EXPECT_TRUE(
        MatrixNear(Jp, numerical_jacobian([&](const Point& q) { return x.act(q); }, p), this->fd))
        << "act d/dp";
  }
}

TYPED_TEST(Jacobians, PlusAndMinus) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  using Tangent = typename G::Tangent;
  const auto xs = group_samples<G>(200, 35);
  std::size_t k = 0;
  for (const auto& a : this->tangents()) {
    const G& x = xs[k++ % xs.size()];
    J Jx, Ja;
    // rplus: x exp(a)
    EXPECT_TRUE(SameCoeffs(x.rplus(a, &Jx, &Ja), x + a));
    EXPECT_TRUE(MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u + a; }, x), this->fd))
        << "rplus d/dx " << this->where(a);
    EXPECT_TRUE(
        MatrixNear(Ja, numerical_jacobian([&](const Tangent& b) { return x + b; }, a), this->fd))
        << "rplus d/da " << this->where(a);
    // lplus: exp(a) x
    EXPECT_TRUE(GroupNear(x.lplus(a, &Jx, &Ja), G::exp(a) * x, this->tol));
    EXPECT_TRUE(
        MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u.lplus(a); }, x), this->fd))
        << "lplus d/dx " << this->where(a);
    EXPECT_TRUE(MatrixNear(Ja, numerical_jacobian([&](const Tangent& b) { return x.lplus(b); }, a),
                           this->fd))
        << "lplus d/da " << this->where(a);
    if (!this->inside_cut(a)) continue;
    // rminus: y (-) x = a for y = x exp(a)
    const G y = x + a;
    EXPECT_TRUE(MatrixNear(y.rminus(x, &Jx, &Ja), y - x, 0.0));
    EXPECT_TRUE(MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u - x; }, y), this->fd))
        << "rminus d/dy " << this->where(a);
    EXPECT_TRUE(MatrixNear(Ja, numerical_jacobian([&](const G& u) { return y - u; }, x), this->fd))
        << "rminus d/dx " << this->where(a);
    // lminus: z (-)l x = a for z = exp(a) x
    const G z = x.lplus(a);
    EXPECT_TRUE(MatrixNear(z.lminus(x, &Jx, &Ja), z.lminus(x), 0.0));
    EXPECT_TRUE(
        MatrixNear(Jx, numerical_jacobian([&](const G& u) { return u.lminus(x); }, z), this->fd))
        << "lminus d/dz " << this->where(a);
    EXPECT_TRUE(
        MatrixNear(Ja, numerical_jacobian([&](const G& u) { return z.lminus(u); }, x), this->fd))
        << "lminus d/dx " << this->where(a);
  }
}

// left_jacobian() (5.7) against numerical left derivatives: d/da [ f(exp(a) x) (-)l f(x) ].
// The ambient Jacobians (Ceres's PlusJacobian / MinusJacobian) against numerical derivatives
// in the coefficients: of d -> coeffs(x (+) d), and of y -> log(x^-1 y) evaluated on raw
// coefficient vectors y around x, which leave the group.
TYPED_TEST(Jacobians, AmbientPlusMinus) {
  using G = TypeParam;
  using Coeffs = typename G::Coeffs;
  using Tangent = typename G::Tangent;
  for (const G& x : group_samples<G>(30, 37)) {
    const auto plus = [&](const Tangent& d) { return Coeffs(x.rplus(d).coeffs()); };
    const auto minus = [&](const Coeffs& y) {
      return Tangent((x.inverse() * Eigen::Map<const G>(y.data())).log());
    };
    const auto Jp = x.ambient_plus_jacobian();
    const auto Jm = x.ambient_minus_jacobian();
    EXPECT_TRUE(MatrixNear(Jp, numerical_jacobian(plus, Tangent::Zero().eval()), this->fd))
        << "ambient plus at " << x.coeffs().transpose();
    EXPECT_TRUE(MatrixNear(Jm, numerical_jacobian(minus, x.coeffs().eval()), this->fd))
        << "ambient minus at " << x.coeffs().transpose();
    EXPECT_TRUE(MatrixNear((Jm * Jp).eval(), G::Jacobian::Identity().eval(), this->tol));
  }
}

TYPED_TEST(Jacobians, LeftJacobians) {
  using G = TypeParam;
  using J = typename G::Jacobian;
  constexpr auto L = Side::Left;
  const auto xs = group_samples<G>(40, 36);
  for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
    const G &x = xs[i], &y = xs[i + 1];
    J Jx, Jy;
    const G xy = x.compose(y, &Jx, &Jy);
    EXPECT_TRUE(MatrixNear(left_jacobian(Jx, xy, x),
                           numerical_jacobian<L, L>([&](const G& u) { return u * y; }, x),
                           this->fd))
        << "compose d/dx, left";
    // (5.39): the left derivative of x y by y is Ad(x)
    const J left_y = numerical_jacobian<L, L>([&](const G& u) { return x * u; }, y);
    EXPECT_TRUE(MatrixNear(left_jacobian(Jy, xy, y), left_y, this->fd)) << "compose d/dy, left";
    EXPECT_TRUE(MatrixNear(x.Ad(), left_y, this->fd)) << "(5.39)";
    J Ji;
    const G xi = x.inverse(&Ji);
    EXPECT_TRUE(MatrixNear(left_jacobian(Ji, xi, x),
                           numerical_jacobian<L, L>([](const G& u) { return u.inverse(); }, x),
                           this->fd))
        << "inverse, left";
    // group -> vector: the log, at an element inside the cut
    auto urbg = make_rng(37 + i);
    const auto a = tangent_with_angle<G>(urbg, typename G::Scalar(1));
    const G e = G::exp(a);
    J Jlog;
    e.log(&Jlog);
    EXPECT_TRUE(MatrixNear(
        left_jacobian(Jlog, e),
        numerical_jacobian<L, Side::Right>([](const G& u) { return u.log(); }, e), this->fd))
        << "log, left";
  }
}

}  // namespace test_jacobians

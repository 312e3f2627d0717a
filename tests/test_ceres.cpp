// liekit/ceres.hpp: the manifolds against Ceres's own invariant checks, the analytic cost
// functions and TangentAutoDiffCost against ceres::GradientChecker and the Jet path, and
// pose-graph solves against the same problem on Ceres's EigenQuaternionManifold x
// EuclideanManifold<3> and with the analytic cost.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <ceres/manifold_test_utils.h>
#include <ceres/product_manifold.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <tuple>
#include <type_traits>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/posegraph/synthetic.hpp"
#include "test_kit.hpp"

namespace test_ceres {

using namespace liekit_test;
using ceres::Vector;
// the matchers EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD names unqualified
using ceres::HasCorrectMinusJacobianAt;
using ceres::HasCorrectPlusJacobianAt;
using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ceres::MinusPlusIsIdentityAt;
using ceres::MinusPlusJacobianIsIdentityAt;
using ceres::PlusMinusIsIdentityAt;
using ceres::XMinusXIsZeroAt;
using ceres::XPlusZeroIsXAt;
using liekit::Bundle;
using liekit::CeresManifold;
using liekit::Rebind;

// ---- the manifolds ------------------------------------------------------------------------
template <class G>
class Manifolds : public ::testing::Test {};
// Every group of the kit over double (Ceres parameter blocks are double).
TYPED_TEST_SUITE(Manifolds, DoubleGroups, liekit_test::GroupNames);

// The groups whose Plus returns the qw >= 0 representative of the quaternion that ends their
// coefficients: SE3, SE_K(3) and SGal3.
template <class K>
struct QuaternionTail : std::false_type {};
template <class S>
struct QuaternionTail<liekit::SE3Kernel<S>> : std::true_type {};
template <class S, int K>
struct QuaternionTail<liekit::SEK3Kernel<S, K>> : std::true_type {};
template <class S>
struct QuaternionTail<liekit::SGal3Kernel<S>> : std::true_type {};

// f(qw) for each such quaternion in x (of x itself or of its Bundle parts).
template <class G, class F>
void for_each_tail_qw(const G& x, F&& f) {
  using K = typename G::Kernel;
  if constexpr (QuaternionTail<K>::value) {
    f(x.coeffs()(G::RepSize - 1));
  } else if constexpr (liekit::is_bundle_v<G>) {
    K::for_each_part([&](auto i) {
      using P = typename K::template Part<i()>;
      for_each_tail_qw(P::from_coeffs_unchecked(K::template rep<i()>(x.coeffs())), f);
    });
  }
}

// The smallest |qw| of those quaternions (1 when there are none).  Plus jumps where qw = 0; a
// numerical derivative of Plus within its step of that jump is meaningless.
template <class G>
double min_abs_tail_qw(const G& x) {
  double m = 1;
  for_each_tail_qw(x, [&](double qw) { m = std::min(m, std::abs(qw)); });
  return m;
}

// Coefficients as Ceres keeps them: the representative Plus returns (qw >= 0 above).
template <class G>
Vector block_of(const G& x) {
  typename G::Group c = x;
  return c.canonicalize().coeffs();
}

// Ceres's EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD at x = exp(a) for every edge angle of the kit and
// random angles, with random y and increments delta of angle below 3 (inside the ball where
// Minus(Plus(x, delta), x) = delta is well conditioned).  Tolerance 1e-9: the checks compare
// against Ridders-extrapolated numerical derivatives (relative step 1e-4), accurate to ~1e-11
// for these O(1) Jacobians; the exact identities hold to a few eps.
TYPED_TEST(Manifolds, CeresInvariantsHold) {
  using G = TypeParam;
  const CeresManifold<G> manifold;
  EXPECT_EQ(manifold.AmbientSize(), G::RepSize);
  EXPECT_EQ(manifold.TangentSize(), G::Dof);
  auto urbg = make_rng(41);
  constexpr double kTolerance = 1e-9;
  int checked = 0;
  for (const auto& a : tangent_samples<G>(20, 1, 42)) {
    const G x = G::exp(a);
    if (min_abs_tail_qw(x) < 1e-2) continue;  // angle within 0.02 of pi: Plus flips the sign there
    const Vector xv = block_of(x);
    const Vector delta = random_tangent<G>(urbg, 3.0);
    const Vector y = block_of(G::Random(urbg));
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, xv, delta, y, kTolerance);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// Plus works in place (x_plus_delta == x) and returns the qw >= 0 representative of SE3,
// SE_K(3) and SGal3.
TYPED_TEST(Manifolds, PlusInPlaceAndSign) {
  using G = TypeParam;
  const CeresManifold<G> manifold;
  auto urbg = make_rng(43);
  for (int k = 0; k < 50; ++k) {
    const G x = G::Random(urbg);
    const typename G::Tangent d = random_tangent<G>(urbg, 3.0);
    Vector out(G::RepSize), in_place = x.coeffs();
    ASSERT_TRUE(manifold.Plus(x.data(), d.data(), out.data()));
    ASSERT_TRUE(manifold.Plus(in_place.data(), d.data(), in_place.data()));
    EXPECT_EQ(out, in_place);
    EXPECT_TRUE(Eigen::Map<const G>(out.data()).isApprox(x.rplus(d), 1e-14));
    for_each_tail_qw(G::from_coeffs_unchecked(out), [](double qw) { EXPECT_GE(qw, 0.0); });
  }
}

#if LIEKIT_HAS_CERES_LOCAL_PARAMETERIZATION
// The deprecated interface gives exactly the manifold's Plus and Jacobian.
TYPED_TEST(Manifolds, LocalParameterizationMatchesManifold) {
  using G = TypeParam;
  const CeresManifold<G> manifold;
  const liekit::CeresLocalParameterization<G> local;
  EXPECT_EQ(local.GlobalSize(), G::RepSize);
  EXPECT_EQ(local.LocalSize(), G::Dof);
  auto urbg = make_rng(44);
  for (int k = 0; k < 20; ++k) {
    const G x = G::Random(urbg);
    const typename G::Tangent d = random_tangent<G>(urbg, 3.0);
    Vector a(G::RepSize), b(G::RepSize);
    ASSERT_TRUE(manifold.Plus(x.data(), d.data(), a.data()));
    ASSERT_TRUE(local.Plus(x.data(), d.data(), b.data()));
    EXPECT_EQ(a, b);
    ceres::Matrix Ja(G::RepSize, G::Dof), Jb(G::RepSize, G::Dof);
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), Ja.data()));
    ASSERT_TRUE(local.ComputeJacobian(x.data(), Jb.data()));
    EXPECT_EQ(Ja, Jb);
    const ceres::Matrix global = ceres::Matrix::Random(3, G::RepSize);
    ceres::Matrix got(3, G::Dof);
    ASSERT_TRUE(local.MultiplyByJacobian(x.data(), 3, global.data(), got.data()));
    EXPECT_TRUE(MatrixNear(got, (global * Ja).eval(), 1e-14));
  }
}
#endif

// ---- cost functions ---------------------------------------------------------------------
template <class G>
class Costs : public ::testing::Test {
 public:
  using Information = typename G::Jacobian;
  // A random square-root information: upper triangular, positive diagonal in [1, 3].
  static Information random_sqrt_information(std::mt19937_64& urbg) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), d(1.0, 3.0);
    Information L = Information::Zero();
    for (int r = 0; r < G::Dof; ++r) {
      L(r, r) = d(urbg);
      for (int c = r + 1; c < G::Dof; ++c) L(r, c) = u(urbg);
    }
    return L;
  }
};

// The costs run on the kit's groups over double that are neither commutative nor a Bundle: on a
// commutative group the relative residual is linear in the tangents (b - a - z) and a Bundle's is
// its parts' side by side, so those would add compile time (each suite instantiates Jets and
// Ceres's checkers) without a new case for the Jacobians.
template <class G>
constexpr bool kCostGroup = std::is_same_v<typename G::Scalar, double> && !G::Kernel::commutative &&
                            !liekit::is_bundle_v<G>;
template <class Tuple>
struct CostTypes;
template <class... G>
struct CostTypes<std::tuple<G...>> {
  template <class... Kept>
  static ::testing::Types<Kept...> types(std::tuple<Kept...>);
  using type = decltype(types(
      std::tuple_cat(std::conditional_t<kCostGroup<G>, std::tuple<G>, std::tuple<>>{}...)));
};

// The relative-pose residual as a functor over groups, the form TangentAutoDiffCost takes.
template <class G>
struct RelativeOverGroups {
  G z_inv;
  typename G::Jacobian L;
  bool fail = false;
  template <class T>
  bool operator()(const Rebind<G, T>& xi, const Rebind<G, T>& xj, T* r) const {
    if (fail) return false;
    Eigen::Map<typename Rebind<G, T>::Tangent>{r} =
        L.template cast<T>() * (z_inv.template cast<T>() * xi.between(xj)).log();
    return true;
  }
};
template <class G>
using TangentRelative = liekit::TangentAutoDiffCost<RelativeOverGroups<G>, G::Dof, G, G>;

// Every group of this suite is in the sanitizer build's list, which runs it: the unit preset
// beside that build (LIEKIT_TEST_REST) would have none.
#ifndef LIEKIT_TEST_REST
using CostGroups = CostTypes<AllGroupsTuple>::type;
TYPED_TEST_SUITE(Costs, CostGroups, liekit_test::GroupNames);

// The local (tangent) Jacobian of block k: Ceres's chain rule, ambient * PlusJacobian.
template <class G>
Eigen::MatrixXd local_jacobian(const Eigen::MatrixXd& ambient, const G& x) {
  ceres::Matrix P(G::RepSize, G::Dof);  // row-major, as Ceres writes it
  CeresManifold<G>().PlusJacobian(x.data(), P.data());
  return ambient * P;
}

// Evaluates a cost function with k blocks; returns residual and row-major ambient Jacobians.
inline std::pair<Vector, std::vector<Eigen::MatrixXd>> evaluate(
    const ceres::CostFunction& cost, const std::vector<const double*>& blocks) {
  const int m = cost.num_residuals();
  Vector r(m);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J;
  std::vector<double*> ptrs;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    J.emplace_back(m, cost.parameter_block_sizes()[k]);
  }
  for (auto& j : J) ptrs.push_back(j.data());
  EXPECT_TRUE(cost.Evaluate(blocks.data(), r.data(), ptrs.data()));
  std::vector<Eigen::MatrixXd> out(J.begin(), J.end());
  return {r, out};
}

// Analytic Jacobians against Ceres's GradientChecker: Ridders-extrapolated differences in the
// ambient coefficients (mapped by PlusJacobian), started at a relative step of 1e-4 as Ceres's
// own manifold checks do (the default 1e-2 leaves errors up to 1e-2 on these cost functions);
// accurate to ~1e-10 here, so 1e-7 relative.  Residual angles up to 2.9 rad (large residuals):
// closer to pi the checker's steps would cross the discontinuity of log there.
TYPED_TEST(Costs, MatchGradientChecker) {
  using G = TypeParam;
  auto urbg = make_rng(45);
  const CeresManifold<G> manifold;
  const std::vector<const ceres::Manifold*> two = {&manifold, &manifold}, one = {&manifold};
  for (int k = 0; k < 20; ++k) {
    const G xi = G::Random(urbg), xj = G::Random(urbg);
    // measurements near the truth and far from it (large residuals)
    const G z = xi.between(xj).rplus(random_tangent<G>(urbg, k % 2 == 0 ? 0.3 : 2.9));
    const auto L = TestFixture::random_sqrt_information(urbg);
    const Vector bi = block_of(xi), bj = block_of(xj);
    const double* blocks[] = {bi.data(), bj.data()};
    ceres::NumericDiffOptions options;
    options.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker::ProbeResults results;

    const liekit::RelativePoseCost<G> relative(z, L);
    ceres::GradientChecker relative_checker(&relative, &two, options);
    EXPECT_TRUE(relative_checker.Probe(blocks, 1e-7, &results)) << results.error_log;

    const G prior = xi.rplus(random_tangent<G>(urbg, k % 2 == 0 ? 0.3 : 2.9));
    const liekit::AbsolutePoseCost<G> absolute(prior, L);
    ceres::GradientChecker absolute_checker(&absolute, &one, options);
    EXPECT_TRUE(absolute_checker.Probe(blocks, 1e-7, &results)) << results.error_log;
  }
}

// The analytic cost against the Jet path (RelativePoseResidual under AutoDiffCostFunction): the
// same residual to a few eps, and the same local Jacobians (both exact up to rounding: 1e-12).
TYPED_TEST(Costs, MatchAutodiff) {
  using G = TypeParam;
  auto urbg = make_rng(46);
  for (int k = 0; k < 50; ++k) {
    const G xi = G::Random(urbg), xj = G::Random(urbg);
    const G z = xi.between(xj).rplus(random_tangent<G>(urbg, 1.0));
    const auto L = TestFixture::random_sqrt_information(urbg);
    const Vector bi = block_of(xi), bj = block_of(xj);
    const liekit::RelativePoseCost<G> analytic(z, L);
    const std::unique_ptr<ceres::CostFunction> autodiff(
        liekit::RelativePoseResidual<G>::create(z, L));
    const auto [ra, Ja] = evaluate(analytic, {bi.data(), bj.data()});
    const auto [rj, Jj] = evaluate(*autodiff, {bi.data(), bj.data()});
    EXPECT_TRUE(MatrixNear(ra, rj, 1e-13));
    const G gi(Eigen::Map<const G>(bi.data())), gj(Eigen::Map<const G>(bj.data()));
    EXPECT_TRUE(MatrixNear(local_jacobian(Ja[0], gi), local_jacobian(Jj[0], gi), 1e-12));
    EXPECT_TRUE(MatrixNear(local_jacobian(Ja[1], gj), local_jacobian(Jj[1], gj), 1e-12));
  }
}

// ---- TangentAutoDiffCost ------------------------------------------------------------------
// Against the analytic RelativePoseCost: the same residual, and after Ceres's chain rule
// (ambient * PlusJacobian) the same local Jacobians, both exact up to rounding of O(1) entries
// (1e-12).  A block without a Jacobian buffer (constant in Ceres) leaves the other's as it was,
// and no buffers at all evaluates the residual alone.
TYPED_TEST(Costs, TangentAutodiffMatchesAnalytic) {
  using G = TypeParam;
  auto urbg = make_rng(47);
  for (int k = 0; k < 30; ++k) {
    const G xi = G::Random(urbg), xj = G::Random(urbg);
    const G z = xi.between(xj).rplus(random_tangent<G>(urbg, k % 2 == 0 ? 0.3 : 2.9));
    const auto L = TestFixture::random_sqrt_information(urbg);
    const Vector bi = block_of(xi), bj = block_of(xj);
    const liekit::RelativePoseCost<G> analytic(z, L);
    const TangentRelative<G> tangent({z.inverse(), L});
    const auto [ra, Ja] = evaluate(analytic, {bi.data(), bj.data()});
    const auto [rt, Jt] = evaluate(tangent, {bi.data(), bj.data()});
    EXPECT_TRUE(MatrixNear(ra, rt, 1e-13));
    const G gi(Eigen::Map<const G>(bi.data())), gj(Eigen::Map<const G>(bj.data()));
    EXPECT_TRUE(MatrixNear(local_jacobian(Ja[0], gi), local_jacobian(Jt[0], gi), 1e-12));
    EXPECT_TRUE(MatrixNear(local_jacobian(Ja[1], gj), local_jacobian(Jt[1], gj), 1e-12));

    const double* blocks[] = {bi.data(), bj.data()};
    Vector r(G::Dof);
    Eigen::Matrix<double, G::Dof, G::RepSize, Eigen::RowMajor> J1;
    J1.setConstant(7.0);
    double* only_second[] = {nullptr, J1.data()};
    ASSERT_TRUE(tangent.Evaluate(blocks, r.data(), only_second));
    EXPECT_TRUE(MatrixNear(r, ra, 1e-13));
    EXPECT_TRUE(MatrixNear(Eigen::MatrixXd(J1), Jt[1], 0.0));
    Vector r_only(G::Dof);
    ASSERT_TRUE(tangent.Evaluate(blocks, r_only.data(), nullptr));
    EXPECT_TRUE(MatrixNear(r_only, ra, 1e-13));
  }
}

// Against ceres::GradientChecker through the manifolds (numerical derivatives, set up as in
// MatchGradientChecker: 1e-7 relative).
TYPED_TEST(Costs, TangentAutodiffMatchesGradientChecker) {
  using G = TypeParam;
  auto urbg = make_rng(48);
  const CeresManifold<G> manifold;
  const std::vector<const ceres::Manifold*> two = {&manifold, &manifold};
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = 1e-4;
  for (int k = 0; k < 20; ++k) {
    const G xi = G::Random(urbg), xj = G::Random(urbg);
    const G z = xi.between(xj).rplus(random_tangent<G>(urbg, k % 2 == 0 ? 0.3 : 2.9));
    const TangentRelative<G> tangent({z.inverse(), TestFixture::random_sqrt_information(urbg)});
    const Vector bi = block_of(xi), bj = block_of(xj);
    const double* blocks[] = {bi.data(), bj.data()};
    ceres::GradientChecker checker(&tangent, &two, options);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(blocks, 1e-7, &results)) << results.error_log;
  }
}
#endif  // LIEKIT_TEST_REST

TEST(TangentAutoDiff, FunctorFailureIsReported) {
  using liekit::SE2d;
  auto urbg = make_rng(49);
  const SE2d xi = SE2d::Random(urbg), xj = SE2d::Random(urbg);
  TangentRelative<SE2d> tangent({SE2d::Identity(), SE2d::Jacobian::Identity(), true});
  const double* blocks[] = {xi.data(), xj.data()};
  Vector r(3);
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> J0, J1;
  double* jacobians[] = {J0.data(), J1.data()};
  EXPECT_FALSE(tangent.Evaluate(blocks, r.data(), jacobians));
  EXPECT_FALSE(tangent.Evaluate(blocks, r.data(), nullptr));
  tangent.functor().fail = false;
  EXPECT_TRUE(tangent.Evaluate(blocks, r.data(), jacobians));
}

// Blocks of four groups in one Jet: Dof 6 + 3 + 3 + 1 = 13 derivatives, rounded up to whole SIMD
// registers, so each block's slots start at its own offset and the idle ones stay zero.  Checked
// against GradientChecker (1e-7 relative, as above).
struct MixedResidual {
  Eigen::Vector3d z;
  template <class T>
  bool operator()(const Rebind<liekit::SE3d, T>& x, const Rebind<liekit::R3d, T>& p,
                  const Rebind<liekit::S3d, T>& q, const Rebind<liekit::SO2d, T>& a, T* r) const {
    const Eigen::Matrix<T, 3, 1> y = q.act(x.inverse().act(p.coeffs()));
    Eigen::Map<Eigen::Matrix<T, 3, 1>>{r} = y * cos(a.log()(0)) - z.template cast<T>();
    return true;
  }
};

TEST(TangentAutoDiff, MixedBlocksMatchGradientChecker) {
  using Cost = liekit::TangentAutoDiffCost<MixedResidual, 3, liekit::SE3d, liekit::R3d, liekit::S3d,
                                           liekit::SO2d>;
  static_assert(
      liekit::detail::TangentJet<liekit::SE3d, liekit::R3d, liekit::S3d, liekit::SO2d>::N >= 13);
  auto urbg = make_rng(50);
  const CeresManifold<liekit::SE3d> se3;
  const CeresManifold<liekit::R3d> r3;
  const CeresManifold<liekit::S3d> s3;
  const CeresManifold<liekit::SO2d> so2;
  const std::vector<const ceres::Manifold*> manifolds = {&se3, &r3, &s3, &so2};
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = 1e-4;
  for (int k = 0; k < 20; ++k) {
    const Cost cost(MixedResidual{Eigen::Vector3d::Random()});
    const Vector x = block_of(liekit::SE3d::Random(urbg)), p = Vector::Random(3);
    const Vector q = block_of(liekit::S3d::Random(urbg)), a = block_of(liekit::SO2d::Random(urbg));
    const double* blocks[] = {x.data(), p.data(), q.data(), a.data()};
    ceres::GradientChecker checker(&cost, &manifolds, options);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(blocks, 1e-7, &results)) << results.error_log;
  }
}

// ---- a real solve -----------------------------------------------------------------------
ceres::Solver::Options tight_options() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.num_threads = 1;
  return options;
}

// A noisy synthetic SE3 pose graph solved twice by Ceres: on CeresManifold<SE3d> with the
// analytic RelativePoseCost, and on Ceres's EigenQuaternionManifold x EuclideanManifold<3> with
// the same residual through autodiff.  Both must reach the same minimum: the final costs agree
// to 1e-9 relative (both converge to gradient norm ~1e-10 of a cost ~ 1e2) and the poses to 1e-6.
TEST(CeresSolve, SE3PoseGraphMatchesCeresOwnManifolds) {
  using liekit::SE3d;
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 60;
  opt.poses_per_lap = 20;
  opt.seed = 7;
  const auto graph = liekit::posegraph::make_synthetic_graph<SE3d>(opt);

  using Blocks = std::vector<Eigen::Matrix<double, 7, 1>>;
  Blocks ours, theirs;
  for (const SE3d& x : graph.initial) {
    ours.push_back(block_of(x));
    theirs.push_back(block_of(x));
  }

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  CeresManifold<SE3d> se3;  // SetManifold takes a non-const pointer
  ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::EigenQuaternionManifold> product;

  ceres::Problem a(po), b(po);
  for (const auto& e : graph.edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    a.AddResidualBlock(new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information),
                       nullptr, ours[i].data(), ours[j].data());
    b.AddResidualBlock(
        liekit::RelativePoseResidual<SE3d>::create(e.measurement, e.sqrt_information), nullptr,
        theirs[i].data(), theirs[j].data());
  }
  for (std::size_t k = 0; k < ours.size(); ++k) {
    a.SetManifold(ours[k].data(), &se3);
    b.SetManifold(theirs[k].data(), &product);
  }
  a.SetParameterBlockConstant(ours[0].data());
  b.SetParameterBlockConstant(theirs[0].data());

  ceres::Solver::Summary sa, sb;
  ceres::Solve(tight_options(), &a, &sa);
  ceres::Solve(tight_options(), &b, &sb);
  ASSERT_TRUE(sa.IsSolutionUsable()) << sa.FullReport();
  ASSERT_TRUE(sb.IsSolutionUsable()) << sb.FullReport();
  EXPECT_LT(sa.final_cost, 0.1 * sa.initial_cost);  // dead reckoning: ~40x the minimum here
  EXPECT_NEAR(sa.final_cost, sb.final_cost, 1e-9 * sb.final_cost) << sa.BriefReport() << "\n"
                                                                  << sb.BriefReport();
  // chi^2 of the minimum: about (residuals - free dofs) / 2 for correctly weighted noise
  const double dof = 6.0 * (static_cast<double>(graph.edges.size()) - (ours.size() - 1.0));
  EXPECT_GT(sa.final_cost, 0.25 * dof);
  EXPECT_LT(sa.final_cost, 1.0 * dof);
  // the solution is closer to the truth than dead reckoning
  double err_initial = 0, err_solved = 0;
  for (std::size_t k = 0; k < ours.size(); ++k) {
    err_initial += (graph.initial[k].translation() - graph.truth[k].translation()).squaredNorm();
    err_solved += (ours[k].head<3>() - graph.truth[k].translation()).squaredNorm();
  }
  EXPECT_LT(err_solved, 0.25 * err_initial);
  for (std::size_t k = 0; k < ours.size(); ++k) {
    const SE3d x(Eigen::Map<const SE3d>(ours[k].data()));
    const SE3d y(Eigen::Map<const SE3d>(theirs[k].data()));
    EXPECT_LT(x.rminus(y).norm(), 1e-6) << "pose " << k;
  }
}

// The same graph with TangentAutoDiffCost in place of the analytic cost, both on
// CeresManifold<SE3d>: the same minimum, final costs to 1e-9 relative and poses to 1e-6.
TEST(CeresSolve, TangentAutodiffPoseGraphMatchesAnalytic) {
  using liekit::SE3d;
  liekit::posegraph::SyntheticOptions opt;
  opt.num_poses = 40;
  opt.poses_per_lap = 20;
  opt.seed = 8;
  const auto graph = liekit::posegraph::make_synthetic_graph<SE3d>(opt);
  std::vector<Eigen::Matrix<double, 7, 1>> analytic, tangent;
  for (const SE3d& x : graph.initial) {
    analytic.push_back(block_of(x));
    tangent.push_back(block_of(x));
  }
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  CeresManifold<SE3d> se3;
  ceres::Problem a(po), b(po);
  for (const auto& e : graph.edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    a.AddResidualBlock(new liekit::RelativePoseCost<SE3d>(e.measurement, e.sqrt_information),
                       nullptr, analytic[i].data(), analytic[j].data());
    b.AddResidualBlock(new TangentRelative<SE3d>({e.measurement.inverse(), e.sqrt_information}),
                       nullptr, tangent[i].data(), tangent[j].data());
  }
  for (std::size_t k = 0; k < analytic.size(); ++k) {
    a.SetManifold(analytic[k].data(), &se3);
    b.SetManifold(tangent[k].data(), &se3);
  }
  a.SetParameterBlockConstant(analytic[0].data());
  b.SetParameterBlockConstant(tangent[0].data());
  ceres::Solver::Summary sa, sb;
  ceres::Solve(tight_options(), &a, &sa);
  ceres::Solve(tight_options(), &b, &sb);
  ASSERT_TRUE(sa.IsSolutionUsable()) << sa.FullReport();
  ASSERT_TRUE(sb.IsSolutionUsable()) << sb.FullReport();
  EXPECT_LT(sb.final_cost, 0.1 * sb.initial_cost);
  EXPECT_NEAR(sa.final_cost, sb.final_cost, 1e-9 * sa.final_cost);
  for (std::size_t k = 0; k < analytic.size(); ++k) {
    const SE3d x(Eigen::Map<const SE3d>(analytic[k].data()));
    const SE3d y(Eigen::Map<const SE3d>(tangent[k].data()));
    EXPECT_LT(x.rminus(y).norm(), 1e-6) << "pose " << k;
  }
}

}  // namespace test_ceres

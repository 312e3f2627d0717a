// B-splines over ceres::Jet (spline/bspline.hpp, evaluate_dual): the Jets' derivative parts of
// x(t), vel and acc against central differences of the double spline, for control points whose
// Jets are tangent perturbations (forward mode over (K + 1) Dof coordinates) and for raw
// coefficient Jets as ceres::AutoDiffCostFunction makes them; the residual under both Ceres
// autodiff costs (AutoDiffCostFunction and liekit::TangentAutoDiffCost).
#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <utility>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/liekit.hpp"
#include "liekit/spline.hpp"

namespace test_spline_jet {

using liekit::Rebind;

template <int K_, class G_>
struct Case {
  static constexpr int K = K_;
  using G = G_;
};

template <class C>
class SplineJet : public ::testing::Test {};

// Kept short: each case instantiates the spline and a Ceres cost over Jets of up to 36
// derivatives, the heaviest compilation of the suite.
#ifdef LIEKIT_TEST_LITE
using Cases = ::testing::Types<Case<3, liekit::SO3d>>;
#else
using Cases = ::testing::Types<Case<1, liekit::SO3d>, Case<3, liekit::SO3d>, Case<2, liekit::SE2d>,
                               Case<3, liekit::SE3d>>;
#endif
TYPED_TEST_SUITE(SplineJet, Cases);

template <int K, class G>
std::array<G, K + 1> random_window(std::mt19937_64& urbg) {
  std::normal_distribution<double> normal;
  std::array<G, K + 1> x;
  x[0] = G::Random(urbg);
  for (int a = 1; a <= K; ++a) {
    typename G::Tangent d;
    for (int k = 0; k < G::Dof; ++k) d(k) = 0.4 * normal(urbg);
    x[a] = x[a - 1] + d;
  }
  return x;
}

// Control point a over Jets: x_a exp(d_a), with d_a's Jets the unit vectors of block a of the
// (K + 1) Dof tangent coordinates (forward mode over the control points' tangents).
template <int K, class G>
auto tangent_jets(const std::array<G, K + 1>& x) {
  using Jet = ceres::Jet<double, (K + 1) * G::Dof>;
  std::array<Rebind<G, Jet>, K + 1> out;
  for (int a = 0; a <= K; ++a) {
    Eigen::Matrix<Jet, G::Dof, 1> d;
    for (int k = 0; k < G::Dof; ++k) d(k) = Jet(0.0, a * G::Dof + k);
    out[a] = x[a].template cast<Jet>().rplus(d);
  }
  return out;
}

// The tangent part (Dof x N) of a Jet group element: M(value) times its coefficients' parts.
template <class G, class GJ>
Eigen::MatrixXd tangent_part(const GJ& x) {
  typename G::Coeffs c;
  Eigen::MatrixXd D(G::RepSize, x.coeffs()(0).v.size());
  for (int i = 0; i < G::RepSize; ++i) {
    c(i) = x.coeffs()(i).a;
    D.row(i) = x.coeffs()(i).v.transpose();
  }
  return G::from_coeffs_unchecked(c).ambient_minus_jacobian() * D;
}

template <class Vec>
Eigen::MatrixXd parts(const Vec& v) {
  Eigen::MatrixXd D(v.size(), v(0).v.size());
  for (int i = 0; i < v.size(); ++i) D.row(i) = v(i).v.transpose();
  return D;
}

template <class Vec>
Eigen::VectorXd values(const Vec& v) {
  Eigen::VectorXd out(v.size());
  for (int i = 0; i < v.size(); ++i) out(i) = v(i).a;
  return out;
}

// Central differences of x(t) (-) x, vel and acc of eval_segment in the tangent coordinates of
// the K + 1 control points.  h = 1e-6: truncation ~h^2 and rounding ~eps / h, both below 1e-9.
template <int K, class G>
std::array<Eigen::MatrixXd, 3> differences(const std::array<G, K + 1>& x, double u, double dt) {
  using Spline = liekit::spline::BSpline<K, G>;
  constexpr int N = (K + 1) * G::Dof;
  const double h = 1e-6;
  typename G::Tangent vel0, acc0;
  const G y0 = Spline::eval_segment(x, u, dt, &vel0, &acc0);
  std::array<Eigen::MatrixXd, 3> d;
  for (auto& m : d) m.resize(G::Dof, N);
  for (int col = 0; col < N; ++col) {
    std::array<typename G::Tangent, 2> vel, acc;
    std::array<G, 2> y;
    for (int side = 0; side < 2; ++side) {
      std::array<G, K + 1> xs = x;
      typename G::Tangent e = G::Tangent::Zero();
      e(col % G::Dof) = side == 0 ? h : -h;
      xs[col / G::Dof] = xs[col / G::Dof] + e;
      y[side] = Spline::eval_segment(xs, u, dt, &vel[side], &acc[side]);
    }
    d[0].col(col) = (y[0].rminus(y0) - y[1].rminus(y0)) / (2 * h);
    d[1].col(col) = (vel[0] - vel[1]) / (2 * h);
    d[2].col(col) = (acc[0] - acc[1]) / (2 * h);
  }
  return d;
}

// Forward mode over the tangent coordinates (tangent_jets).  The spline's Jets carry the analytic
// Jacobians; they must equal the differences to 1e-6 (relative to the Jacobians' size, about 1: the
// differences are good to ~1e-9, so this leaves room only for a wrong chain rule).
TYPED_TEST(SplineJet, TangentJetsMatchDifferences) {
  constexpr int K = TypeParam::K;
  using G = typename TypeParam::G;
  constexpr int N = (K + 1) * G::Dof;
  using Jet = ceres::Jet<double, N>;
  using GJ = Rebind<G, Jet>;
  std::mt19937_64 urbg(7);
  for (int trial = 0; trial < 4; ++trial) {
    const auto x = random_window<K, G>(urbg);
    const double u = std::uniform_real_distribution<double>(0, 1)(urbg), dt = 0.3;
    const std::array<GJ, K + 1> xj = tangent_jets<K>(x);
    typename GJ::Tangent vel, acc;
    const GJ y = liekit::spline::BSpline<K, GJ>::eval_segment(xj, u, dt, &vel, &acc);

    typename G::Tangent vel0, acc0;
    const G y0 = liekit::spline::BSpline<K, G>::eval_segment(x, u, dt, &vel0, &acc0);
    const auto fd = differences<K, G>(x, u, dt);
    typename G::Coeffs c;
    for (int i = 0; i < G::RepSize; ++i) c(i) = y.coeffs()(i).a;
    EXPECT_LT((c - y0.coeffs()).norm(), 1e-12) << "value, trial " << trial;
    EXPECT_LT((values(vel) - vel0).norm(), 1e-12) << "vel, trial " << trial;
    EXPECT_LT((values(acc) - acc0).norm(), 1e-12) << "acc, trial " << trial;
    EXPECT_LT((tangent_part<G>(y) - fd[0]).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
    EXPECT_LT((parts(vel) - fd[1]).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd[1].norm()))
        << "trial " << trial;
    EXPECT_LT((parts(acc) - fd[2]).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd[2].norm()))
        << "trial " << trial;
  }
}

// The spline object over Jet control points (non-uniform knots, member eval) takes the same
// path: its Jets equal those of eval_segment's recursion on the values, differentiated by
// central differences as above.
TYPED_TEST(SplineJet, SplineObjectOverJets) {
  constexpr int K = TypeParam::K;
  using G = typename TypeParam::G;
  constexpr int N = (K + 1) * G::Dof;
  using Jet = ceres::Jet<double, N>;
  using GJ = Rebind<G, Jet>;
  std::mt19937_64 urbg(11);
  const auto x = random_window<K, G>(urbg);
  std::vector<double> knots(2 * K + 2);
  for (int j = 0; j < 2 * K + 2; ++j) knots[static_cast<std::size_t>(j)] = 0.3 * j + 0.05 * (j % 3);
  const std::array<GJ, K + 1> xj = tangent_jets<K>(x);
  const std::vector<GJ> ctrl(xj.begin(), xj.end());
  const liekit::spline::BSpline<K, GJ> spline(knots, ctrl);
  const double t = 0.5 * (spline.t_min() + spline.t_max());
  typename GJ::Tangent vel;
  const GJ y = spline.eval(t, &vel);

  std::vector<G> ctrl0(x.begin(), x.end());
  const liekit::spline::BSpline<K, G> spline0(knots, ctrl0);
  typename G::Tangent vel0;
  const G y0 = spline0.eval(t, &vel0);
  const double h = 1e-6;
  for (int col = 0; col < N; ++col) {
    std::array<G, 2> ys;
    std::array<typename G::Tangent, 2> vs;
    for (int side = 0; side < 2; ++side) {
      std::vector<G> c = ctrl0;
      typename G::Tangent e = G::Tangent::Zero();
      e(col % G::Dof) = side == 0 ? h : -h;
      c[static_cast<std::size_t>(col / G::Dof)] = c[static_cast<std::size_t>(col / G::Dof)] + e;
      ys[side] = liekit::spline::BSpline<K, G>(knots, c).eval(t, &vs[side]);
    }
    const typename G::Tangent dx = (ys[0].rminus(y0) - ys[1].rminus(y0)) / (2 * h);
    const typename G::Tangent dv = (vs[0] - vs[1]) / (2 * h);
    EXPECT_LT((tangent_part<G>(y).col(col) - dx).cwiseAbs().maxCoeff(), 1e-6) << "column " << col;
    EXPECT_LT((parts(vel).col(col) - dv).cwiseAbs().maxCoeff(), 1e-6 * (1 + dv.norm()))
        << "column " << col;
  }
}

// A residual r = log(z^-1 x(t)) under Ceres's autodiff, in the functor's two signatures: over
// the raw blocks for ceres::AutoDiffCostFunction (Jets over the raw coefficients, off-group
// directions included), and over the blocks as groups for liekit::TangentAutoDiffCost (Jets over
// the tangents, widths rounded up to whole SIMD registers: 9 becomes 10 for K = 2 on SE2 with
// SSE2, 12 with AVX).  After the evaluator's product with the manifold's PlusJacobian, both must
// give the analytic right Jacobian dr_expinv(r) J_a, to 1e-9 (exact up to rounding of O(1)
// entries).
template <int K, class G>
struct Residual {
  template <class T>
  bool residual(const std::array<Rebind<G, T>, K + 1>& w, T* r) const {
    using GT = Rebind<G, T>;
    const GT x = liekit::spline::BSpline<K, GT>::eval_segment(w, u, dt);
    Eigen::Map<typename GT::Tangent>{r} = (z_inv * x).log();
    return true;
  }
  G z_inv;
  double u = 0, dt = 0;
};

template <std::size_t, class T>
using Element = T;

template <int K, class G, class Blocks>
struct Functors;
template <int K, class G, std::size_t... A>
struct Functors<K, G, std::index_sequence<A...>> {
  struct Raw : Residual<K, G> {
    template <class T>
    bool operator()(Element<A, const T*>... x, T* r) const {
      return this->residual(
          std::array<Rebind<G, T>, K + 1>{Rebind<G, T>(Eigen::Map<const Rebind<G, T>>(x))...}, r);
    }
  };
  struct Groups : Residual<K, G> {
    template <class T>  // T is deduced from r
    bool operator()(const Element<A, Rebind<G, T>>&... x, T* r) const {
      return this->residual(std::array<Rebind<G, T>, K + 1>{x...}, r);
    }
  };
  static constexpr int Block(std::size_t) { return G::RepSize; }
  using Autodiff = ceres::AutoDiffCostFunction<Raw, G::Dof, Block(A)...>;
  using Tangent = liekit::TangentAutoDiffCost<Groups, G::Dof, Element<A, G>...>;
};

TYPED_TEST(SplineJet, CeresAutoDiffEqualsTheAnalyticResidual) {
  constexpr int K = TypeParam::K;
  using G = typename TypeParam::G;
  using F = Functors<K, G, std::make_index_sequence<K + 1>>;
  std::mt19937_64 urbg(3);
  auto x = random_window<K, G>(urbg);
  Residual<K, G> setup;
  setup.z_inv = (x[K / 2] + G::Tangent::Constant(0.1)).inverse();
  setup.u = 0.37;
  setup.dt = 0.2;
  auto* raw = new typename F::Raw;
  static_cast<Residual<K, G>&>(*raw) = setup;
  typename F::Autodiff autodiff(raw);
  typename F::Groups groups;
  static_cast<Residual<K, G>&>(groups) = setup;
  typename F::Tangent tangent(groups);

  typename liekit::spline::BSpline<K, G>::Jacobians J;
  const G y = liekit::spline::BSpline<K, G>::eval_segment(x, 0.37, 0.2, nullptr, nullptr, &J);
  typename G::Jacobian dlog;
  const typename G::Tangent r0 = (setup.z_inv * y).log(&dlog);
  const liekit::CeresManifold<G> manifold;
  std::array<const double*, K + 1> blocks;
  for (int a = 0; a <= K; ++a) blocks[a] = x[a].coeffs().data();
  for (const ceres::CostFunction* cost : {static_cast<const ceres::CostFunction*>(&autodiff),
                                          static_cast<const ceres::CostFunction*>(&tangent)}) {
    using Ambient = Eigen::Matrix<double, G::Dof, G::RepSize, Eigen::RowMajor>;
    std::array<Ambient, K + 1> ambient;
    std::array<double*, K + 1> jac;
    for (int a = 0; a <= K; ++a) jac[a] = ambient[a].data();
    typename G::Tangent r;
    ASSERT_TRUE(cost->Evaluate(blocks.data(), r.data(), jac.data()));
    EXPECT_LT((r - r0).norm(), 1e-12);
    for (int a = 0; a <= K; ++a) {
      Eigen::Matrix<double, G::Dof, G::Dof, Eigen::RowMajor> local;
      manifold.RightMultiplyByPlusJacobian(blocks[a], G::Dof, ambient[a].data(), local.data());
      const typename G::Jacobian expected = dlog * J.value[a];
      EXPECT_LT((local - expected).cwiseAbs().maxCoeff(), 1e-9) << "block " << a;
    }
  }
}

}  // namespace test_spline_jet

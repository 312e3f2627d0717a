// Cumulative B-spline evaluation (spline/bspline.hpp) on uniform SO3 and SE3 splines of degree 3
// and 5, each beside one exp of the same group measured in the same run, so that every figure
// reads as "cost in exp calls" (benchmarks/spline_units.py prints that table).
//
//   <G>/K<k>/exp                 G::exp of a random tangent (the unit)
//   <G>/K<k>/value               x(t) on a built spline (its v_j = log(x_{j-1}^-1 x_j) are
//                                computed once at construction)
//   <G>/K<k>/value_vel_acc       x(t), body velocity and acceleration in one pass
//   <G>/K<k>/value_jac           x(t) and its Jacobians with respect to the K + 1 control points
//   <G>/K<k>/all                 x(t), vel, acc and the Jacobians of all three
//   <G>/K<k>/segment_value_jac   eval_segment from K + 1 control points: the K logs included,
//                                as a fitting residual evaluates it
//   <G>/K<k>/residual_analytic   r = log(z^-1 x(t)) and its Jacobians (K + 1 blocks) from the
//                                control points, analytic: eval_segment + log with dr_expinv
//   <G>/K<k>/residual_tangent    the same residual as a Ceres user writes it, under
//                                liekit::TangentAutoDiffCost (Jets over the (K + 1) Dof tangent
//                                coordinates of the control points), then the PlusJacobian
//                                products Ceres' evaluator applies
//   <G>/K<k>/residual_ceres      the same functor under ceres::AutoDiffCostFunction over the raw
//                                blocks (Jets over all (K + 1) RepSize coefficients), then the
//                                PlusJacobian products
#include <benchmark/benchmark.h>
#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>

#include <array>
#include <random>
#include <utility>
#include <vector>

#include "liekit/ceres.hpp"
#include "liekit/liekit.hpp"
#include "liekit/optim/problem.hpp"
#include "liekit/spline.hpp"

namespace {

using liekit::SE3d;
using liekit::SO3d;

constexpr int kSamples = 256;  // cycled through, so that no result is constant-folded

template <class G>
std::vector<G> random_walk(int n, std::mt19937_64& urbg) {
  std::normal_distribution<double> normal;
  std::vector<G> x{G::Random(urbg)};
  for (int i = 1; i < n; ++i) {
    typename G::Tangent a;
    for (int k = 0; k < G::Dof; ++k) a(k) = 0.5 * normal(urbg);
    x.push_back(x.back().rplus(a));
  }
  return x;
}

template <int K, class G>
struct Fixture {
  std::mt19937_64 urbg{42};
  liekit::spline::BSpline<K, G> spline{0.0, 0.1, random_walk<G>(40, urbg)};
  std::array<double, kSamples> t;
  std::array<typename G::Tangent, kSamples> tangents;
  Fixture() {
    std::uniform_real_distribution<double> ut(spline.t_min(), spline.t_max());
    std::normal_distribution<double> normal;
    for (int s = 0; s < kSamples; ++s) {
      t[s] = ut(urbg);
      for (int k = 0; k < G::Dof; ++k) tangents[s](k) = normal(urbg);
    }
  }
  // The K + 1 control points of the segment holding t[s] and the u there.
  std::array<G, K + 1> window(int s, double& u) const {
    const double x = (t[s] - spline.t_min()) / 0.1;
    const int seg = std::min(static_cast<int>(x), spline.num_control_points() - K - 1);
    u = x - seg;
    std::array<G, K + 1> w;
    for (int a = 0; a <= K; ++a) w[a] = spline.control_points()[static_cast<std::size_t>(seg + a)];
    return w;
  }
};

template <int K, class G>
void exp_unit(benchmark::State& state) {
  Fixture<K, G> f;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(G::exp(f.tangents[s]));
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void value(benchmark::State& state) {
  Fixture<K, G> f;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.spline(f.t[s]));
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void value_vel_acc(benchmark::State& state) {
  Fixture<K, G> f;
  typename G::Tangent vel, acc;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.spline.eval(f.t[s], &vel, &acc));
    benchmark::DoNotOptimize(vel);
    benchmark::DoNotOptimize(acc);
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void value_jac(benchmark::State& state) {
  Fixture<K, G> f;
  typename liekit::spline::BSpline<K, G>::Jacobians J;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.spline.eval(f.t[s], nullptr, nullptr, J));
    benchmark::DoNotOptimize(J);
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void all(benchmark::State& state) {
  Fixture<K, G> f;
  typename liekit::spline::BSpline<K, G>::Jacobians J;
  typename G::Tangent vel, acc;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.spline.eval(f.t[s], &vel, &acc, J));
    benchmark::DoNotOptimize(J);
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void segment_value_jac(benchmark::State& state) {
  Fixture<K, G> f;
  std::array<std::array<G, K + 1>, kSamples> windows;
  std::array<double, kSamples> u;
  for (int s = 0; s < kSamples; ++s) windows[s] = f.window(s, u[s]);
  typename liekit::spline::BSpline<K, G>::Jacobians J;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        liekit::spline::BSpline<K, G>::eval_segment(windows[s], u[s], 0.1, nullptr, nullptr, &J));
    benchmark::DoNotOptimize(J);
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void residual_analytic(benchmark::State& state) {
  Fixture<K, G> f;
  std::array<std::array<G, K + 1>, kSamples> windows;
  std::array<double, kSamples> u;
  for (int s = 0; s < kSamples; ++s) windows[s] = f.window(s, u[s]);
  const G z_inv = G::Random(f.urbg).inverse();
  typename liekit::spline::BSpline<K, G>::Jacobians J;
  std::array<typename G::Jacobian, K + 1> dr;
  int s = 0;
  for (auto _ : state) {
    const G x =
        liekit::spline::BSpline<K, G>::eval_segment(windows[s], u[s], 0.1, nullptr, nullptr, &J);
    typename G::Jacobian dlog;
    const typename G::Tangent r = (z_inv * x).log(&dlog);
    for (int a = 0; a <= K; ++a) dr[a].noalias() = dlog * J.value[a];
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(dr);
    s = (s + 1) % kSamples;
  }
}

// r = log(z^-1 x(t)) as a Ceres user writes it: one functor, templated on the scalar, from the
// K + 1 control points of the segment.
template <int K, class G>
struct SplineResidual {
  template <class T>
  bool residual(const std::array<liekit::Rebind<G, T>, K + 1>& w, T* r) const {
    using GT = liekit::Rebind<G, T>;
    const GT x = liekit::spline::BSpline<K, GT>::eval_segment(w, u, 0.1);
    Eigen::Map<typename GT::Tangent>{r} = (z_inv * x).log();
    return true;
  }
  G z_inv;
  double u;
};

template <std::size_t, class T>
using Element = T;

// The functor in the two signatures: over the raw blocks, read as Eigen::Map<const G<T>>, for
// ceres::AutoDiffCostFunction (Jets over all (K + 1) RepSize coefficients); and over the blocks
// as groups, for liekit::TangentAutoDiffCost (Jets over the (K + 1) Dof tangent coordinates).
template <int K, class G, class Blocks>
struct CeresCost;
template <int K, class G, std::size_t... A>
struct CeresCost<K, G, std::index_sequence<A...>> {
  static constexpr int block(std::size_t) { return G::RepSize; }
  struct Raw : SplineResidual<K, G> {
    template <class T>
    bool operator()(Element<A, const T*>... x, T* r) const {
      using GT = liekit::Rebind<G, T>;
      return this->residual(std::array<GT, K + 1>{GT(Eigen::Map<const GT>(x))...}, r);
    }
  };
  struct Groups : SplineResidual<K, G> {
    template <class T>  // T is deduced from r: the groups' Rebind is not deducible
    bool operator()(const Element<A, liekit::Rebind<G, T>>&... x, T* r) const {
      return this->residual(std::array<liekit::Rebind<G, T>, K + 1>{x...}, r);
    }
  };
  using Autodiff = ceres::AutoDiffCostFunction<Raw, G::Dof, block(A)...>;
  using Tangent = liekit::TangentAutoDiffCost<Groups, G::Dof, Element<A, G>...>;
};

// The residual under a Ceres cost, then each block's ambient Jacobian times the manifold's
// PlusJacobian, as Ceres' evaluator does.
template <int K, class G, class Cost, class Functor>
void run_ceres_cost(benchmark::State& state, Cost& cost, Functor& functor) {
  Fixture<K, G> f;
  std::array<std::array<G, K + 1>, kSamples> windows;
  std::array<double, kSamples> u;
  for (int s = 0; s < kSamples; ++s) windows[s] = f.window(s, u[s]);
  functor.z_inv = G::Random(f.urbg).inverse();
  const liekit::CeresManifold<G> manifold;
  using Ambient = Eigen::Matrix<double, G::Dof, G::RepSize, Eigen::RowMajor>;
  using Tangent = Eigen::Matrix<double, G::Dof, G::Dof, Eigen::RowMajor>;
  std::array<Ambient, K + 1> ambient;
  std::array<Tangent, K + 1> dr;
  std::array<double*, K + 1> jac;
  for (int a = 0; a <= K; ++a) jac[a] = ambient[a].data();
  typename G::Tangent r;
  int s = 0;
  for (auto _ : state) {
    std::array<const double*, K + 1> blocks;
    for (int a = 0; a <= K; ++a) blocks[a] = windows[s][a].coeffs().data();
    functor.u = u[s];
    cost.Evaluate(blocks.data(), r.data(), jac.data());
    for (int a = 0; a <= K; ++a)
      manifold.RightMultiplyByPlusJacobian(blocks[a], G::Dof, ambient[a].data(), dr[a].data());
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(dr);
    s = (s + 1) % kSamples;
  }
}

template <int K, class G>
void residual_ceres(benchmark::State& state) {
  using Info = CeresCost<K, G, std::make_index_sequence<K + 1>>;
  auto* functor = new typename Info::Raw;
  typename Info::Autodiff cost(functor);
  run_ceres_cost<K, G>(state, cost, *functor);
}

template <int K, class G>
void residual_tangent(benchmark::State& state) {
  using Info = CeresCost<K, G, std::make_index_sequence<K + 1>>;
  typename Info::Tangent cost{typename Info::Groups{}};
  run_ceres_cost<K, G>(state, cost, cost.functor());
}

template <int K, class G>
void register_all(const char* group) {
  const std::string p = std::string(group) + "/K" + std::to_string(K) + "/";
  benchmark::RegisterBenchmark((p + "exp").c_str(), exp_unit<K, G>);
  benchmark::RegisterBenchmark((p + "value").c_str(), value<K, G>);
  benchmark::RegisterBenchmark((p + "value_vel_acc").c_str(), value_vel_acc<K, G>);
  benchmark::RegisterBenchmark((p + "value_jac").c_str(), value_jac<K, G>);
  benchmark::RegisterBenchmark((p + "all").c_str(), all<K, G>);
  benchmark::RegisterBenchmark((p + "segment_value_jac").c_str(), segment_value_jac<K, G>);
  benchmark::RegisterBenchmark((p + "residual_analytic").c_str(), residual_analytic<K, G>);
  benchmark::RegisterBenchmark((p + "residual_tangent").c_str(), residual_tangent<K, G>);
  benchmark::RegisterBenchmark((p + "residual_ceres").c_str(), residual_ceres<K, G>);
}

// The residual rows on S3, the unit-quaternion rotations (4 coefficients a block, where SO3 stores
// the 9 of the matrix): the representation basalt's Sophus SO3 uses, so its autodiff Jets are as
// wide as basalt's.
template <int K, class G>
void register_residuals(const char* group) {
  const std::string p = std::string(group) + "/K" + std::to_string(K) + "/";
  benchmark::RegisterBenchmark((p + "exp").c_str(), exp_unit<K, G>);
  benchmark::RegisterBenchmark((p + "residual_analytic").c_str(), residual_analytic<K, G>);
  benchmark::RegisterBenchmark((p + "residual_tangent").c_str(), residual_tangent<K, G>);
  benchmark::RegisterBenchmark((p + "residual_ceres").c_str(), residual_ceres<K, G>);
}

}  // namespace

int main(int argc, char** argv) {
  register_all<3, SO3d>("SO3");
  register_all<5, SO3d>("SO3");
  register_residuals<3, liekit::S3d>("S3");
  register_residuals<5, liekit::S3d>("S3");
  register_all<3, SE3d>("SE3");
  register_all<5, SE3d>("SE3");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// Micro-benchmarks of the core groups, with Eigen baselines measured in the same run.
//
// Every benchmark cycles through kN pre-generated inputs (bench_inputs.hpp: seeded, shared
// with bench_peers) and hands each result to keep().  Consecutive iterations are independent,
// so the figures are throughput (what a solver's residual loop sees), for liekit and for the
// baselines alike.  benchmarks/ratios.py turns the JSON output into ratios to
// Eigen/quat_product; bench_peers compares the same operations with Sophus, manif and smooth.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "bench_inputs.hpp"
#include "liekit/liekit.hpp"

namespace {

using liekit_bench::keep;
using liekit_bench::kN;

// The benchmark loop shared by every entry: op(inputs, i) for i cycling through the arrays.
template <class In, class Op>
void run(benchmark::State& state, const In& in, Op op) {
  std::size_t i = 0;
  for (auto _ : state) {
    op(in, i);
    i = (i + 1) & (kN - 1);
  }
}

template <class Fn>
void add(const std::string& name, Fn fn) {
  benchmark::RegisterBenchmark(name.c_str(), std::move(fn));
}

// ---- inputs ------------------------------------------------------------------------------
template <class G>
struct Inputs {
  std::vector<G> x, y;
  std::vector<typename G::Tangent> a;
  std::vector<typename G::Point> p;

  Inputs() {
    constexpr liekit::TangentBlock rot = G::Kernel::rotation;
    const auto& s = liekit_bench::samples<G::Dof, G::PointDim, rot.offset, rot.size>();
    for (std::size_t k = 0; k < kN; ++k) {
      a.push_back(s.a[k]);
      x.push_back(G::exp(s.xa[k]));
      y.push_back(G::exp(s.ya[k]));
      p.push_back(s.p[k]);
    }
  }
};

template <class G>
const Inputs<G>& inputs() {
  static const Inputs<G> in;
  return in;
}

// ---- the table of group operations -------------------------------------------------------
template <class G>
void register_group(const std::string& group) {
  using In = Inputs<G>;
  using J = typename G::Jacobian;
  const auto op = [&group](const char* name, auto body) {
    add(group + "/" + name, [body](benchmark::State& state) { run(state, inputs<G>(), body); });
  };
  op("exp", [](const In& in, std::size_t i) { keep(G::exp(in.a[i])); });
  op("log", [](const In& in, std::size_t i) { keep(in.x[i].log()); });
  op("compose", [](const In& in, std::size_t i) { keep(in.x[i] * in.y[i]); });
  op("inverse", [](const In& in, std::size_t i) { keep(in.x[i].inverse()); });
  op("act", [](const In& in, std::size_t i) { keep(in.x[i].act(in.p[i])); });
  op("Ad", [](const In& in, std::size_t i) { keep(in.x[i].Ad()); });
  op("dr_exp", [](const In& in, std::size_t i) { keep(G::dr_exp(in.a[i])); });
  op("dr_expinv", [](const In& in, std::size_t i) { keep(G::dr_expinv(in.a[i])); });
  op("compose_jac", [](const In& in, std::size_t i) {
    J Jx, Jy;
    keep(in.x[i].compose(in.y[i], &Jx, &Jy), Jx, Jy);
  });
  op("act_jac", [](const In& in, std::size_t i) {
    typename G::PointJacobian Jx;
    typename G::PointMatrix Jp;
    keep(in.x[i].act(in.p[i], &Jx, &Jp), Jx, Jp);
  });
  op("rplus", [](const In& in, std::size_t i) { keep(in.x[i].rplus(in.a[i])); });
  op("rplus_jac", [](const In& in, std::size_t i) {
    J Jx, Ja;
    keep(in.x[i].rplus(in.a[i], &Jx, &Ja), Jx, Ja);
  });
  op("rminus", [](const In& in, std::size_t i) { keep(in.x[i].rminus(in.y[i])); });
  op("rminus_jac", [](const In& in, std::size_t i) {
    J Jx, Jy;
    keep(in.x[i].rminus(in.y[i], &Jx, &Jy), Jx, Jy);
  });
}

// ---- Eigen baselines, on the same rotations as S3 / SO3 ----------------------------------
struct EigenInputs {
  std::vector<Eigen::Quaterniond> q, r;
  std::vector<Eigen::Matrix3d> A, B;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::AngleAxisd> aa;

  EigenInputs() {
    const auto& s3 = inputs<liekit::S3d>();
    const auto& so3 = inputs<liekit::SO3d>();
    for (std::size_t k = 0; k < kN; ++k) {
      q.push_back(s3.x[k].quaternion());
      r.push_back(s3.y[k].quaternion());
      A.push_back(so3.x[k].matrix());
      B.push_back(so3.y[k].matrix());
      p.push_back(so3.p[k]);
      const double angle = so3.a[k].norm();
      aa.emplace_back(angle, so3.a[k] / angle);
    }
  }
};

void register_eigen() {
  using In = EigenInputs;
  const auto op = [](const char* name, auto body) {
    add(std::string("Eigen/") + name, [body](benchmark::State& state) {
      static const EigenInputs in;
      run(state, in, body);
    });
  };
  op("quat_product", [](const In& in, std::size_t i) { keep(in.q[i] * in.r[i]); });
  op("quat_act", [](const In& in, std::size_t i) { keep(in.q[i] * in.p[i]); });
  op("mat3_product", [](const In& in, std::size_t i) { keep((in.A[i] * in.B[i]).eval()); });
  op("angleaxis_to_quat", [](const In& in, std::size_t i) { keep(Eigen::Quaterniond(in.aa[i])); });
}

}  // namespace

int main(int argc, char** argv) {
  register_eigen();
  register_group<liekit::U1d>("U1");
  register_group<liekit::SO2d>("SO2");
  register_group<liekit::S3d>("S3");
  register_group<liekit::SO3d>("SO3");
  register_group<liekit::SE2d>("SE2");
  register_group<liekit::SE3d>("SE3");
  register_group<liekit::SE23d>("SE23");
  register_group<liekit::RxSO3d>("RxSO3");
  register_group<liekit::Sim3d>("Sim3");
  register_group<liekit::SGal3d>("SGal3");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// bench_spline_peers, basalt's side: basalt-headers' So3Spline on Sophus SO3 (the Sophus basalt
// pins); see common.hpp.
#include <basalt/spline/so3_spline.h>
#include <benchmark/benchmark.h>

#include <string>

#include "common.hpp"

namespace spline_peers {
namespace {

template <int K>
struct Data {
  using Spline = basalt::So3Spline<K + 1>;
  Spline spline{kDtNs, 0};
  explicit Data(const Inputs& in) {
    for (const auto& q : in.ctrl) spline.knotsPushBack(Sophus::SO3d(Eigen::Quaterniond(q)));
  }
  static const Data& get() {
    static const Data d(inputs(K));
    return d;
  }
};

enum class Figure { value, value_vel_acc, value_jac, all };

// basalt's calls for each figure: its evaluate gives x(t) (and the value Jacobians), its
// accelerationBody gives acc, vel (and their Jacobians).
template <int K>
struct Eval {
  typename Data<K>::Spline::JacobianStruct J_value, J_vel, J_acc;
  Eigen::Vector3d vel, acc;
  Sophus::SO3d run(const Data<K>& d, std::int64_t t, Figure f) {
    switch (f) {
      case Figure::value:
        return d.spline.evaluate(t);
      case Figure::value_vel_acc:
        acc = d.spline.accelerationBody(t, &vel);
        return d.spline.evaluate(t);
      case Figure::value_jac:
        return d.spline.evaluate(t, &J_value);
      case Figure::all:
        acc = d.spline.accelerationBody(t, &J_acc, &vel, &J_vel);
        return d.spline.evaluate(t, &J_value);
    }
    return {};
  }
};

template <int K, Figure F>
void bench(benchmark::State& state) {
  const auto& d = Data<K>::get();
  const auto& t = inputs(K).t_ns;
  Eval<K> e;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(e.run(d, t[s], F));
    if constexpr (F != Figure::value) benchmark::DoNotOptimize(e);
    s = (s + 1) % kSamples;
  }
}

void exp_unit(benchmark::State& state) {
  const auto& in = inputs(3);
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Sophus::SO3d::exp(in.tangents[s]));
    s = (s + 1) % kSamples;
  }
}

template <int K>
void register_k() {
  const std::string p = "spline/K" + std::to_string(K) + "/";
  benchmark::RegisterBenchmark((p + "value/basalt").c_str(), bench<K, Figure::value>);
  benchmark::RegisterBenchmark((p + "value_vel_acc/basalt").c_str(),
                               bench<K, Figure::value_vel_acc>);
  benchmark::RegisterBenchmark((p + "value_jac/basalt").c_str(), bench<K, Figure::value_jac>);
  benchmark::RegisterBenchmark((p + "all/basalt").c_str(), bench<K, Figure::all>);
}

// basalt's Jacobians are left ones (x_m -> exp(delta) x_m, x(t) read on the left): the right
// ones are R(t)^T J R_m for the value and J R_m for the body-frame vel and acc.
template <int K>
Outputs outputs(int s) {
  const auto& d = Data<K>::get();
  Eval<K> e;
  const Sophus::SO3d x = e.run(d, inputs(K).t_ns[s], Figure::all);
  Outputs o;
  o.value = x.matrix();
  o.vel = e.vel;
  o.acc = e.acc;
  const auto first = e.J_value.start_idx;
  for (int a = 0; a <= K; ++a) {
    const Eigen::Matrix3d Rm = d.spline.getKnot(static_cast<int>(first) + a).matrix();
    o.J_value.push_back(o.value.transpose() * e.J_value.d_val_d_knot[a] * Rm);
    o.J_vel.push_back(e.J_vel.d_val_d_knot[a] * Rm);
    o.J_acc.push_back(e.J_acc.d_val_d_knot[a] * Rm);
  }
  for (int a = 0; a <= K; ++a) o.J_value.push_back(o.J_value[a]);
  return o;
}

}  // namespace

Outputs basalt_outputs(int K, int sample) {
  return K == 3 ? outputs<3>(sample) : outputs<5>(sample);
}

void register_basalt() {
  benchmark::RegisterBenchmark("exp/basalt", exp_unit);
  register_k<3>();
  register_k<5>();
}

}  // namespace spline_peers

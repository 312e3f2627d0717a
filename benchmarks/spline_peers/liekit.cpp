// bench_spline_peers, liekit's side: see common.hpp.
#include "liekit/liekit.hpp"

#include <benchmark/benchmark.h>

#include <string>

#include "common.hpp"
#include "liekit/spline.hpp"

namespace spline_peers {
namespace {

template <class G>
G from_quaternion(const Eigen::Vector4d& q) {
  if constexpr (std::is_same_v<G, liekit::S3d>) {
    return G::from_coeffs_unchecked(q);
  } else {
    return G::from_s3(liekit::S3d::from_coeffs_unchecked(q));
  }
}

template <int K, class G>
struct Data {
  using Spline = liekit::spline::BSpline<K, G>;
  std::vector<G> ctrl;
  Spline spline;
  std::array<double, kSamples> t;  // seconds
  explicit Data(const Inputs& in) : ctrl(convert(in)), spline(0.0, kDtNs * 1e-9, ctrl) {
    for (int s = 0; s < kSamples; ++s) t[s] = in.t_ns[s] * 1e-9;
  }
  static std::vector<G> convert(const Inputs& in) {
    std::vector<G> x;
    for (const auto& q : in.ctrl) x.push_back(from_quaternion<G>(q));
    return x;
  }
  static const Data& get() {
    static const Data d(inputs(K));
    return d;
  }
  // The segment holding t_ns, as basalt finds it (integer ns), its K + 1 control points and u.
  LIEKIT_ALWAYS_INLINE std::array<G, K + 1> window(std::int64_t t_ns, double& u) const {
    const std::int64_t seg = t_ns / kDtNs;
    u = static_cast<double>(t_ns % kDtNs) / static_cast<double>(kDtNs);
    std::array<G, K + 1> w;
    for (int a = 0; a <= K; ++a) w[a] = ctrl[static_cast<std::size_t>(seg + a)];
    return w;
  }
};

enum class Figure { value, value_vel_acc, value_jac, all };

// One evaluation of a figure; what it writes is kept alive by the caller.
template <int K, class G, bool kCached>
struct Eval {
  using D = Data<K, G>;
  typename D::Spline::Jacobians J;
  typename G::Tangent vel, acc;
  LIEKIT_ALWAYS_INLINE G run(const D& d, int s, Figure f) {
    typename G::Tangent* v = f == Figure::value_vel_acc || f == Figure::all ? &vel : nullptr;
    typename G::Tangent* a = v ? &acc : nullptr;
    const bool jac = f == Figure::value_jac || f == Figure::all;
    if constexpr (kCached) {
      return jac ? d.spline.eval(d.t[s], v, a, J) : d.spline.eval(d.t[s], v, a);
    } else {
      double u;
      const auto w = d.window(inputs(K).t_ns[s], u);
      return D::Spline::eval_segment(w, u, kDtNs * 1e-9, v, a, jac ? &J : nullptr);
    }
  }
};

template <int K, class G, bool kCached, Figure F>
void bench(benchmark::State& state) {
  const auto& d = Data<K, G>::get();
  Eval<K, G, kCached> e;
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(e.run(d, s, F));
    if constexpr (F != Figure::value) benchmark::DoNotOptimize(e);
    s = (s + 1) % kSamples;
  }
}

template <class G>
void exp_unit(benchmark::State& state) {
  const auto& in = inputs(3);
  int s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(G::exp(in.tangents[s]));
    s = (s + 1) % kSamples;
  }
}

template <int K, class G, bool kCached>
void register_lib(const std::string& lib) {
  const std::string p = "spline/K" + std::to_string(K) + "/";
  benchmark::RegisterBenchmark((p + "value/" + lib).c_str(), bench<K, G, kCached, Figure::value>);
  benchmark::RegisterBenchmark((p + "value_vel_acc/" + lib).c_str(),
                               bench<K, G, kCached, Figure::value_vel_acc>);
  benchmark::RegisterBenchmark((p + "value_jac/" + lib).c_str(),
                               bench<K, G, kCached, Figure::value_jac>);
  benchmark::RegisterBenchmark((p + "all/" + lib).c_str(), bench<K, G, kCached, Figure::all>);
}

template <int K, class G, bool kCached>
Outputs outputs(int s) {
  const auto& d = Data<K, G>::get();
  Eval<K, G, kCached> e;
  const G x = e.run(d, s, Figure::all);
  Outputs o;
  o.value = x.Ad();  // the rotation matrix, on SO3 and S3
  o.vel = e.vel;
  o.acc = e.acc;
  for (int a = 0; a <= K; ++a) {
    o.J_value.push_back(e.J.value[a]);
    o.J_vel.push_back(e.J.vel[a]);
    o.J_acc.push_back(e.J.acc[a]);
  }
  // value_jac alone must give the same value Jacobians
  Eval<K, G, kCached> e2;
  e2.run(d, s, Figure::value_jac);
  for (int a = 0; a <= K; ++a) o.J_value.push_back(e2.J.value[a]);
  return o;
}

template <int K>
Outputs outputs_k(bool cached, bool s3, int s) {
  if (s3) return cached ? outputs<K, liekit::S3d, true>(s) : outputs<K, liekit::S3d, false>(s);
  return cached ? outputs<K, liekit::SO3d, true>(s) : outputs<K, liekit::SO3d, false>(s);
}

}  // namespace

Outputs liekit_outputs(int K, bool cached, bool s3, int sample) {
  return K == 3 ? outputs_k<3>(cached, s3, sample) : outputs_k<5>(cached, s3, sample);
}

void register_liekit() {
  benchmark::RegisterBenchmark("exp/SO3", exp_unit<liekit::SO3d>);
  benchmark::RegisterBenchmark("exp/S3", exp_unit<liekit::S3d>);
  register_lib<3, liekit::SO3d, false>("SO3_raw");
  register_lib<3, liekit::S3d, false>("S3_raw");
  register_lib<3, liekit::SO3d, true>("SO3_cached");
  register_lib<3, liekit::S3d, true>("S3_cached");
  register_lib<5, liekit::SO3d, false>("SO3_raw");
  register_lib<5, liekit::S3d, false>("S3_raw");
  register_lib<5, liekit::SO3d, true>("SO3_cached");
  register_lib<5, liekit::S3d, true>("S3_cached");
}

}  // namespace spline_peers

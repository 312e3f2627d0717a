// bench_peers: liekit's adapter, shared by liekit.cpp (the groups of issue 19) and
// liekit_new.cpp (the newer groups).  Two translation units, so that GCC's per-unit inlining
// budget spent on the newer groups does not change how the older ones are inlined (it did:
// SO3/compose and SE3/act_jac ran 1.4x slower with all groups in one unit).
#pragma once

#include "liekit/liekit.hpp"
#include "peers.hpp"

namespace liekit_bench {

template <class G, class Shape_>
struct Liekit {
  using Group = G;
  using Shape = Shape_;
  using Tangent = typename G::Tangent;
  using Point = typename G::Point;
  using J = typename G::Jacobian;
  static constexpr const char* library = "liekit";

  static Tangent tangent(const Tangent& a) { return a; }
  static G exp(const Tangent& a) { return G::exp(a); }
  static Tangent log(const G& x) { return x.log(); }
  static G compose(const G& x, const G& y) { return x * y; }
  static G inverse(const G& x) { return x.inverse(); }
  static Point act(const G& x, const Point& p) { return x.act(p); }
  static J Ad(const G& x) { return x.Ad(); }
  static J dr_exp(const Tangent& a) { return G::dr_exp(a); }
  static J dr_expinv(const Tangent& a) { return G::dr_expinv(a); }
  static auto compose_jac(const G& x, const G& y) {
    WithJacobians<G, J, J> r;
    r.value = x.compose(y, &r.J1_, &r.J2_);
    return r;
  }
  static auto act_jac(const G& x, const Point& p) {
    WithJacobians<Point, typename G::PointJacobian, typename G::PointMatrix> r;
    r.value = x.act(p, &r.J1_, &r.J2_);
    return r;
  }
  static G rplus(const G& x, const Tangent& a) { return x.rplus(a); }
  static auto rplus_jac(const G& x, const Tangent& a) {
    WithJacobians<G, J, J> r;
    r.value = x.rplus(a, &r.J1_, &r.J2_);
    return r;
  }
  static Tangent rminus(const G& x, const G& y) { return x.rminus(y); }
  static auto rminus_jac(const G& x, const G& y) {
    WithJacobians<Tangent, J, J> r;
    r.value = x.rminus(y, &r.J1_, &r.J2_);
    return r;
  }
};

}  // namespace liekit_bench

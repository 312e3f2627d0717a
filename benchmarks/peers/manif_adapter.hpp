// bench_peers: manif's side (manif stores SO3 as a unit quaternion, SO2 as a unit complex).
// (The adapter, shared by manif.cpp and manif_new.cpp: see liekit_adapter.hpp for why the
// newer groups are a unit of their own.)
#pragma once

#include <manif/manif.h>

#include <type_traits>

#include "peers.hpp"

namespace liekit_bench {

template <class G, class Shape_>
struct Manif {
  using Group = G;
  using Shape = Shape_;
  using Tangent = typename G::Tangent;
  using Point = Eigen::Matrix<double, Shape::PointDim, 1>;
  using J = typename G::Jacobian;
  static constexpr const char* library = "manif";

  // The shared samples are in liekit's order; manif's SE_2(3) tangent is [p, w, v] where
  // liekit's is [p, v, w]: reordered, so that both libraries get the same elements.
  static Tangent tangent(const Eigen::Matrix<double, Shape::Dof, 1>& a) {
    if constexpr (std::is_same_v<G, manif::SE_2_3d>) {
      Eigen::Matrix<double, 9, 1> m;
      m << a.template head<3>(), a.template tail<3>(), a.template segment<3>(3);
      return Tangent(m);
    } else {
      return Tangent(a);
    }
  }
  static G exp(const Tangent& a) { return a.exp(); }
  static Tangent log(const G& x) { return x.log(); }
  static G compose(const G& x, const G& y) { return x.compose(y); }
  static G inverse(const G& x) { return x.inverse(); }
  static Point act(const G& x, const Point& p) { return x.act(p); }
  static J Ad(const G& x) { return x.adj(); }
  static J dr_exp(const Tangent& a) { return a.rjac(); }
  static J dr_expinv(const Tangent& a) { return a.rjacinv(); }
  static auto compose_jac(const G& x, const G& y) {
    WithJacobians<G, J, J> r;
    r.value = x.compose(y, r.J1_, r.J2_);
    return r;
  }
  static auto act_jac(const G& x, const Point& p) {
    WithJacobians<Point, Eigen::Matrix<double, Shape::PointDim, Shape::Dof>,
                  Eigen::Matrix<double, Shape::PointDim, Shape::PointDim>>
        r;
    r.value = x.act(p, r.J1_, r.J2_);
    return r;
  }
  static G rplus(const G& x, const Tangent& a) { return x.rplus(a); }
  static auto rplus_jac(const G& x, const Tangent& a) {
    WithJacobians<G, J, J> r;
    r.value = x.rplus(a, r.J1_, r.J2_);
    return r;
  }
  static Tangent rminus(const G& x, const G& y) { return x.rminus(y); }
  static auto rminus_jac(const G& x, const G& y) {
    WithJacobians<Tangent, J, J> r;
    r.value = x.rminus(y, r.J1_, r.J2_);
    return r;
  }
};

}  // namespace liekit_bench

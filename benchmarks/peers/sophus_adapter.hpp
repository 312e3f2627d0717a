// bench_peers: Sophus's side (SO3 a unit quaternion, SO2 a unit complex).  Sophus has no
// Jacobians of compose, act, plus or minus; its right Jacobians of exp are its left ones at -a
// (dr_exp(a) = dl_exp(-a)), on SO3 and SE3 only (none on RxSO3 and Sim3).
// (The adapter, shared by sophus.cpp and sophus_new.cpp: see liekit_adapter.hpp for why the
// newer groups are a unit of their own.)
#pragma once

#include <sophus/se2.hpp>
#include <sophus/se3.hpp>
#include <sophus/sim3.hpp>

#include "peers.hpp"

namespace liekit_bench {

template <class G, class Shape_>
struct SophusCommon {
  using Group = G;
  using Shape = Shape_;
  using Tangent = typename G::Tangent;
  using Point = typename G::Point;
  static constexpr const char* library = "Sophus";

  static Tangent tangent(const Eigen::Matrix<double, Shape::Dof, 1>& a) {
    if constexpr (Shape::Dof == 1) {
      return a(0);
    } else {
      return a;
    }
  }
  static G exp(const Tangent& a) { return G::exp(a); }
  static Tangent log(const G& x) { return x.log(); }
  static G compose(const G& x, const G& y) { return x * y; }
  static G inverse(const G& x) { return x.inverse(); }
  static Point act(const G& x, const Point& p) { return x * p; }
  static auto Ad(const G& x) { return x.Adj(); }
};

template <class G, class Shape_>
struct SophusWithJacobians : SophusCommon<G, Shape_> {
  using typename SophusCommon<G, Shape_>::Tangent;
  static auto dr_exp(const Tangent& a) { return G::leftJacobian(-a); }
  static auto dr_expinv(const Tangent& a) { return G::leftJacobianInverse(-a); }
};

}  // namespace liekit_bench

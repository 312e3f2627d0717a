// bench_peers: liekit's side.
#include "liekit/liekit.hpp"

#include "peers.hpp"

namespace liekit_bench {
namespace {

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

// SGal3's act is on events (x, s) here and on points in manif: not compared.
struct LiekitSGal3 : Liekit<liekit::SGal3d, ShapeSGal3> {
  static void act() = delete;
  static void act_jac() = delete;
};

}  // namespace

void register_liekit() {
  register_adapter<Liekit<liekit::SO2d, ShapeSO2>>("SO2");
  register_adapter<Liekit<liekit::U1d, ShapeSO2>>("U1");
  register_adapter<Liekit<liekit::SO3d, ShapeSO3>>("SO3");
  register_adapter<Liekit<liekit::S3d, ShapeSO3>>("S3");
  register_adapter<Liekit<liekit::SE2d, ShapeSE2>>("SE2");
  register_adapter<Liekit<liekit::SE3d, ShapeSE3>>("SE3");
  register_adapter<Liekit<liekit::SE23d, ShapeSE23>>("SE23");
  register_adapter<Liekit<liekit::RxSO3d, ShapeRxSO3>>("RxSO3");
  register_adapter<Liekit<liekit::Sim3d, ShapeSim3>>("Sim3");
  register_adapter<LiekitSGal3>("SGal3");
}

}  // namespace liekit_bench

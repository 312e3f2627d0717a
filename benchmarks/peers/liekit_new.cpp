// bench_peers: liekit's side for the newer groups (SE23, RxSO3, Sim3, SGal3); liekit_adapter.hpp
// says why they are a unit of their own.
#include "liekit_adapter.hpp"

namespace liekit_bench {
namespace {

// SGal3's act is on events (x, s) here and on points in manif: not compared.
struct LiekitSGal3 : Liekit<liekit::SGal3d, ShapeSGal3> {
  static void act() = delete;
  static void act_jac() = delete;
};

}  // namespace

void register_liekit_new() {
  register_adapter<Liekit<liekit::SE23d, ShapeSE23>>("SE23");
  register_adapter<Liekit<liekit::RxSO3d, ShapeRxSO3>>("RxSO3");
  register_adapter<Liekit<liekit::Sim3d, ShapeSim3>>("Sim3");
  register_adapter<LiekitSGal3>("SGal3");
}

}  // namespace liekit_bench

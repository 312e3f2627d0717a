// bench_peers: manif's side for the newer groups (manif_adapter.hpp).
#include "manif_adapter.hpp"

namespace liekit_bench {
namespace {

// SGal3's act is on points here and on events (x, s) in liekit: not compared.
struct ManifSGal3 : Manif<manif::SGal3d, ShapeSGal3> {
  static void act() = delete;
  static void act_jac() = delete;
};

}  // namespace

void register_manif_new() {
  register_adapter<Manif<manif::SE_2_3d, ShapeSE23>>("SE23");
  register_adapter<ManifSGal3>("SGal3");
}

}  // namespace liekit_bench

// bench_peers: manif's side for the groups of issue 19 (manif_adapter.hpp).
#include "manif_adapter.hpp"

namespace liekit_bench {
void register_manif() {
  register_adapter<Manif<manif::SO2d, ShapeSO2>>("SO2");
  register_adapter<Manif<manif::SO3d, ShapeSO3>>("SO3");
  register_adapter<Manif<manif::SE2d, ShapeSE2>>("SE2");
  register_adapter<Manif<manif::SE3d, ShapeSE3>>("SE3");
}

}  // namespace liekit_bench

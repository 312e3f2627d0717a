// bench_peers: liekit's side for the groups of issue 19 (liekit_adapter.hpp).
#include "liekit_adapter.hpp"

namespace liekit_bench {

void register_liekit() {
  register_adapter<Liekit<liekit::SO2d, ShapeSO2>>("SO2");
  register_adapter<Liekit<liekit::U1d, ShapeSO2>>("U1");
  register_adapter<Liekit<liekit::SO3d, ShapeSO3>>("SO3");
  register_adapter<Liekit<liekit::S3d, ShapeSO3>>("S3");
  register_adapter<Liekit<liekit::SE2d, ShapeSE2>>("SE2");
  register_adapter<Liekit<liekit::SE3d, ShapeSE3>>("SE3");
}

}  // namespace liekit_bench

// bench_peers: Sophus's side for the groups of issue 19 (sophus_adapter.hpp).
#include "sophus_adapter.hpp"

namespace liekit_bench {
void register_sophus() {
  register_adapter<SophusCommon<Sophus::SO2d, ShapeSO2>>("SO2");
  register_adapter<SophusWithJacobians<Sophus::SO3d, ShapeSO3>>("SO3");
  register_adapter<SophusCommon<Sophus::SE2d, ShapeSE2>>("SE2");
  register_adapter<SophusWithJacobians<Sophus::SE3d, ShapeSE3>>("SE3");
}

}  // namespace liekit_bench

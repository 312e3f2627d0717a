// bench_peers: Sophus's side for the newer groups (sophus_adapter.hpp).
#include "sophus_adapter.hpp"

namespace liekit_bench {

void register_sophus_new() {
  register_adapter<SophusCommon<Sophus::RxSO3d, ShapeRxSO3>>("RxSO3");
  register_adapter<SophusCommon<Sophus::Sim3d, ShapeSim3>>("Sim3");
}

}  // namespace liekit_bench

// bench_peers: see peers.hpp.
#include "peers.hpp"

int main(int argc, char** argv) {
  liekit_bench::register_liekit();
  liekit_bench::register_sophus();
  liekit_bench::register_manif();
  liekit_bench::register_smooth();
  liekit_bench::register_liekit_new();
  liekit_bench::register_sophus_new();
  liekit_bench::register_manif_new();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

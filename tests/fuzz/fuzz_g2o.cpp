// libFuzzer target for the g2o reader (clang, -DLIEKIT_BUILD_FUZZERS=ON; see docs/posegraph.md):
//   build/fuzz/tests/fuzz/fuzz_g2o -max_total_time=3600 tests/fuzz/corpus
#include <cstddef>
#include <cstdint>
#include <string>

#include "g2o_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  liekit_fuzz::check(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}

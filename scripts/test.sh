#!/usr/bin/env bash
# Configure, build and test liekit with CMake presets.
#   ./scripts/test.sh          # Release, warnings as errors: presets "default" (GCC 12, the
#                              # compiler a Debian user gets: examples, benchmarks, install
#                              # test) and "unit" (Clang: the unit tests)
#   ./scripts/test.sh asan     # ASan + UBSan, warnings as errors
#   ./scripts/test.sh PRESET   # one preset: default, unit, debug, coverage (CMakePresets.json)
set -euo pipefail

presets=("$@")
[[ $# -eq 0 ]] && presets=(default unit)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

jobs="$(nproc 2>/dev/null || echo 2)"

"$root/scripts/install-deps.sh"

for preset in "${presets[@]}"; do
  echo "== liekit: configure (preset $preset)"
  cmake --preset "$preset"
  echo "== liekit: build (preset $preset, -j$jobs)"
  cmake --build --preset "$preset" -j "$jobs"
  echo "== liekit: test (preset $preset, -j$jobs)"
  ctest --preset "$preset" -j "$jobs"
done

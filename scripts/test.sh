#!/usr/bin/env bash
# Configure, build and test liekit with a CMake preset (default: "default").
#   ./scripts/test.sh          # Release, warnings as errors
#   ./scripts/test.sh asan     # ASan + UBSan, warnings as errors
# Other presets: debug, coverage (see CMakePresets.json).
set -euo pipefail

preset="${1:-default}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

jobs="$(nproc 2>/dev/null || echo 2)"

"$root/scripts/install-deps.sh"

echo "== liekit: configure (preset $preset)"
cmake --preset "$preset"
echo "== liekit: build (preset $preset, -j$jobs)"
cmake --build --preset "$preset" -j "$jobs"
echo "== liekit: test (preset $preset, -j$jobs)"
ctest --preset "$preset" -j "$jobs"

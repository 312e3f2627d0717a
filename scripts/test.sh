#!/usr/bin/env bash
# Configure, build and test liekit with CMake presets.
#   ./scripts/test.sh          # warnings as errors: presets "gcc" (GCC 12 Release, the
#                              # compiler a Debian user gets: examples, install test), "unit"
#                              # (Clang Release: the unit tests the sanitizer build shortens,
#                              # the benchmarks at -O1 as smoke tests) and "asan" (Clang,
#                              # ASan + UBSan: the unit tests)
#   ./scripts/test.sh PRESET   # one preset: default (gcc with the benchmarks at -O3), gcc,
#                              # unit, asan, debug, coverage (CMakePresets.json; "debug" and
#                              # "coverage" build every test)
# With several presets, the tests of one run while the next one builds (their output follows
# once they are done): the install test is one long serial job that would leave a core idle.
set -euo pipefail

presets=("$@")
[[ $# -eq 0 ]] && presets=(gcc unit asan)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

jobs="$(nproc 2>/dev/null || echo 2)"

"$root/scripts/install-deps.sh"

pending=""  # the preset whose tests run in the background
pending_pid=""
pending_log=""
trap '[[ -n "$pending_pid" ]] && kill "$pending_pid" 2>/dev/null; true' EXIT

finish_pending() {
  [[ -z "$pending" ]] && return 0
  local rc=0
  wait "$pending_pid" || rc=$?
  echo "== liekit: test (preset $pending, -j$jobs), run beside the next build"
  cat "$pending_log"
  pending_pid=""
  if ((rc != 0)); then
    echo "== liekit: the tests of preset $pending failed (exit $rc)"
    exit "$rc"
  fi
  pending=""
}

last="${presets[${#presets[@]} - 1]}"
for preset in "${presets[@]}"; do
  echo "== liekit: configure (preset $preset)"
  cmake --preset "$preset"
  echo "== liekit: build (preset $preset, -j$jobs)"
  start=$SECONDS
  cmake --build --preset "$preset" -j "$jobs"
  echo "== liekit: preset $preset built in $((SECONDS - start)) s"
  finish_pending
  if [[ "$preset" == "$last" ]]; then
    echo "== liekit: test (preset $preset, -j$jobs)"
    start=$SECONDS
    ctest --preset "$preset" -j "$jobs"
    echo "== liekit: preset $preset tested in $((SECONDS - start)) s"
  else
    pending="$preset"
    pending_log="$root/build/$preset/ctest.log"
    ctest --preset "$preset" -j "$jobs" > "$pending_log" 2>&1 &
    pending_pid=$!
  fi
done

#!/usr/bin/env bash
# Builds liekit (preset "default") and runs the example programs, in order.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"

"$root/scripts/install-deps.sh"
cmake --preset default
cmake --build --preset default -j "$jobs"

# The demo: each entry is a program under build/default/examples/, run in this
# order. Add new examples here as they land (and to examples/CMakeLists.txt).
examples=(
  tour
  ceres_pose_graph
  spline_fit
  # more examples go here, one per line
)

for name in "${examples[@]}"; do
  exe="build/default/examples/$name"
  if [[ ! -x "$exe" ]]; then
    echo "demo: $exe was not built" >&2
    exit 1
  fi
  echo
  echo "==== $name ===="
  "$exe"
done

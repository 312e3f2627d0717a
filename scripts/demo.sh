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

# Pose graphs: a generated sphere of 2500 poses (the shape of sphere2500) solved by liekit and
# by Ceres on the same problem; one JSON row each (see benchmarks/posegraph.cpp).
pg="build/default/benchmarks/posegraph"
if [[ -x "$pg" ]]; then
  echo
  echo "==== posegraph (generated sphere, 2500 poses) ===="
  "$pg" --generate sphere --dim 3 --poses 2500 --seed 1 --out build/default/demo_sphere.g2o
  for solver in liekit ceres; do
    OMP_NUM_THREADS=1 "$pg" build/default/demo_sphere.g2o --solver "$solver"
  done
else
  echo "demo: $pg was not built (Google Benchmark or Ceres missing)" >&2
fi

#!/usr/bin/env bash
# Builds liekit (preset "default") and runs the example programs, in order.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"

"$root/scripts/install-deps.sh"
cmake --preset default

# The demo: each entry is a program under build/default/examples/, run in this
# order. Add new examples here as they land (and to examples/CMakeLists.txt).
examples=(
  tour
  ceres_pose_graph
  spline_fit
  banana
  attitude
  control_attitude
  control_quadrotor
  control_unicycle
  # more examples go here, one per line
)
# The command-line tools the demo runs after the examples (built when Google Benchmark and
# Ceres are found).
tools=(posegraph broad_eval)

# Builds only what the demo runs (not the test suite): the first example alone, so that its
# output comes early, then the others while nothing else is waiting.
build() {
  cmake --build --preset default -j "$jobs" --target "$@"
}
available_tools=()
for tool in "${tools[@]}"; do
  if ninja -C build/default -t query "$tool" >/dev/null 2>&1; then
    available_tools+=("$tool")
  fi
done

for i in "${!examples[@]}"; do
  name="${examples[$i]}"
  if [[ $i -eq 0 ]]; then
    build "$name"
  elif [[ $i -eq 1 ]]; then
    build "${examples[@]:1}" "${available_tools[@]}"
  fi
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

# Attitude filters on the BROAD trials when the checkout has them (../shared/data/broad), else the
# attitude example's synthetic IMU run above stands in; the plot of estimated vs true attitude
# error is drawn by scripts/plot.py (docs/images/attitude.png).
be="build/default/benchmarks/broad_eval"
broad=(../shared/data/broad/*.csv)
if [[ -x "$be" && -e "${broad[0]}" ]]; then
  echo
  echo "==== broad_eval (BROAD trials) ===="
  "$be" --filter mahony "${broad[@]}"
  "$be" --filter eskf "${broad[@]}"
elif [[ -x "$be" ]]; then
  echo "demo: no BROAD trials in ../shared/data/broad; the attitude example ran on synthetic data"
fi
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  echo
  echo "==== plots (scripts/plot.py -> build/default/images) ===="
  /usr/bin/python3 scripts/plot.py --build build/default --out build/default/images
fi

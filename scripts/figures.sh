#!/usr/bin/env bash
# Re-measures the figures that README.md and docs/ quote and rewrites their generated blocks.
#
#   scripts/figures.sh [section ...]     (no section: all of them, in this order)
#
# Sections: core peers ceres nist sparse posegraph gtsam spline spline-peers attitude ode control
# coverage images.
# Benchmarks build in build/figures (Release, tests off) and run on core 1 when there are two
# or more; coverage builds by its preset (scripts/coverage.sh, build/coverage); images runs
# scripts/plot.py (python3-matplotlib).  Each block <!-- figures:NAME --> ... <!-- /figures:NAME -->
# gets a first line with the date (UTC), the commit (+dirty when files other than README.md and
# docs/ differ from it) and the command, then what that command printed, also kept in
# build/figures/out/NAME.txt.  A section whose inputs (../shared/peers, ../shared/data) are
# absent is skipped and its blocks are left as they are.  A command that misses its goal still
# has its table written; the script then exits 1 naming the sections that missed.
# FIGURES_NO_BUILD=1 uses the programs already in build/figures (no configure, no build).
# FIGURES_LARGE=1 adds the 100 000-pose graphs to the posegraph and gtsam sections (about 15
# and 10 minutes).
# FIGURES_GTSAM_PYTHON=V/bin/python (a Python that imports gtsam) enables the gtsam section.
set -uo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build=build/figures
bin=$build/benchmarks
out=$build/out
py=${PYTHON:-python3}
all=(core peers ceres nist sparse posegraph gtsam spline spline-peers attitude ode control coverage images)
docs=(README.md docs/*.md docs/groups/*.md)
peers=../shared/peers
data=../shared/data

commit="$(git rev-parse --short HEAD)"
if [ -n "$(git status --porcelain -- . ':!README.md' ':!docs')" ]; then commit="$commit+dirty"; fi
pin=()
if [ "$(nproc 2>/dev/null || echo 1)" -gt 1 ] && command -v taskset >/dev/null; then
  pin=(taskset -c 1)
fi

missed=()   # sections whose command exited non-zero (a missed goal or a failure)
timings=()

configure() {
  [ -n "${configured:-}" ] && return 0
  mkdir -p "$out"
  [ "${FIGURES_NO_BUILD:-0}" = 1 ] && return 0
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLIEKIT_BUILD_TESTS=OFF \
    -DLIEKIT_BUILD_EXAMPLES=ON >"$out/configure.log" 2>&1 ||
    { cat "$out/configure.log" >&2; echo "figures: configure failed" >&2; exit 2; }
  configured=1
}

build_targets() {
  configure
  [ "${FIGURES_NO_BUILD:-0}" = 1 ] && return 0
  cmake --build "$build" -j2 --target "$@" || { echo "figures: build of $* failed" >&2; exit 2; }
}

# measure SECTION BLOCK COMMAND...: runs COMMAND (stdout shown and kept), writes BLOCK.
measure() {
  local section=$1 block=$2
  shift 2
  local cmd="$*" status=0
  echo "== figures: $block: $cmd"
  "$@" | tee "$out/$block.run" || status=$?
  if ! grep -q '^|---' "$out/$block.run"; then
    echo "figures: $block: the command printed no table; its block is left as it was" >&2
    missed+=("$section")
    return
  fi
  mv "$out/$block.run" "$out/$block.txt"   # the output of the last run written to the block
  local stamp
  stamp="Measured $(date -u '+%Y-%m-%d %H:%M') UTC at commit $commit by \`scripts/figures.sh $section\`: \`$cmd\`"
  # flock: two runs of the script may write into the same file.
  flock "$out/.write.lock" "$py" scripts/figures_blocks.py write "$block" "$stamp" \
    "$out/$block.txt" "${docs[@]}" || exit 2
  if [ "$status" -ne 0 ]; then
    echo "figures: $block: the command exited $status (goal missed or failed); table written" >&2
    missed+=("$section")
  fi
}

skip() { echo "figures: section $1 skipped: $2 not found; its blocks are left as they are"; }

# OMP_THREAD_LIMIT: Debian's CHOLMOD 3.0.14 starts its OpenMP teams at a fixed size whatever
# OMP_NUM_THREADS says, and those threads then share the one pinned core (docs/posegraph.md).
bench_env=(env OMP_NUM_THREADS=1 OMP_THREAD_LIMIT=1)

section_core() {
  build_targets bench_core
  measure core core "${bench_env[@]}" "${pin[@]}" "$py" benchmarks/ratios.py "$bin/bench_core" \
    --benchmark_repetitions=9 --benchmark_min_time=0.2 --benchmark_enable_random_interleaving=true
}

section_peers() {
  [ -f "$peers/Sophus/sophus/so3.hpp" ] || { skip peers "$peers"; return; }
  build_targets bench_peers
  measure peers peers "${bench_env[@]}" "${pin[@]}" "$py" benchmarks/peer_ratios.py \
    "$bin/bench_peers"
}

section_ceres() {
  build_targets bench_ceres
  measure ceres ceres "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py ceres \
    "$bin/bench_ceres"
}

section_nist() {
  [ -f "$data/nist/Misra1a.dat" ] || { skip nist "$data/nist"; return; }
  build_targets nist_lm nist_compare
  measure nist nist-lm "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py nist-lm \
    "$bin/nist_lm" "$data"/nist/*.dat
  measure nist nist-compare "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py \
    nist-compare "$bin/nist_compare" "--nist_dir=$data/nist" --table_reps=9
}

section_sparse() {
  build_targets bench_lm_sparse
  measure sparse lm-sparse "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py \
    lmsparse "$bin/bench_lm_sparse"
}

# The generated graphs of the pose-graph sections (seed 1; 2D manhattan, 3D sphere): 1000 and
# 10 000 poses in generated[], and with FIGURES_LARGE=1 also the 100 000-pose files.
graphs=$build/graphs
generate_graphs() {
  local sizes=(1000 10000)
  [ "${FIGURES_LARGE:-0}" = 1 ] && sizes+=(100000)
  generated=()
  mkdir -p "$graphs"
  for n in "${sizes[@]}"; do
    for kind in manhattan sphere; do
      local dim=3
      [ $kind = manhattan ] && dim=2
      "$bin/posegraph" --generate $kind --dim $dim --poses "$n" --seed 1 \
        --out "$graphs/${kind}_$n.g2o" >/dev/null || exit 2
      [ "$n" -le 10000 ] && generated+=("$graphs/${kind}_$n.g2o")
    done
  done
}

section_posegraph() {
  build_targets posegraph bench_posegraph_generate
  measure posegraph posegraph-generate "${bench_env[@]}" "${pin[@]}" "$py" \
    scripts/figures_tables.py generate "$bin/bench_posegraph_generate"
  if [ -f "$data/posegraph/sphere2500.g2o" ]; then
    measure posegraph posegraph-files "${bench_env[@]}" "${pin[@]}" "$py" \
      benchmarks/posegraph_table.py "$bin/posegraph" "$data"/posegraph/*.g2o --reps 5
  else
    skip posegraph "$data/posegraph"
  fi
  generate_graphs
  measure posegraph posegraph-generated "${bench_env[@]}" "${pin[@]}" "$py" \
    benchmarks/posegraph_table.py "$bin/posegraph" "${generated[@]}" --reps 3
  if [ "${FIGURES_LARGE:-0}" = 1 ]; then
    measure posegraph posegraph-large "${bench_env[@]}" "${pin[@]}" "$py" \
      benchmarks/posegraph_table.py "$bin/posegraph" "$graphs/manhattan_100000.g2o" \
      "$graphs/sphere_100000.g2o" --reps 3 --runs 3 --repeat-below 100
    measure posegraph posegraph-large-chordal "${bench_env[@]}" "${pin[@]}" "$py" \
      benchmarks/posegraph_table.py "$bin/posegraph" "$graphs/manhattan_100000.g2o" --reps 3 \
      --runs 2 --init chordal
  fi
}

# GTSAM from PyPI in a virtual environment (python3 -m venv V && V/bin/pip install gtsam), named
# by FIGURES_GTSAM_PYTHON=V/bin/python; skipped without it.
section_gtsam() {
  local gtsam_py=${FIGURES_GTSAM_PYTHON:-}
  if [ -z "$gtsam_py" ] || ! "$gtsam_py" -c 'import gtsam' 2>/dev/null; then
    skip gtsam "a Python with gtsam (FIGURES_GTSAM_PYTHON)"
    return
  fi
  [ -f "$data/posegraph/sphere2500.g2o" ] || { skip gtsam "$data/posegraph"; return; }
  build_targets posegraph
  measure gtsam posegraph-gtsam "${bench_env[@]}" "${pin[@]}" "$py" \
    benchmarks/posegraph_gtsam.py "$bin/posegraph" "$data"/posegraph/*.g2o --python "$gtsam_py" \
    --reps 5
  generate_graphs
  local large=()
  [ "${FIGURES_LARGE:-0}" = 1 ] && large=("$graphs/manhattan_100000.g2o" "$graphs/sphere_100000.g2o")
  measure gtsam posegraph-gtsam-generated "${bench_env[@]}" "${pin[@]}" "$py" \
    benchmarks/posegraph_gtsam.py "$bin/posegraph" "${generated[@]}" "${large[@]}" \
    --python "$gtsam_py" --reps 3
  # Two threads for liekit (both cores, no pinning); GTSAM's wheel has one.
  measure gtsam posegraph-gtsam-threads env OMP_NUM_THREADS=2 OMP_THREAD_LIMIT=2 "$py" \
    benchmarks/posegraph_gtsam.py "$bin/posegraph" "$data"/posegraph/*.g2o "${generated[@]}" \
    --python "$gtsam_py" --reps 3 --threads 2
}

section_spline() {
  build_targets bench_spline
  measure spline spline "${bench_env[@]}" "${pin[@]}" "$py" benchmarks/spline_units.py \
    --markdown "$bin/bench_spline" --min --benchmark_repetitions=20 --benchmark_min_time=0.05 \
    --benchmark_enable_random_interleaving=true
}

section_spline-peers() {
  [ -f "$peers/basalt-headers/include/basalt/spline/so3_spline.h" ] || {
    skip spline-peers "$peers/basalt-headers"
    return
  }
  build_targets bench_spline_peers
  measure spline-peers spline-peers "${bench_env[@]}" "${pin[@]}" "$py" benchmarks/spline_peers.py \
    "$bin/bench_spline_peers" --benchmark_repetitions=7 --benchmark_min_time=0.1 \
    --benchmark_enable_random_interleaving=true
}

section_attitude() {
  build_targets bench_attitude broad_eval
  if [ -f "$data/broad/01_undisturbed_slow_rotation_A.csv" ]; then
    local t
    for t in broad broad-mahony broad-rest broad-eskf broad-eskf-fixed broad-sensitivity; do
      measure attitude "attitude-${t#broad-}" "$py" scripts/figures_tables.py "$t" \
        "$bin/broad_eval" "$data"/broad/*.csv
    done
  else
    skip attitude "$data/broad"
  fi
  measure attitude attitude-cost "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py \
    attitude "$bin/bench_attitude"
}

section_ode() {
  build_targets bench_ode
  measure ode ode "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py ode \
    "$bin/bench_ode"
}

section_control() {
  build_targets bench_control
  measure control control "${bench_env[@]}" "${pin[@]}" "$py" scripts/figures_tables.py control \
    "$bin/bench_control"
}

section_coverage() {
  mkdir -p "$out"
  echo "== figures: coverage: scripts/coverage.sh (log: $out/coverage.log)"
  local status=0
  scripts/coverage.sh >"$out/coverage.log" 2>&1 || status=$?
  tail -5 "$out/coverage.log"
  if [ ! -f build/coverage/liekit.info ]; then
    echo "figures: coverage: scripts/coverage.sh made no build/coverage/liekit.info" >&2
    missed+=(coverage)
    return
  fi
  measure coverage coverage "$py" scripts/figures_tables.py coverage build/coverage/liekit.info
  # A failing test lowers the figure: say so.
  [ "$status" -ne 0 ] && { echo "figures: scripts/coverage.sh exited $status" >&2; missed+=(coverage); }
}

section_images() {
  local plot_py=""
  for p in "$py" /usr/bin/python3; do
    if "$p" -c 'import matplotlib' 2>/dev/null; then plot_py=$p; break; fi
  done
  [ -n "$plot_py" ] || { skip images "python3-matplotlib"; return; }
  build_targets ceres_pose_graph spline_fit banana control_attitude control_quadrotor \
    control_unicycle attitude
  echo "== figures: images: $plot_py scripts/plot.py --build $build"
  "$plot_py" scripts/plot.py --build "$build" || missed+=(images)
}

sections=("$@")
[ ${#sections[@]} -eq 0 ] && sections=("${all[@]}")
for s in "${sections[@]}"; do
  if ! declare -F "section_$s" >/dev/null; then
    echo "figures: unknown section '$s' (one of: ${all[*]})" >&2
    exit 2
  fi
done
for s in "${sections[@]}"; do
  start=$SECONDS
  "section_$s"
  timings+=("$s $((SECONDS - start)) s")
done

"$py" scripts/figures_blocks.py check "$out" "${docs[@]}" || missed+=(check)
echo "figures: times: $(IFS=,; echo "${timings[*]}" | sed 's/,/, /g')"
if [ ${#missed[@]} -gt 0 ]; then
  echo "figures: missed a goal or failed: $(printf '%s\n' "${missed[@]}" | sort -u | tr '\n' ' ')" >&2
  exit 1
fi
echo "figures: every section met its goals"

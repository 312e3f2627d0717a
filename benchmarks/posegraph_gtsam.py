#!/usr/bin/env python3
"""liekit's pose-graph solver against GTSAM on the same g2o files, in the same run.

    python3 benchmarks/posegraph_gtsam.py BUILD/benchmarks/posegraph FILE.g2o... \
        [--python VENV/bin/python] [--reps 5] [--goal 0.8] [--threads N]

Both sides, one thread (OMP_NUM_THREADS=1; run the script under `taskset -c 1`), the same start
(the file's initial guess: liekit `--init file`), the same objective (0.5 sum r^T Omega r with
r = log(Z^-1 X_i^-1 X_j) and the file's information on [t, w]; GTSAM's BetweenFactor with the
file's information, plus a prior on the first pose, where liekit holds it fixed) and the same
stopping rule (relative cost decrease <= 1e-6 on an accepted step: GTSAM's relativeErrorTol =
1e-6 and absoluteErrorTol = 0, liekit's ftol = 1e-6, its default). Times: liekit's "time_s"
(building the problem and the solve), GTSAM's optimizer construction (ordering) and
optimize(); the median of --reps rounds, each round one run of every solver in turn (so a
host whose speed drifts over a minute slows both sides alike). Final costs are each library's own evaluation of its
objective at its own result (GTSAM's graph.error includes the prior, zero at the optimum to
the digits printed).

--threads N runs liekit with N threads (`--threads N`: block evaluation and assembly; CHOLMOD's
OpenMP with OMP_NUM_THREADS=N); GTSAM's PyPI wheel is built without TBB, so it runs on one
thread whatever N is (the table says so).

GTSAM comes from PyPI (`python3 -m venv V && V/bin/pip install gtsam`), given by --python; where
it cannot be imported the script says so and exits 0 (skipped). Exit status 1 when, on any
file, liekit's time is above --goal times GTSAM's or its final cost is above GTSAM's by more than
1e-6 relative; the failing rows are named.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

from posegraph_table import run as liekit_run  # the tool's JSON, the median time of reps

GTSAM_WORKER = r"""
import json, statistics, sys, time
import gtsam
path, reps = sys.argv[1], int(sys.argv[2])
with open(path) as f:
    is3d = any(line.startswith(("VERTEX_SE3", "EDGE_SE3")) for line in f)
graph, initial = gtsam.readG2o(path, is3d)
first = min(initial.keys())
if is3d:
    prior = gtsam.PriorFactorPose3(first, initial.atPose3(first),
                                   gtsam.noiseModel.Isotropic.Sigma(6, 1e-6))
else:
    prior = gtsam.PriorFactorPose2(first, initial.atPose2(first),
                                   gtsam.noiseModel.Isotropic.Sigma(3, 1e-6))
graph.add(prior)
params = gtsam.LevenbergMarquardtParams()
params.setRelativeErrorTol(1e-6)
params.setAbsoluteErrorTol(0.0)
params.setMaxIterations(100)
times = []
for _ in range(reps):
    start = time.perf_counter()
    optimizer = gtsam.LevenbergMarquardtOptimizer(graph, initial, params)
    result = optimizer.optimize()
    times.append(time.perf_counter() - start)
print(json.dumps({"time_s": statistics.median(times), "iterations": optimizer.iterations(),
                  "final_cost": graph.error(result), "initial_cost": graph.error(initial)}))
"""


def median_of_rounds(results):
    """The first result with the median time of all (the rest of a run is the same each time)."""
    out = dict(results[0])
    out["time_s"] = statistics.median(r["time_s"] for r in results)
    return out


def gtsam_run(python, path, reps):
    out = subprocess.run([python, "-c", GTSAM_WORKER, path, str(reps)], check=True,
                         capture_output=True, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS="1"))
    return json.loads(out.stdout)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("exe", help="the posegraph tool (BUILD/benchmarks/posegraph)")
    p.add_argument("files", nargs="+")
    p.add_argument("--python", default=sys.executable, help="a Python that can import gtsam")
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--goal", type=float, default=0.8, help="liekit time / GTSAM time at most")
    p.add_argument("--threads", type=int, default=1, help="liekit's threads")
    a = p.parse_args()

    probe = subprocess.run([a.python, "-c", "import gtsam"], capture_output=True, text=True)
    if probe.returncode != 0:
        print(f"posegraph_gtsam: skipped, {a.python} cannot import gtsam "
              f"({probe.stderr.strip().splitlines()[-1] if probe.stderr.strip() else 'no error'})")
        return 0

    mine_label = "liekit s (iterations)" if a.threads == 1 else \
        f"liekit s (iterations), {a.threads} threads"
    theirs_label = "GTSAM s (iterations)" if a.threads == 1 else \
        "GTSAM s (iterations), one thread (wheel without TBB)"
    print(f"| file | {mine_label} | {theirs_label} | liekit / GTSAM time "
          "| liekit final cost | GTSAM final cost | liekit default (chordal start) s, cost |")
    print("|---|---|---|---|---|---|---|")
    missed = []
    for path in a.files:
        name = os.path.basename(path)
        rounds = [(liekit_run(a.exe, path, ["--init", "file"], 1, a.threads),
                   liekit_run(a.exe, path, [], 1, a.threads), gtsam_run(a.python, path, 1))
                  for _ in range(a.reps)]
        mine, chordal, theirs = (median_of_rounds(list(r)) for r in zip(*rounds))
        ratio = mine["time_s"] / theirs["time_s"]
        print(f"| {name} | {mine['time_s']:.4f} ({mine['iterations']}) "
              f"| {theirs['time_s']:.4f} ({theirs['iterations']}) | {ratio:.3f} "
              f"| {mine['final_cost']:.7g} | {theirs['final_cost']:.7g} "
              f"| {chordal['time_s']:.4f}, {chordal['final_cost']:.7g} |")
        sys.stdout.flush()
        if ratio > a.goal:
            missed.append(f"{name}: time ratio {ratio:.3f} > {a.goal}")
        if mine["final_cost"] > theirs["final_cost"] * (1 + 1e-6):
            missed.append(f"{name}: final cost {mine['final_cost']:.7g} > GTSAM's "
                          f"{theirs['final_cost']:.7g}")
    for m in missed:
        print(f"goal missed: {m}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())

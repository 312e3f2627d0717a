#!/usr/bin/env python3
"""The pose-graph table of docs/benchmarks.md: every g2o file given, solved by liekit's sparse LM,
by Ceres on the same problem (liekit::CeresManifold), by Ceres as its pose_graph examples set it
up, and by liekit on the SE-Sync objective; each run repeated, the median time kept.

    python3 benchmarks/posegraph_table.py build/bench/benchmarks/posegraph FILE.g2o... [--reps 5]
        [--runs N] (the first N solvers only) [--init chordal] [--no-header]

The solvers start from the files' own initial guess (--init file) unless their label says
"chordal start"; --init chordal starts the first solvers (those of the files' objective) from
the chordal estimate too, its time included.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

RUNS = [  # (label, arguments, weighting of the residual)
    ("liekit", ["--solver", "liekit"], "L^T L = Omega"),
    ("Ceres + CeresManifold", ["--solver", "ceres"], "L^T L = Omega"),
    ("Ceres pose_graph example", ["--solver", "ceres-example"], "llt().matrixL()"),
    ("liekit, SE-Sync objective", ["--solver", "liekit", "--objective", "sesync",
                                   "--max-iterations", "200"], "kappa, tau"),
    ("liekit, SE-Sync objective, chordal start", ["--solver", "liekit", "--objective", "sesync",
                                                  "--init", "chordal", "--max-iterations", "200"],
     "kappa, tau"),
]


def run(exe, path, args, reps, threads=1):
    """The tool's JSON with the median time of reps runs; threads > 1 passes --threads and lets
    OpenMP (CHOLMOD) use as many."""
    results = []
    extra = ["--threads", str(threads)] if threads > 1 else []
    for _ in range(reps):
        out = subprocess.run([exe, path] + args + extra, check=True, capture_output=True,
                             text=True, env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
        results.append(json.loads(out.stdout))
    best = results[0]
    best["time_s"] = statistics.median(r["time_s"] for r in results)
    return best


def main():
    p = argparse.ArgumentParser()
    p.add_argument("exe")
    p.add_argument("files", nargs="+")
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--runs", type=int, default=len(RUNS), help="only the first RUNS solvers")
    p.add_argument("--init", choices=["file", "chordal"], default="file")
    p.add_argument("--header", action=argparse.BooleanOptionalAction, default=True)
    a = p.parse_args()
    runs = RUNS[:a.runs]
    if a.init == "chordal":
        runs = [(label + ", chordal start", args + ["--init", "chordal"], weighting)
                for label, args, weighting in runs if "--init" not in args]
    else:  # the tool's default start is chordal: ask for the files' guess where unsaid
        runs = [(label, args if "--init" in args else args + ["--init", "file"], weighting)
                for label, args, weighting in runs]
    if a.header:
        print("| file | solver | weighting | final cost (liekit) | SE-Sync cost | iterations "
              "| time (s) | time / liekit |")
        print("|---|---|---|---|---|---|---|---|")
    for path in a.files:
        base = None
        for label, args, weighting in runs:
            r = run(a.exe, path, args, a.reps)
            if base is None:
                base = r["time_s"]
            print(f"| {os.path.basename(path)} | {label} | {weighting} | {r['final_cost']:.6g} "
                  f"| {r['sesync_cost']:.5g} | {r['iterations']} | {r['time_s']:.4f} "
                  f"| {r['time_s'] / base:.2f} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The pose-graph table of docs/benchmarks.md: every g2o file given, solved by liekit's sparse LM,
by Ceres on the same problem (liekit::CeresManifold), by Ceres as its pose_graph examples set it
up, and by liekit on the SE-Sync objective; each run repeated, the median time kept.  The
repetitions alternate the solvers (round after round over all of them), so that a drift of the
host's speed falls on every solver alike; a solver whose first run took longer than
--repeat-below seconds is not repeated (its row says so).

    python3 benchmarks/posegraph_table.py build/bench/benchmarks/posegraph FILE.g2o... [--reps 5]
        [--runs N] (the first N solvers only) [--init chordal] [--repeat-below S] [--no-header]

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


def run_once(exe, path, args, threads=1):
    """The tool's JSON of one run; threads > 1 passes --threads and lets OpenMP (CHOLMOD) use as
    many."""
    extra = ["--threads", str(threads)] if threads > 1 else []
    out = subprocess.run([exe, path] + args + extra, check=True, capture_output=True, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    return json.loads(out.stdout)


def run(exe, path, args, reps, threads=1):
    """The tool's JSON with the median time of reps runs in a row."""
    results = [run_once(exe, path, args, threads) for _ in range(reps)]
    best = results[0]
    best["time_s"] = statistics.median(r["time_s"] for r in results)
    return best


def run_alternated(exe, path, runs, reps, repeat_below):
    """One JSON per run, its time the median of its runs; the runs alternate round by round."""
    results = [[] for _ in runs]
    for rep in range(reps):
        for k, (_, args, _) in enumerate(runs):
            if rep == 0 or results[k][0]["time_s"] <= repeat_below:
                results[k].append(run_once(exe, path, args))
    out = []
    for r in results:
        best = r[0]
        best["time_s"] = statistics.median(x["time_s"] for x in r)
        best["runs"] = len(r)
        out.append(best)
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("exe")
    p.add_argument("files", nargs="+")
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--runs", type=int, default=len(RUNS), help="only the first RUNS solvers")
    p.add_argument("--init", choices=["file", "chordal"], default="file")
    p.add_argument("--repeat-below", type=float, default=float("inf"),
                   help="repeat only the solvers whose first run took at most this many seconds")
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
        results = run_alternated(a.exe, path, runs, a.reps, a.repeat_below)
        base = results[0]["time_s"]
        for (label, _, weighting), r in zip(runs, results):
            once = " (one run)" if r["runs"] < a.reps else ""
            print(f"| {os.path.basename(path)} | {label} | {weighting} | {r['final_cost']:.6g} "
                  f"| {r['sesync_cost']:.5g} | {r['iterations']} | {r['time_s']:.4f}{once} "
                  f"| {r['time_s'] / base:.3f} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()

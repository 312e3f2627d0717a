#!/usr/bin/env python3
"""Runs bench_spline_peers and compares liekit's spline evaluation with basalt-headers'
So3Spline (Sommer et al., CVPR 2020), timed in the same run on the same control points and
query times (the program checks first that the outputs agree).

    benchmarks/spline_peers.py BUILD/benchmarks/bench_spline_peers [--json FILE]
                               [--markdown FILE] [bench_spline_peers options...]

Unknown options go to bench_spline_peers.  By default 5 repetitions in random interleaving
order, and each benchmark's median.  One table per degree K: basalt's time, then for each
liekit variant its time and basalt / liekit (the speed-up, three digits), times in ns with
the time in units of the library's own exp beside them (liekit SO3 or S3, Sophus SO3).

  raw     liekit's eval_segment from the K + 1 raw control points: the K logs and their
          Jacobians per call, as basalt computes them (like for like)
  cached  liekit's BSpline::eval, v_j and their Jacobians cached at construction (not like for
          like: shown for reference)

Goal (issue 19): every raw row, SO3 and S3, at least GOAL times faster than basalt.  Exits 1
when a row misses it, naming the rows.
"""

import argparse
import sys

import bench_json

GOAL = 1.3
FIGURES = [("value", "value"),
           ("value_vel_acc", "value + vel + acc"),
           ("value_jac", "value + Jacobians"),
           ("all", "value + vel + acc + all their Jacobians")]
LIBS = [("SO3_raw", "SO3", True), ("S3_raw", "S3", True),
        ("SO3_cached", "SO3", False), ("S3_cached", "S3", False)]
DEFAULT_RUN = ["--benchmark_repetitions=5", "--benchmark_enable_random_interleaving=true",
               "--benchmark_min_time=0.1"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("bench", nargs="?")
    ap.add_argument("--json", help="read a saved run (--benchmark_format=json)")
    ap.add_argument("--markdown", help="also write the tables to this file")
    args, rest = ap.parse_known_args()
    if not args.json and not args.bench:
        ap.error("give the path to bench_spline_peers (or --json FILE)")
    run = rest if any(a.startswith("--benchmark_repetitions") for a in rest) \
        else DEFAULT_RUN + rest
    report = bench_json.load(args.bench, run, args.json)
    t, reps = bench_json.times_ns(report)
    unit = {"SO3": t.get("exp/SO3"), "S3": t.get("exp/S3"), "basalt": t.get("exp/basalt")}
    ctx = report.get("context", {})
    lines = [f"Run {ctx.get('date', '?')}, CPU time in ns (in exp units of the library), median "
             f"of {reps} repetitions; x = basalt / liekit, same run. exp: liekit SO3 "
             f"{unit['SO3']:.1f} ns, liekit S3 {unit['S3']:.1f} ns, Sophus SO3 (basalt) "
             f"{unit['basalt']:.1f} ns.", ""]
    missed = []

    def cell(ns, u):
        return f"{ns:.0f} ({ns / u:.1f})" if u else f"{ns:.0f}"

    for k in (3, 5):
        header = ["K=%d" % k, "basalt"] + [f"liekit {lib.replace('_', ' ')}" for lib, _, _ in LIBS]
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for fig, label in FIGURES:
            ref = t.get(f"spline/K{k}/{fig}/basalt")
            if ref is None:
                continue
            row = [label, cell(ref, unit["basalt"])]
            for lib, group, goal in LIBS:
                mine = t.get(f"spline/K{k}/{fig}/{lib}")
                if mine is None:
                    row.append("-")
                    continue
                x = ref / mine
                mark = ""
                if goal and x < GOAL:
                    mark = " **miss**"
                    missed.append(f"K={k} {fig} {lib}: {x:.3f}x (goal {GOAL}x)")
                row.append(f"{cell(mine, unit[group])}, {x:.3f}x{mark}")
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    lines.append(f"Goal: every raw row at least {GOAL}x faster than basalt. Missed: " +
                 ("; ".join(missed) if missed else "none"))
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    return bench_json.exit_status("spline_peers.py", missed)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Runs bench_core and prints its timings as ratios to Eigen's quaternion product.

    benchmarks/ratios.py BUILD/benchmarks/bench_core [bench_core options...]

Every option ratios.py does not know is passed to bench_core, e.g.
--benchmark_repetitions=3 --benchmark_min_time=0.2.  With repetitions, each benchmark's
median is used.  Output (markdown): one table with a row per operation and a column per
group, each cell time / time(Eigen/quat_product) of the same run; one table of the Eigen
baselines.  The comparison with Sophus, manif and smooth is measured in one run by
bench_peers (benchmarks/peer_ratios.py).  --json FILE reads a saved run instead of running
(bench_core --benchmark_format=json > FILE), --save FILE keeps the run's JSON.
"""

import argparse
import sys

import bench_json

GROUPS = ["U1", "SO2", "S3", "SO3", "SE2", "SE3", "SE23", "RxSO3", "Sim3", "SGal3"]
# Row order (bench_core's); operations not listed here follow in the order of the run.
OPS = ["exp", "log", "compose", "inverse", "act", "Ad", "dr_exp", "dr_expinv", "compose_jac",
       "act_jac", "rplus", "rplus_jac", "rminus", "rminus_jac"]
BASELINE = "Eigen/quat_product"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def fmt(x):
    return "-" if x is None else f"{x:.3g}" if x < 1000 else f"{x:.0f}"


def repetitions(report):
    n = max((b.get("repetitions", 1) for b in report["benchmarks"]), default=1)
    return f"median of {n} repetitions" if n > 1 else "single run (no repetitions)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench", nargs="?", help="path to bench_core")
    parser.add_argument("--time", choices=["cpu", "real"], default="cpu",
                        help="which time to use (default cpu: robust to preemption)")
    parser.add_argument("--json", help="read this saved JSON run instead of running")
    parser.add_argument("--save", help="write the run's JSON here")
    args, args.extra = parser.parse_known_args()
    if not args.bench and not args.json:
        parser.error("give the path to bench_core (or --json FILE)")

    report = bench_json.load(args.bench, args.extra, args.json, args.save)
    times, _ = bench_json.times_ns(report, args.time + "_time")
    if BASELINE not in times:
        sys.exit(f"ratios.py: {BASELINE} is not in the run (check --benchmark_filter)")
    base = times[BASELINE]
    ratio = {name: t / base for name, t in times.items()}

    ctx = report.get("context", {})
    print(f"Run {ctx.get('date', '?')} on {ctx.get('host_name', '?')}, "
          f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz; "
          f"{args.time} time, {repetitions(report)}.\n")

    ops = [op for op in OPS if any(f"{g}/{op}" in times for g in GROUPS)]
    for name in times:
        group, _, op = name.partition("/")
        if group in GROUPS and op not in ops:
            ops.append(op)
    groups = [g for g in GROUPS if any(f"{g}/{op}" in times for op in ops)]
    rows = [[op] + [fmt(ratio.get(f"{g}/{op}")) for g in groups] for op in ops]
    print(table([f"op (/ {BASELINE} = {base:.2f} ns)"] + groups, rows))

    eigen = sorted((n for n in times if n.startswith("Eigen/")), key=lambda n: times[n])
    print()
    print(table(["Eigen baseline", "ns", "ratio"],
                [[n, fmt(times[n]), fmt(ratio[n])] for n in eigen]))


if __name__ == "__main__":
    main()

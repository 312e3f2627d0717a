#!/usr/bin/env python3
"""Runs bench_core and prints its timings as ratios to Eigen's quaternion product.

    benchmarks/ratios.py BUILD/benchmarks/bench_core [--peers] [bench_core options...]

Every option ratios.py does not know is passed to bench_core, e.g.
--benchmark_repetitions=3 --benchmark_min_time=0.2.  With repetitions, each benchmark's
median is used.  Output (markdown): one table with a row per operation and a column per
group, each cell time / time(Eigen/quat_product) of the same run; one table of the Eigen
baselines; with --peers, the comparison of SO3 and SE3 with the peer figures below and
the geometric mean of liekit / peer.  --json FILE reads a saved run instead of running
(bench_core --benchmark_format=json > FILE), --save FILE keeps the run's JSON.
"""

import argparse
import json
import math
import statistics
import subprocess
import sys

GROUPS = ["U1", "SO2", "S3", "SO3", "SE2", "SE3"]
# Row order (bench_core's); operations not listed here follow in the order of the run.
OPS = ["exp", "log", "compose", "inverse", "act", "Ad", "dr_exp", "dr_expinv", "compose_jac",
       "act_jac", "rplus", "rplus_jac", "rminus", "rminus_jac"]
BASELINE = "Eigen/quat_product"
UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}

# Ratio to Eigen's quaternion product of the fastest of Sophus / manif / smooth, measured
# for the project on this machine kind with g++ 12 -O3 -march=native.
PEERS = {
    "SO3": {"exp": 9.0, "log": 14, "compose": 3.1, "inverse": 3.9, "act": 1.8, "Ad": 1.7,
            "dr_exp": 17, "compose_jac": 12},
    "SE3": {"exp": 26, "log": 39, "compose": 4.7, "inverse": 13, "act": 2.1, "Ad": 13,
            "dr_exp": 63, "compose_jac": 81},
}
FLAG_ABOVE = 1.5  # operations slower than this multiple of their peer are listed


def load(args):
    if args.json:
        with open(args.json, encoding="utf-8") as f:
            return json.load(f)
    cmd = [args.bench, "--benchmark_format=json", *args.extra]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    if args.save:
        with open(args.save, "w", encoding="utf-8") as f:
            f.write(out)
    return json.loads(out)


def times_ns(report, metric):
    """Median time in ns of each benchmark: the median aggregate, else of the repetitions."""
    runs, medians = {}, {}
    for b in report["benchmarks"]:
        name = b.get("run_name", b["name"])
        t = b[metric] * UNIT_NS[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[name] = t
        else:
            runs.setdefault(name, []).append(t)
    times = {name: statistics.median(ts) for name, ts in runs.items()}
    times.update(medians)
    return times


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def fmt(x):
    return "-" if x is None else f"{x:.2f}" if x < 10 else f"{x:.1f}" if x < 100 else f"{x:.0f}"


def repetitions(report):
    n = max((b.get("repetitions", 1) for b in report["benchmarks"]), default=1)
    return f"median of {n} repetitions" if n > 1 else "single run (no repetitions)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench", nargs="?", help="path to bench_core")
    parser.add_argument("--peers", action="store_true", help="compare SO3/SE3 with the peers")
    parser.add_argument("--time", choices=["cpu", "real"], default="cpu",
                        help="which time to use (default cpu: robust to preemption)")
    parser.add_argument("--json", help="read this saved JSON run instead of running")
    parser.add_argument("--save", help="write the run's JSON here")
    args, args.extra = parser.parse_known_args()
    if not args.bench and not args.json:
        parser.error("give the path to bench_core (or --json FILE)")

    report = load(args)
    times = times_ns(report, args.time + "_time")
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

    if args.peers:
        print()
        print(peer_comparison(ratio))


def peer_comparison(ratio):
    rows, quotients, worst = [], [], []
    for group, figures in PEERS.items():
        for op, peer in figures.items():
            mine = ratio.get(f"{group}/{op}")
            q = None if mine is None else mine / peer
            if q is not None:
                quotients.append(q)
                if q > FLAG_ABOVE:
                    worst.append((q, f"{group}/{op}"))
            rows.append([f"{group}/{op}", fmt(mine), fmt(peer), fmt(q)])
    out = [table(["operation", "liekit", "peer", "liekit / peer"], rows), ""]
    if quotients:
        gmean = math.exp(sum(math.log(q) for q in quotients) / len(quotients))
        out.append(f"Geometric mean of liekit / peer over {len(quotients)} operations: "
                   f"{gmean:.2f}")
    worst.sort(reverse=True)
    out.append(f"Above {FLAG_ABOVE}x the peer: " +
               (", ".join(f"{n} ({q:.1f}x)" for q, n in worst) if worst else "none"))
    return "\n".join(out)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Runs bench_peers and compares liekit with the fastest peer, operation by operation.

    benchmarks/peer_ratios.py BUILD/benchmarks/bench_peers [--json FILE] [--save FILE]
                              [--markdown FILE] [bench_peers options...]

bench_peers times liekit, Sophus, manif and smooth on the same inputs in one run (see
benchmarks/peers/peers.hpp); unknown options go to it.  By default the run takes 5
repetitions in random interleaving order (so that a slow phase of the machine does not fall
on one library), and each benchmark's median is used.  Prints one table per group: for each
operation liekit's time, each peer's, the fastest peer's and the ratio liekit / fastest peer
(three digits).  Beside SO2 and SO3, for reference, liekit's groups that store what the peers
store there: U1 (a unit complex number, where liekit's SO2 stores the 2x2 matrix) and S3 (a
unit quaternion, log range [0, 2 pi], where liekit's SO3 stores the 3x3 matrix); the goal is
on SO2 and SO3.  Exits 1 when the goal is missed: an operation of SO2, SO3, SE2 or SE3 above
GOAL_MAX times its fastest peer, or their geometric mean above GOAL_GMEAN; an operation of the
newer groups (SE23 and SGal3 against manif's SE_2(3) and SGal(3), RxSO3 and Sim3 against
Sophus's) above GOAL_MAX_NEW times its fastest peer (issue 21: at or
below the faster peer).
"""

import argparse
import math
import sys

import bench_json

GROUPS = ["SO2", "SO3", "SE2", "SE3"]
NEW_GROUPS = ["SE23", "SGal3", "RxSO3", "Sim3"]  # with their own goal, outside the geometric mean
REFERENCE = {"SO2": "U1", "SO3": "S3"}  # liekit's group with the peers' storage
PEERS = ["Sophus", "manif", "smooth"]
OPS = ["exp", "log", "compose", "inverse", "act", "Ad", "dr_exp", "dr_expinv", "compose_jac",
       "act_jac", "rplus", "rplus_jac", "rminus", "rminus_jac"]
GOAL_MAX = 1.1    # no operation above 1.1x the fastest peer (issue 19, item 8)
GOAL_GMEAN = 0.7  # geometric mean of liekit / fastest peer at or below 0.7
GOAL_MAX_NEW = 1.0  # the newer groups: no operation above the fastest peer (issue 21)
DEFAULT_RUN = ["--benchmark_repetitions=5", "--benchmark_enable_random_interleaving=true",
               "--benchmark_min_time=0.1"]


def fmt(t):
    return "-" if t is None else f"{t:.3g}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench", nargs="?", help="path to bench_peers")
    parser.add_argument("--json", help="read this saved JSON run instead of running")
    parser.add_argument("--save", help="write the run's JSON here")
    parser.add_argument("--markdown", help="also write the tables to this file")
    parser.add_argument("--time", choices=["cpu", "real"], default="cpu")
    args, args.extra = parser.parse_known_args()
    if not args.bench and not args.json:
        parser.error("give the path to bench_peers (or --json FILE)")

    report = bench_json.load(args.bench, args.extra or DEFAULT_RUN, args.json, args.save)
    t, reps = bench_json.times_ns(report, args.time + "_time")
    ctx = report.get("context", {})
    out = [f"Run {ctx.get('date', '?')} on {ctx.get('host_name', '?')}, "
           f"{ctx.get('num_cpus', '?')} CPUs; {args.time} time in ns, median of {reps} "
           f"repetitions; ratio = liekit / fastest peer.", ""]

    ratios, above = [], []
    for g in GROUPS + NEW_GROUPS:
        ref = REFERENCE.get(g)
        goal = GOAL_MAX_NEW if g in NEW_GROUPS else GOAL_MAX
        header = ["op", "liekit"] + ([f"liekit {ref}"] if ref else []) + PEERS + \
                 ["fastest peer", "ratio"]
        rows = []
        for op in OPS:
            mine = t.get(f"{g}/{op}/liekit")
            peers = {p: t.get(f"{g}/{op}/{p}") for p in PEERS}
            known = {p: v for p, v in peers.items() if v is not None}
            if mine is None or not known:
                continue
            best = min(known, key=known.get)
            q = mine / known[best]
            if g in GROUPS:
                ratios.append(q)
            if q > goal:
                above.append(f"{g}/{op} {q:.3f}x ({best}; goal {goal}x)")
            row = [op, fmt(mine)] + ([fmt(t.get(f"{ref}/{op}/liekit"))] if ref else [])
            rows.append(row + [fmt(peers[p]) for p in PEERS] + [best, f"{q:.3f}"])
        out += [f"**{g}**", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        out += ["| " + " | ".join(r) + " |" for r in rows] + [""]

    if not ratios and not any(r.startswith("|") for r in out):
        sys.exit("peer_ratios.py: no operation of liekit and a peer in the run")
    gmean = math.exp(sum(map(math.log, ratios)) / len(ratios)) if ratios else 0.0
    if ratios:
        out.append(f"Geometric mean of liekit / fastest peer over {len(ratios)} operations of "
                   f"{', '.join(GROUPS)}: {gmean:.3f} (goal <= {GOAL_GMEAN}).")
    out.append(f"Above the goal ({GOAL_MAX}x the fastest peer; {GOAL_MAX_NEW}x for "
               f"{', '.join(NEW_GROUPS)}): " + (", ".join(above) if above else "none"))
    text = "\n".join(out)
    print(text)
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    missed = ["above the goal: " + ", ".join(above)] if above else []
    if gmean > GOAL_GMEAN:
        missed.append(f"geometric mean {gmean:.3f} > {GOAL_GMEAN}")
    return bench_json.exit_status("peer_ratios.py", missed)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Runs bench_spline and prints its timings in units of one exp of the same group, measured in
the same run, and the issue's goals.  The spline rows here are liekit's own: value, vel, acc
and Jacobians on a built spline (v_j cached at construction) and from raw control points
(segment_value_jac, the residuals).  The comparison with basalt-headers' splines, timed in the
same run on the same inputs, is benchmarks/spline_peers.py; the only basalt figures here are
those of its Ceres autodiff residual, measured for the project on this machine kind (not in
this run), beside liekit's residual under Ceres autodiff, whose Jets evaluate the spline
analytically (evaluate_dual) where basalt differentiates its spline through the Jets.

    benchmarks/spline_units.py BUILD/benchmarks/bench_spline [bench_spline options...]

Options it does not know go to bench_spline (e.g. --benchmark_repetitions=5); with
repetitions the median is used, or with --min the fastest repetition (the estimate least
disturbed by other work on a shared machine; pair it with
--benchmark_enable_random_interleaving=true so that every figure and its exp unit see the same
conditions).  --json FILE reads a saved run (--benchmark_format=json).  --markdown separates
the tables and lines by blank lines and lists the ratio lines (scripts/figures.sh writes that
output into docs/spline.md).  Exits 1 when an SO3 figure misses its goal against basalt.
"""

import argparse
import statistics
import sys

import bench_json

# basalt-headers' Ceres autodiff of a value residual in exp units (cubic, quintic), SO3, stored
# (not this run), beside liekit's (TangentAutoDiffCost) and ceres::AutoDiffCostFunction over
# liekit's raw blocks (9 coefficients for SO3, where basalt's quaternion has 4: not held to the
# goal).
BASALT = {
    "residual_tangent": (136, 312),
    "residual_ceres": (136, 312),
}
GOAL = 1.3  # the autodiff residual at least 1.3x below basalt's, in exp units
SE3_GOAL = 2.0  # SE3's value + derivatives + Jacobians within 2x of SO3's, in exp units
NO_GOAL = {"residual_ceres"}
ROWS = ["value", "value_vel_acc", "value_jac", "all", "segment_value_jac", "residual_analytic",
        "residual_tangent", "residual_ceres"]
# What each row computes: "cached" on a built BSpline (the v_j and their Jacobians computed at
# construction), "raw" from the K + 1 control points per call.
LABELS = {
    "value": "cached: value",
    "value_vel_acc": "cached: value + vel + acc",
    "value_jac": "cached: value + control-point Jacobians",
    "all": "cached: value + vel + acc + all their Jacobians",
    "segment_value_jac": "raw: value + Jacobians (eval_segment)",
    "residual_analytic": "raw: residual log(z^-1 x(t)) + Jacobians, analytic",
    "residual_tangent": "raw: the residual under TangentAutoDiffCost",
    "residual_ceres": "raw: the residual under ceres::AutoDiffCostFunction",
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("binary", nargs="?")
    ap.add_argument("--json")
    ap.add_argument("--min", action="store_true", help="fastest repetition instead of the median")
    ap.add_argument("--markdown", action="store_true", help="blank lines between the blocks")
    args, rest = ap.parse_known_args()
    if not args.json and not args.binary:
        ap.error("give the bench_spline binary or --json")
    data = bench_json.load(args.binary, rest, args.json)
    t, _ = bench_json.times_ns(data, pick=min if args.min else statistics.median)
    missed = []
    gap, item = ("\n", "- ") if args.markdown else ("", "")
    for group in ["SO3", "S3", "SE3"]:
        print(f"\n{group}: time / time({group}/exp) of the same run; basalt: its autodiff "
              f"residual, stored figure in its exp units (not this run){gap}")
        print("| figure | K=3 | basalt | K=5 | basalt |")
        print("|---|---|---|---|---|")
        for row in ROWS:
            if not any(f"{group}/K{k}/{row}" in t for k in (3, 5)):
                continue
            cells = []
            for i, k in enumerate((3, 5)):
                unit = t.get(f"{group}/K{k}/exp")
                val = t.get(f"{group}/K{k}/{row}")
                units = val / unit if unit and val else None
                ref = BASALT.get(row, (None, None))[i] if group in ("SO3", "S3") else None
                mark = ""
                if units is not None and ref is not None and row not in NO_GOAL:
                    if units * GOAL > ref:
                        mark = " (goal missed)"
                        missed.append(f"{group}/K{k}/{row}: {units:.1f} units, goal <= "
                                      f"{ref / GOAL:.1f}")
                cells.append(f"{units:.1f}{mark}" if units is not None else "-")
                cells.append(str(ref) if ref is not None else "-")
            print(f"| {LABELS[row]} | " + " | ".join(cells) + " |")
        print(gap, end="")
        for k in (3, 5):
            a = t.get(f"{group}/K{k}/residual_analytic")
            j, c = t.get(f"{group}/K{k}/residual_tangent"), t.get(f"{group}/K{k}/residual_ceres")
            if a and j and c:
                print(f"{item}{group} K={k}: TangentAutoDiffCost / analytic = {j / a:.1f}, "
                      f"AutoDiffCostFunction / analytic = {c / a:.1f}")
    for k in (3, 5):
        so3 = t.get(f"SO3/K{k}/all"), t.get(f"SO3/K{k}/exp")
        se3 = t.get(f"SE3/K{k}/all"), t.get(f"SE3/K{k}/exp")
        if all(so3) and all(se3):
            r = (se3[0] / se3[1]) / (so3[0] / so3[1])
            print(f"{item}K={k}: SE3 / SO3 cost of value + derivatives + Jacobians, in exp units: "
                  f"{r:.3g}{'' if r <= SE3_GOAL else f' (goal missed: <= {SE3_GOAL})'}")
            if r > SE3_GOAL:
                missed.append(f"K={k} SE3 / SO3 all: {r:.3g}, goal <= {SE3_GOAL}")
    return bench_json.exit_status("spline_units.py", missed)


if __name__ == "__main__":
    sys.exit(main())

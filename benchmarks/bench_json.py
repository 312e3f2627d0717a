"""Google Benchmark runs for the scripts beside this file: run a benchmark or read a saved run
(--benchmark_format=json), take one time per benchmark over its repetitions, and end with a
non-zero exit that names every missed goal."""

import json
import statistics
import subprocess
import sys

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def load(bench=None, args=(), json_path=None, save=None):
    """The run of `bench args...`, or the saved run json_path; save: also write the run there."""
    if json_path:
        with open(json_path, encoding="utf-8") as f:
            return json.load(f)
    out = subprocess.run([bench, "--benchmark_format=json", *args], check=True,
                         stdout=subprocess.PIPE, text=True).stdout
    if save:
        with open(save, "w", encoding="utf-8") as f:
            f.write(out)
    return json.loads(out)


def times_ns(report, metric="cpu_time", pick=statistics.median):
    """({benchmark: pick of its repetitions' times in ns}, the largest number of repetitions).

    A benchmark reported by its aggregates only (--benchmark_report_aggregates_only) takes its
    median aggregate."""
    runs, medians = {}, {}
    for b in report["benchmarks"]:
        name = b.get("run_name", b["name"])
        t = b[metric] * UNIT_NS[b.get("time_unit", "ns")]
        if b.get("run_type") != "aggregate":
            runs.setdefault(name, []).append(t)
        elif b.get("aggregate_name") == "median":
            medians[name] = t
    times = {name: pick(ts) for name, ts in runs.items()}
    for name, t in medians.items():
        times.setdefault(name, t)
    return times, max((len(ts) for ts in runs.values()), default=1)


def exit_status(script, missed):
    """0, or 1 after printing the goals missed (a list of strings) on stderr."""
    if not missed:
        return 0
    print(f"{script}: goal missed: " + "; ".join(missed), file=sys.stderr)
    return 1

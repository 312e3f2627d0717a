#!/usr/bin/env python3
"""Runs one benchmark program and prints its figures as the markdown table the docs quote.

    python3 scripts/figures_tables.py ceres BUILD/benchmarks/bench_ceres [bench options...]
    python3 scripts/figures_tables.py control BUILD/benchmarks/bench_control [bench options...]
    python3 scripts/figures_tables.py attitude BUILD/benchmarks/bench_attitude [bench options...]
    python3 scripts/figures_tables.py ode BUILD/benchmarks/bench_ode [bench options...]
    python3 scripts/figures_tables.py lmsparse BUILD/benchmarks/bench_lm_sparse [bench options...]
    python3 scripts/figures_tables.py generate BUILD/benchmarks/bench_posegraph_generate [...]
    python3 scripts/figures_tables.py broad BUILD/benchmarks/broad_eval FILE.csv...
        (also broad-mahony, broad-rest, broad-eskf, broad-eskf-fixed, broad-sensitivity)
    python3 scripts/figures_tables.py nist-lm BUILD/benchmarks/nist_lm FILE.dat...
    python3 scripts/figures_tables.py nist-compare BUILD/benchmarks/nist_compare [options...]
    python3 scripts/figures_tables.py coverage build/coverage/liekit.info

Google Benchmark programs run with --benchmark_format=json; with repetitions the median of each
benchmark is used (`attitude`: the fastest, as its table says).  Exits 1 when a goal that the
table states is missed (control: the MPC time goals; attitude: 100 ns per update in double),
after printing the table.  scripts/figures.sh writes this output into the docs.
"""
import json
import math
import re
import statistics
import subprocess
import sys

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def run_benchmark(exe, args):
    out = subprocess.run([exe, "--benchmark_format=json", *args], check=True,
                         stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def base_name(name):
    """The benchmark's name without Google Benchmark's suffixes (real_time, min_time:...)."""
    parts = [p for p in name.split("/") if p not in ("real_time", "manual_time") and ":" not in p]
    return "/".join(parts)


def collect(report, metric="cpu_time", pick=statistics.median, per_item=False):
    """{name: (time in ns, counters of the first repetition)}, over the repetitions; per_item:
    the time of one item (1 / items_per_second, which Google Benchmark takes from CPU time)."""
    runs, counters = {}, {}
    only_aggregates = all(b.get("run_type") == "aggregate" for b in report["benchmarks"])
    for b in report["benchmarks"]:
        if b.get("error_occurred"):
            continue
        if b.get("run_type") == "aggregate" and not (
                only_aggregates and b.get("aggregate_name") == "median"):
            continue  # the repetitions are used, unless only aggregates were reported
        name = base_name(b.get("run_name", b["name"]))
        if per_item:
            runs.setdefault(name, []).append(1e9 / b["items_per_second"])
        else:
            runs.setdefault(name, []).append(b[metric] * UNIT_NS[b.get("time_unit", "ns")])
        counters.setdefault(name, b)
    return {n: (pick(ts), counters[n]) for n, ts in runs.items()}, \
        max((len(v) for v in runs.values()), default=0)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(map(str, r)) + " |" for r in rows])


def g3(x):
    return f"{x:.3g}"


def duration(ns):
    """A time with 3 significant digits in the unit that suits it."""
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def context_line(report, what):
    ctx = report.get("context", {})
    return (f"Run {ctx.get('date', '?')} on {ctx.get('host_name', '?')}, "
            f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz; {what}.")


def ceres(exe, args):
    report = run_benchmark(exe, args or ["--benchmark_repetitions=5",
                                         "--benchmark_enable_random_interleaving=true"])
    # Solves in wall time (the factorization may run BLAS threads), the rest in CPU time.
    cpu, reps = collect(report)
    wall, _ = collect(report, "real_time")
    t = {n: (wall if n.startswith("solve/") else cpu)[n] for n in cpu}
    paths = ["example", "ceres", "liekit"]
    rows = []
    spec = [("one residual block with Jacobians", "residual_block/{}"),
            ("Jacobian of the whole problem (`Problem::Evaluate`)", "problem_jacobian/{}"),
            ("solve, graph 0 (closure at every pose)", "solve/{}/0"),
            ("solve, graph 1 (closures at 20 % of the poses)", "solve/{}/1")]
    for label, pattern in spec:
        v = [t[pattern.format(p)][0] for p in paths]
        first = t[pattern.format("liekit")][1]
        if "residual_blocks" in first:
            label += f", {int(first['residual_blocks'])} blocks"
        if pattern.startswith("solve"):  # the solver's counter, not the benchmark's loop count
            its = "/".join(str(int(t[pattern.format(p)][1]["iterations"])) for p in paths)
            label += f", iterations {its}"
        rows.append([label] + [duration(x) for x in v] +
                    [f"{v[0] / v[2]:.3g}x", f"{v[1] / v[2]:.3g}x"])
    print(context_line(report, f"median of {reps} repetitions; CPU time, solves in wall time"))
    print()
    print(table(["benchmark", "example", "ceres", "liekit", "liekit vs example",
                 "liekit vs ceres"], rows))
    print()
    costs = []
    for g in (0, 1):
        c = {p: t[f"solve/{p}/{g}"][1] for p in paths}
        costs.append(f"graph {g}: liekit {c['liekit']['final_cost']:.3f}, example "
                     f"{c['example']['final_cost']:.3f}, liekit against ceres "
                     f"{c['liekit'].get('cost_rel_diff', float('nan')):.1e} relative")
    print("Final costs: " + "; ".join(costs) + ".")
    return 0


def control(exe, args):
    report = run_benchmark(exe, args or ["--benchmark_min_time=0.5", "--benchmark_repetitions=5",
                                         "--benchmark_enable_random_interleaving=true"])
    t, reps = collect(report)
    unit = t["exp/SE3"][0]
    goals = {"MPC/unicycle/20": 1e6, "MPC/quadrotor/20": 5e6}  # ns (issue goals)
    spec = [("MPC unicycle, horizon 20", "MPC/unicycle/20"),
            ("MPC unicycle, horizon 40", "MPC/unicycle/40"),
            ("MPC quadrotor, horizon 20", "MPC/quadrotor/20"),
            ("PD on SO3", "PD/SO3"), ("PD on SE2", "PD/SE2"), ("PD on SE3", "PD/SE3"),
            ("Lee attitude", "attitude/Lee"), ("direction-driven attitude", "attitude/direction"),
            ("Lee quadrotor (exact W_d, dW_d)", "quadrotor/Lee")]
    rows, missed = [], []
    for label, name in spec:
        ns, b = t[name]
        goal = ""
        if name in goals:
            ok = ns < goals[name]
            goal = f"< {duration(goals[name])}: {'met' if ok else 'missed'}"
            if not ok:
                missed.append(label)
        qp = f"{b['qp_iterations']:.1f}" if "qp_iterations" in b else ""
        sqp = f"{b['sqp_iterations']:.2f}" if "sqp_iterations" in b else ""
        rows.append([label, duration(ns), f"{ns / unit:.2g}" if ns / unit >= 100 else
                     f"{ns / unit:.1f}", qp, sqp, goal])
    print(context_line(report, f"CPU time, median of {reps} repetitions; one SE3 exp "
                               f"= {unit:.3g} ns"))
    print()
    print(table(["Row", "Time", "Exp units", "QP iterations", "SQP iterations", "Goal"], rows))
    return 1 if missed else 0


def attitude(exe, args):
    report = run_benchmark(exe, args or ["--benchmark_repetitions=10",
                                         "--benchmark_min_time=0.1",
                                         "--benchmark_enable_random_interleaving=true"])
    t, reps = collect(report, pick=min, per_item=True)
    base = t["BM_FlatScalarBaseline9D"][0]

    def cell(name, ratio=False):
        if name not in t:
            return "–"
        ns = t[name][0]
        return f"{ns:.0f} ns" + (f" ({ns / base:.3g}x baseline)" if ratio else "")

    rows = [["flat scalar baseline (first-order step)", cell("BM_FlatScalarBaseline9D"), "–"],
            ["`Mahony<S3d>`, first-order step", cell("BM_Mahony/S3d/9D/first_order"), "–"]]
    for g in ("S3d", "SO3d", "S3f", "SO3f"):
        rows.append([f"`Mahony<{g}>`, exact step", cell(f"BM_Mahony/{g}/9D", g == "S3d"),
                     cell(f"BM_Mahony/{g}/6D")])
    slow = [n for n in t if n.startswith("BM_Mahony/") and "d/" in n and t[n][0] >= 100]
    print(context_line(report, f"CPU time per sample, fastest of {reps} repetitions"))
    print()
    print(table(["", "9D", "6D"], rows))
    print()
    print("Goal: an update under 100 ns in double: " +
          ("met by every double variant." if not slow else "missed by " + ", ".join(slow) + "."))
    return 1 if slow else 0


def ode(exe, args):
    report = run_benchmark(exe, args or ["--benchmark_repetitions=10",
                                         "--benchmark_enable_random_interleaving=true"])
    t, reps = collect(report, pick=min)
    methods = ["Euler", "Heun", "CG3", "RKMK4", "CF4", "DP5(4)"]
    groups = [("SO3d", "SO3d (a(t), trig)"), ("SE3d", "SE3d (a(t), trig)"),
              ("RigidBody", "Bundle<SO3d, R3d> (rigid body)")]
    names = {m: m for m in methods}
    names["DP5(4)"] = next((n.split("/", 1)[1] for n in t if n.startswith("SO3d/") and
                            ("Dormand" in n or "DP" in n)), "DP5(4)")
    rows = []
    for g, label in groups:
        base = t[f"{g}/rhs_x4"][0]
        row = [label, duration(base)]
        row += [f"{t[f'{g}/{names[m]}'][0] / base:.3g}" if f"{g}/{names[m]}" in t else "-"
                for m in methods]
        adaptive = t.get(f"{g}/adaptive_step")
        per_step = adaptive[1].get("per_step") if adaptive else None
        row.append(duration(per_step * 1e9) if per_step else "-")
        rows.append(row)
    print(context_line(report, f"CPU time, fastest of {reps} repetitions; each step / 4 f"))
    print()
    print(table(["group (f)", "4 f"] + methods[:-1] + ["DP5(4) (7 stages)",
                                                        "adaptive, per step"], rows))
    return 0


def lmsparse(exe, args):
    # the solves only (the assemble and residuals rows are posegraph.md's measurement of threads)
    report = run_benchmark(exe, args or ["--benchmark_repetitions=5", "--benchmark_min_time=0.5",
                                         "--benchmark_filter=^(ceres|liekit)_lm/"])
    t, reps = collect(report, "real_time")
    spec = [("Ceres LM, SPARSE_NORMAL_CHOLESKY", "ceres_lm"),
            ("liekit, CHOLMOD `Auto` (default)", "liekit_lm/cholmod_auto"),
            ("liekit, CHOLMOD supernodal AMD", "liekit_lm/cholmod_amd"),
            ("liekit, CHOLMOD supernodal METIS", "liekit_lm/cholmod_metis"),
            ("liekit, CHOLMOD simplicial AMD", "liekit_lm/cholmod_simplicial"),
            ("liekit, Eigen SimplicialLDLT", "liekit_lm/eigen_ldlt")]
    rows, worst = [], 0.0
    for label, name in spec:
        row = [label]
        for g in (0, 1):
            key = f"{name}/{g}"
            if key not in t:
                row.append("-")
                continue
            ns, b = t[key]
            its = int(b["iterations"])
            if name == "ceres_lm":
                row.append(f"{duration(ns)} ({its} iterations)")
            else:
                worst = max(worst, b.get("cost_rel_diff", 0.0))
                picked = f"; {b['label']}" if name.endswith("auto") and b.get("label") else ""
                row.append(f"{duration(ns)} ({ns / t[f'ceres_lm/{g}'][0]:.3g}x, {its}"
                           f" iterations{picked})")
        rows.append(row)
    print(context_line(report, f"wall time, median of {reps} repetitions"))
    print()
    print(table(["solver", "graph 0", "graph 1"], rows))
    print()
    print(f"Largest relative difference of liekit's final cost from Ceres': {worst:.1e}.")
    return 0


def generate(exe, args):
    report = run_benchmark(exe, args or ["--benchmark_repetitions=3"])
    t, reps = collect(report)
    rows = [[name.split("/", 1)[1], duration(ns)] for name, (ns, _) in t.items()]
    print(context_line(report, f"CPU time, median of {reps} repetitions"))
    print()
    print(table(["shape (2500 SE3 poses, 10 % outlier closures)", "time to generate"], rows))
    return 0


# BROAD's published 9D total RMSE (degrees) of its Mahony and Madgwick (Laidig et al. 2021).
PUBLISHED = {"01": (3.4222, 2.3096), "06": (4.2889, 2.3070), "15": (9.1997, 12.3043),
             "28": (6.3297, 8.3286)}
LINE = re.compile(r"^(TRIAL|MEAN) (?:(\S+) )?filter (\S+) mode (\S+) total_deg (\S+) "
                  r"inclination_deg (\S+) heading_deg (\S+)")
REST = re.compile(r"^REST (\S+) samples (\S+) duration_s (\S+) gyro_noise (\S+) acc_noise (\S+) "
                  r"mag_noise (\S+) bias_sigma (\S+)")


def broad_run(exe, files, extra):
    out = subprocess.run([exe, *extra, *files], check=True, stdout=subprocess.PIPE,
                         text=True).stdout
    scores = {}
    for line in out.splitlines():
        m = LINE.match(line)
        if m:
            trial = m.group(2) or "mean"
            scores[(trial, m.group(4))] = (float(m.group(5)), float(m.group(6)),
                                           float(m.group(7)))
        m = REST.match(line)
        if m:
            scores[(m.group(1), "rest")] = m.groups()[1:]
    return scores


def broad(exe, files):
    runs = {"mahony": broad_run(exe, files, ["--filter", "mahony"]),
            "first": broad_run(exe, files, ["--filter", "mahony", "--first-order"]),
            "eskf": broad_run(exe, files, ["--filter", "eskf"]),
            "fixed": broad_run(exe, files, ["--filter", "eskf-fixed"])}
    trials = [k[0] for k in runs["mahony"] if k[1] == "9D" and k[0] != "mean"] + ["mean"]
    rows = []
    for trial in trials:
        prefix = trial.split("_")[0]
        pub = PUBLISHED.get(prefix)
        if trial == "mean":
            pub = tuple(statistics.mean(v[i] for k, v in PUBLISHED.items()
                                        if any(s.startswith(k) for s in trials))
                        for i in (0, 1))
        totals = {"pub_mahony": pub[0] if pub else None,
                  "mahony": runs["mahony"][(trial, "9D")][0],
                  "pub_madgwick": pub[1] if pub else None,
                  "eskf": runs["eskf"][(trial, "9D")][0]}
        best = min((v for v in totals.values() if v is not None))

        def f(v):
            return "-" if v is None else (f"**{v:.4f}**" if v == best else f"{v:.4f}")

        rows.append([trial.replace("_", " "), f(totals["pub_mahony"]),
                     f"{runs['first'][(trial, '9D')][0]:.4f}", f(totals["mahony"]),
                     f(totals["pub_madgwick"]), f(totals["eskf"]),
                     f"{runs['eskf'][(trial, '9D')][1]:.4f}",
                     f"{runs['mahony'][(trial, '6D')][1]:.4f}",
                     f"{runs['eskf'][(trial, '6D')][1]:.4f}",
                     f"{runs['fixed'][(trial, '9D')][0]:.4f}"])
    print("RMSE in degrees over the movement phase (BROAD's metric); bold: the lowest 9D total.")
    print()
    print(table(["trial", "Mahony 9D total (published)", "Mahony 9D total, first-order step",
                 "Mahony 9D total", "Madgwick 9D total (published)", "ESKF 9D total",
                 "ESKF 9D inclination", "Mahony 6D inclination", "ESKF 6D inclination",
                 "ESKF fixed defaults, 9D total"], rows))
    return 0


# The published 9D (total, heading, inclination) of BROAD's Mahony, and the 6D inclination of
# the authors' C code (the data README), per trial.
PUBLISHED_MAHONY = {"01": (3.4222, 3.2204, 1.1582, 0.5961), "06": (4.2889, 3.8437, 1.9031, 1.2951),
                    "15": (9.1997, 6.9463, 6.0363, 6.9894), "28": (6.3297, 4.4968, 4.4558, 5.1367)}


def broad_mahony(exe, files):
    """Mahony against the published figures, first-order and exact step."""
    first = broad_run(exe, files, ["--filter", "mahony", "--first-order"])
    exact = broad_run(exe, files, ["--filter", "mahony"])
    rows = []
    for trial in [k[0] for k in exact if k[1] == "9D" and k[0] != "mean"]:
        pub = PUBLISHED_MAHONY.get(trial.split("_")[0])
        if pub:
            rows.append([trial, "published"] + [f"{v:.4f}" for v in pub])
        for label, run in (("ours, first-order step", first), ("ours, exact step", exact)):
            t9, t6 = run[(trial, "9D")], run[(trial, "6D")]
            rows.append(["" if pub else trial, label,
                         *(f"{v:.4f}" for v in (t9[0], t9[2], t9[1], t6[1]))])
    print(table(["trial", "", "9D total", "9D heading", "9D inclination", "6D inclination"],
                rows))
    return 0


def broad_eskf(exe, files, extra, label_rows):
    """The ESKF beside the published filters: 9D total, heading, inclination, 6D inclination."""
    eskf = broad_run(exe, files, ["--filter", extra])
    mahony6 = broad_run(exe, files, ["--filter", "mahony"]) if label_rows else None
    trials = [k[0] for k in eskf if k[1] == "9D" and k[0] != "mean"] + ["mean"]
    rows = []
    for trial in trials:
        key = trial.split("_")[0]
        pub = PUBLISHED.get(key)
        if trial == "mean":
            pub = tuple(statistics.mean(v[i] for v in PUBLISHED.values()) for i in (0, 1))
        e9, e6 = eskf[(trial, "9D")], eskf[(trial, "6D")]
        m6 = (statistics.mean(v[3] for v in PUBLISHED_MAHONY.values()) if trial == "mean"
              else PUBLISHED_MAHONY[key][3])
        best9 = min(e9[0], *pub)
        best6 = min(e6[1], m6)

        def b(v, best, digits):
            return f"**{v:.{digits}f}**" if v == best else f"{v:.{digits}f}"

        rows.append([trial.replace("_", " "), b(e9[0], best9, 3), f"{e9[2]:.3f}", f"{e9[1]:.3f}",
                     b(pub[0], best9, 4), b(pub[1], best9, 4), b(e6[1], best6, 3),
                     b(m6, best6, 3)])
    print(table(["trial", "ESKF 9D total", "heading", "inclination", "Mahony 9D total",
                 "Madgwick 9D total", "ESKF 6D inclination", "Mahony 6D inclination"], rows))
    return 0


def broad_rest(exe, files):
    runs = broad_run(exe, files, ["--filter", "eskf"])
    rows = []
    for (trial, kind), v in runs.items():
        if kind == "rest":
            samples, secs, g, a, m, bias = v
            rows.append([trial.split("_")[0], f"{float(secs):.2f} s, {samples} samples",
                         f"{float(g):.3e}", f"{float(a):.4f}", f"{float(m):.3f}",
                         f"{float(bias):.1e}"])
    print(table(["trial", "rest phase", "σ_g [rad/s/√Hz]", "σ_a [m/s²]", "σ_m [µT]",
                 "initial bias σ [rad/s]"], rows))
    return 0


# The class figures of the rest rule, each times and divided by 3 (docs/eskf.md).
SENSITIVITY = [("none: the rest rule", []),
               ("σ_b / 3", ["--gyro-bias-walk", "6.6667e-6"]),
               ("σ_b × 3", ["--gyro-bias-walk", "6e-5"]),
               ("ε / 3", ["--gyro-scale-error", "3.3333e-4"]),
               ("ε × 3", ["--gyro-scale-error", "3e-3"]),
               ("σ_ψ / 3 = 1°", ["--mag-heading-error-deg", "1"]),
               ("σ_ψ × 3 = 9°", ["--mag-heading-error-deg", "9"]),
               ("T_m / 3", ["--movement-time", "0.33333"]),
               ("T_m × 3 = 3 s", ["--movement-time", "3"])]


def broad_sensitivity(exe, files):
    rows, header = [], None
    for label, extra in SENSITIVITY:
        run = broad_run(exe, files, ["--filter", "eskf", *extra])
        trials = [k[0] for k in run if k[1] == "9D" and k[0] != "mean"]
        header = header or ["class figure changed (`" + "`, `".join(
            x for x in ("--gyro-bias-walk", "--gyro-scale-error", "--mag-heading-error-deg",
                        "--movement-time")) + "`)"] + [t.split("_")[0] for t in trials] + ["mean"]
        rows.append([label + (f" ({' '.join(extra)})" if extra else "")] +
                    [f"{run[(t, '9D')][0]:.3f}" for t in trials + ["mean"]])
    print(table(header, rows))
    return 0


def nist_lm(exe, files):
    out = subprocess.run([exe, *files], stdout=subprocess.PIPE, text=True)
    runs = []
    summary = ""
    for line in out.stdout.splitlines():
        f = line.split()
        if len(f) > 10 and f[1] == "start":
            runs.append((f[0], int(f[2]), int(f[4]), float(f[6])))
        elif "passed," in line:
            summary = line.strip()
    if not runs:
        sys.exit(f"figures_tables.py: {exe} printed no result line")
    lowest = sorted(runs, key=lambda r: r[3])[:3]
    most = max(runs, key=lambda r: r[2])
    rest = max(r[2] for r in runs if r is not most)
    print(table(["problems", "starts", "result (every parameter to LRE >= 6)",
                 "lowest parameter LREs", "most iterations"],
                [[len({r[0] for r in runs}), len(runs), summary,
                  ", ".join(f"{n} start {s} ({lre:.1f})" for n, s, _, lre in lowest),
                  f"{most[0]} start {most[1]}: {most[2]} (every other start at most {rest})"]]))
    return 0 if out.returncode == 0 else 1


def nist_compare(exe, args):
    out = subprocess.run([exe, "--table_only", *(args or ["--table_reps=9"])], check=True,
                         stdout=subprocess.PIPE, text=True).stdout
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("summary ("))
    header = lines[start]
    rows = []
    for line in lines[start + 3:]:
        f = line.split()
        if not f:
            break
        rows.append(f)
    labels = {"liekit": "liekit `optim::solve` (lmder)", "tiny": "`ceres::TinySolver`",
              "ceres": "`ceres::Solve` LM + DENSE_QR"}
    print(header.rstrip(":") + ", all with Jacobians by `ceres::Jet` and tolerances 1e-15.")
    print()
    print(table(["solver", "starts with LRE ≥ 6", "mean parameter LRE", "mean RSS LRE",
                 "mean trial steps", "mean accepted", "time ÷ Ceres (geometric mean)"],
                [[labels.get(r[0], r[0])] + r[1:] for r in rows]))
    failures = lines[lines.index(next(x for x in lines if x.startswith("starts with"))) + 1:]
    failures = [" ".join(x.split()) for x in failures if x.strip()]
    print()
    print("Starts with LRE < 6: " + ("; ".join(failures) if failures else "none") + ".")
    return 0


def coverage(info):
    """Lines and functions of include/liekit covered, from an lcov tracefile."""
    counts = {"LF": 0, "LH": 0, "FNF": 0, "FNH": 0}
    with open(info, encoding="utf-8") as f:
        for line in f:
            key, _, value = line.strip().partition(":")
            if key in counts:
                counts[key] += int(value)
    rows = []
    for label, found, hit in (("lines", "LF", "LH"), ("functions", "FNF", "FNH")):
        total, covered = counts[found], counts[hit]
        pct = math.floor(1000 * covered / total) / 10 if total else 0.0
        rows.append([label, covered, total, f"{pct:.1f} %"])
    print(table(["include/liekit", "covered", "total", "coverage"], rows))
    return 0


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    kind, exe, rest = argv[1], argv[2], argv[3:]
    commands = {"ceres": ceres, "control": control, "attitude": attitude, "ode": ode,
                "lmsparse": lmsparse, "generate": generate, "broad": broad,
                "broad-mahony": broad_mahony, "broad-rest": broad_rest,
                "broad-sensitivity": broad_sensitivity,
                "broad-eskf": lambda e, f: broad_eskf(e, f, "eskf", True),
                "broad-eskf-fixed": lambda e, f: broad_eskf(e, f, "eskf-fixed", True), "nist-lm": nist_lm,
                "nist-compare": nist_compare}
    if kind == "coverage":
        return coverage(exe)
    if kind not in commands:
        sys.exit(f"figures_tables.py: unknown table '{kind}' (one of "
                 f"{', '.join(list(commands) + ['coverage'])})")
    return commands[kind](exe, rest)


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env python3
"""Draws the pictures of docs/ from the CSV files the examples write.

    python3 scripts/plot.py [--build build/default] [--out docs/images] [--only EXAMPLE...]

Runs each known example with a CSV path, then plots that CSV with matplotlib (Debian:
python3-matplotlib).  One function per picture; each names the example it comes from.
"""
import argparse
import csv
import datetime
import pathlib
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot.py: {path} has no rows")
    return {key: [float(r[key]) for r in rows] for key in rows[0]}


def pose_graph(data, png):
    """examples/ceres_pose_graph: truth, dead reckoning and the Ceres solution, in 3D."""
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for name, style in (("truth", "k-"), ("initial", "r--"), ("solved", "b:")):
        ax.plot(data[f"{name}_x"], data[f"{name}_y"], data[f"{name}_z"], style, label=name,
                linewidth=1.2)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title("SE3 pose graph: dead reckoning and the Ceres solution")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def spline_fit(data, png):
    """examples/spline_fit: noisy SE3 samples, the fitted cubic B-spline and the truth (top view
    and height), and the fit's errors along time."""
    fig = plt.figure(figsize=(11, 7.5))
    top = fig.add_subplot(2, 2, 1)
    top.plot(data["sample_x"], data["sample_y"], ".", color="0.6", markersize=2, label="samples")
    top.plot(data["truth_x"], data["truth_y"], "k-", linewidth=1.2, label="truth")
    top.plot(data["fit_x"], data["fit_y"], "b--", linewidth=1.2, label="fit")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_aspect("equal")
    top.set_title("position, top view")
    top.legend(fontsize=8)
    side = fig.add_subplot(2, 2, 2)
    side.plot(data["t"], data["sample_z"], ".", color="0.6", markersize=2, label="samples")
    side.plot(data["t"], data["truth_z"], "k-", label="truth")
    side.plot(data["t"], data["fit_z"], "b--", label="fit")
    side.set_xlabel("t [s]")
    side.set_ylabel("z [m]")
    side.set_title("height")
    err = fig.add_subplot(2, 1, 2)
    err.plot(data["t"], data["vel_error"], "r-", label="|body velocity error| (fit - truth)")
    err.plot(data["t"], data["rot_error"], "g-", label="rotation error [rad]")
    err.set_xlabel("t [s]")
    err.set_title("errors of the fit")
    err.legend(fontsize=8)
    fig.suptitle("Cubic B-spline on SE3 fitted to noisy samples (liekit::spline::fit_bspline)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def banana(data, png):
    """examples/banana: Monte Carlo end positions of a noisy unicycle on SE2, the first-order
    Cartesian ellipse and the banana (the exponential-coordinates Gaussian's 86.5 % contour)."""
    import numpy as np

    kind = np.array(data["kind"])
    x, y, value = np.array(data["x"]), np.array(data["y"]), np.array(data["value"])
    nx, ny = (int(v) for v in (x[kind == 4][0], y[kind == 4][0]))
    level = value[kind == 5][0]
    gx = x[kind == 3].reshape(nx, ny)
    gy = y[kind == 3].reshape(nx, ny)
    gz = value[kind == 3].reshape(nx, ny)
    fig, ax = plt.subplots(figsize=(8, 6.5))
    ax.plot(x[kind == 0], y[kind == 0], ".", color="0.55", markersize=2, label="Monte Carlo end positions")
    ax.plot(x[kind == 2], y[kind == 2], "k-", linewidth=1.2, label="mean path")
    ax.plot(x[kind == 1], y[kind == 1], "r--", linewidth=1.5,
            label="first-order Cartesian ellipse (2 sigma)")
    ax.contour(gx, gy, gz, levels=[level], colors="b", linewidths=1.8)
    ax.plot([], [], "b-", linewidth=1.8, label="exponential-coordinates Gaussian, 86.5 % contour")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title("The banana distribution: a unicycle on SE2 with a noisy turn rate")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def attitude(data, png):
    """examples/attitude: Mahony 9D and 6D on a BROAD trial (sensor -> ENU, ZYX Euler angles)
    against the optical truth, and the BROAD error angles over time (movement phase shaded)."""
    import numpy as np

    t = np.array(data["t"])
    moving = np.array(data["movement"]) > 0.5

    def unwrapped(angle):  # break the line where an angle wraps at +-180 degrees
        a = np.array(angle, dtype=float)
        jump = np.abs(np.diff(a)) > 180
        a[1:][jump] = np.nan
        return a

    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    for ax, name in zip(axes[:3], ("roll", "pitch", "yaw")):
        ax.plot(t, unwrapped(data[f"{name}_true"]), "k-", linewidth=1.6, label="optical truth")
        ax.plot(t, unwrapped(data[f"{name}_9d"]), "b-", linewidth=0.8, label="Mahony 9D")
        ax.plot(t, unwrapped(data[f"{name}_6d"]), "r:", linewidth=0.9, label="Mahony 6D")
        ax.set_ylabel(f"{name} [deg]")
    axes[0].legend(fontsize=8, loc="upper right")
    err = axes[3]
    err.plot(t, data["total_9d"], "b-", linewidth=0.8, label="9D total")
    err.plot(t, data["heading_9d"], "c-", linewidth=0.6, label="9D heading")
    err.plot(t, data["inclination_9d"], "g-", linewidth=0.6, label="9D inclination")
    err.plot(t, data["inclination_6d"], "r:", linewidth=0.9, label="6D inclination")
    err.set_ylabel("error [deg]")
    err.set_xlabel("t [s]")
    err.legend(fontsize=8, loc="upper right", ncol=2)
    for ax in axes:
        ax.fill_between(t, 0, 1, where=moving, color="0.92", transform=ax.get_xaxis_transform(),
                        zorder=0)
    fig.suptitle("Mahony filter on BROAD trial 06 (fast rotation); shaded: movement phase (scored)")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def control_attitude(data, png):
    """examples/control_attitude: Lee's and the direction-driven attitude controllers from 179
    degrees off a rotating reference: error angle and |e_w| (log scale), torques, and the
    Lyapunov functions."""
    t = data["t"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    ang, rate, torque, lyap = axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]
    for key, style, label in (("lee", "b-", "Lee"), ("dir", "r--", "direction-driven")):
        ang.semilogy(t, data[f"angle_{key}"], style, linewidth=1.1, label=label)
        rate.semilogy(t, data[f"ew_{key}"], style, linewidth=1.1, label=label)
        lyap.semilogy(t, data[f"V_{key}"], style, linewidth=1.1, label=label)
    for axis, color in zip("xyz", ("tab:blue", "tab:orange", "tab:green")):
        torque.plot(t, data[f"u{axis}_lee"], "-", color=color, linewidth=1.0,
                    label=f"{axis} (Lee)")
        torque.plot(t, data[f"u{axis}_dir"], "--", color=color, linewidth=1.0,
                    label=f"{axis} (direction)")
    ang.set_ylabel("attitude error [deg]")
    ang.set_title("attitude error angle")
    rate.set_ylabel("|e_w| [rad/s]")
    rate.set_title("rate error")
    torque.set_ylabel("torque [N m]")
    torque.set_title("body torques")
    torque.legend(fontsize=7, ncol=3)
    lyap.set_ylabel("V")
    lyap.set_title("Lyapunov functions (15.19), (15.31)")
    for ax in axes.flat:
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    ang.legend(fontsize=8)
    fig.suptitle("Geometric attitude tracking on SO(3) from 179 degrees (zero-order hold, 2 ms)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def control_quadrotor(data, png):
    """examples/control_quadrotor: a quadrotor with Lee's controller through waypoints on a cubic
    B-spline: the path in 3D, the position error (log scale), thrust and torques."""
    t = data["t"]
    fig = plt.figure(figsize=(13, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.15, 1], wspace=0.3)
    path = fig.add_subplot(grid[:, 0], projection="3d")
    path.plot(data["xd"], data["yd"], data["zd"], "k--", linewidth=1.2, label="reference")
    path.plot(data["x"], data["y"], data["z"], "b-", linewidth=1.0, label="quadrotor")
    path.plot(data["x"][:1], data["y"][:1], data["z"][:1], "bo", markersize=5, label="start")
    path.set_xlabel("x [m]")
    path.set_ylabel("y [m]")
    path.set_zlabel("z [m]")
    path.set_title("path")
    path.legend(fontsize=8)
    err = fig.add_subplot(grid[0, 1])
    err.semilogy(t, data["err"], "b-", linewidth=1.0)
    err.set_ylabel("|x - x_d| [m]")
    err.set_title("position error (spline flight from t = 0)")
    err.grid(True, alpha=0.3)
    thrust = fig.add_subplot(grid[1, 1], sharex=err)
    thrust.plot(t, data["thrust"], "k-", linewidth=1.0)
    thrust.set_ylabel("thrust [N]")
    thrust.grid(True, alpha=0.3)
    torque = fig.add_subplot(grid[2, 1], sharex=err)
    for axis, color in zip("xyz", ("tab:blue", "tab:orange", "tab:green")):
        torque.plot(t, data[f"M{axis}"], "-", color=color, linewidth=0.9, label=f"M{axis}")
    torque.set_ylabel("torque [N m]")
    torque.set_xlabel("t [s]")
    torque.legend(fontsize=8, ncol=3)
    torque.grid(True, alpha=0.3)
    fig.suptitle("Quadrotor with Lee's geometric controller on a B-spline reference")
    fig.subplots_adjust(left=0.02, right=0.97, top=0.92, bottom=0.08, hspace=0.35)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def control_unicycle(data, png):
    """examples/control_unicycle: MPC and the geometric tracker on a figure-eight with bounded
    speed and turn rate: the paths, the position errors (log scale) and the inputs."""
    t = data["t"]
    fig = plt.figure(figsize=(13, 7))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.1, 1], wspace=0.25)
    path = fig.add_subplot(grid[:, 0])
    path.plot(data["x_ref"], data["y_ref"], "k--", linewidth=1.2, label="reference")
    path.plot(data["x_mpc"], data["y_mpc"], "b-", linewidth=1.0, label="MPC")
    path.plot(data["x_geo"], data["y_geo"], "r:", linewidth=1.2, label="geometric tracker")
    path.plot(data["x_mpc"][:1], data["y_mpc"][:1], "ko", markersize=5, label="start")
    path.set_aspect("equal")
    path.set_xlabel("x [m]")
    path.set_ylabel("y [m]")
    path.set_title("paths (two laps)")
    path.legend(fontsize=8)
    err = fig.add_subplot(grid[0, 1])
    err.semilogy(t, data["err_mpc"], "b-", linewidth=1.0, label="MPC")
    err.semilogy(t, data["err_geo"], "r:", linewidth=1.2, label="geometric tracker")
    err.set_ylabel("position error [m]")
    err.legend(fontsize=8)
    err.grid(True, alpha=0.3)
    speed = fig.add_subplot(grid[1, 1], sharex=err)
    speed.plot(t, data["v_mpc"], "b-", linewidth=1.0)
    speed.plot(t, data["v_geo"], "r:", linewidth=1.2)
    speed.set_ylabel("speed [m/s]")
    speed.grid(True, alpha=0.3)
    turn = fig.add_subplot(grid[2, 1], sharex=err)
    turn.plot(t, data["w_mpc"], "b-", linewidth=1.0)
    turn.plot(t, data["w_geo"], "r:", linewidth=1.2)
    turn.set_ylabel("turn rate [rad/s]")
    turn.set_xlabel("t [s]")
    turn.grid(True, alpha=0.3)
    fig.suptitle("Unicycle on SE(2): MPC (horizon 2 s, 10 Hz) and the geometric tracker, "
                 "speed <= 1.2 m/s, |turn rate| <= 1.5 rad/s")
    fig.subplots_adjust(left=0.06, right=0.97, top=0.92, bottom=0.08, hspace=0.3)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def layers(png, stamp):
    """The include layers of include/liekit, from the rules scripts/check_layers.py enforces:
    an arrow from A to B means A may include B (the reduction of the rules: what B may include,
    A may too)."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import check_layers  # noqa: E402

    allowed = check_layers.ALLOWED
    edges = {(a, b) for a, targets in allowed.items() for b in targets if a != b}
    reduced = {(a, b) for a, b in edges
               if not any((a, c) in edges and (c, b) in edges for c in allowed if c not in (a, b))}
    place = {"detail": (2.0, 0), "core": (2.0, 1), "optim": (1.2, 2), "ceres": (3.2, 2.6),
             "spline": (1.2, 3), "posegraph": (0.0, 4), "estimation": (1.2, 4.3),
             "control": (2.4, 4)}
    external = {"core": "Eigen 3.4", "optim": "CHOLMOD (optional)", "ceres": "Ceres 2.1"}
    fig, ax = plt.subplots(figsize=(8, 6.2))
    for a, b in sorted(reduced):
        (xa, ya), (xb, yb) = place[a], place[b]
        ax.annotate("", xy=(xb, yb + 0.22), xytext=(xa, ya - 0.22),
                    arrowprops={"arrowstyle": "->", "color": "0.35", "lw": 1.3})
    for name, (x, y) in place.items():
        folder = "include/liekit/*.hpp" if name == "core" else f"{name}/"
        ax.text(x, y, f"{name}\n{folder}", ha="center", va="center", fontsize=9,
                bbox={"boxstyle": "round,pad=0.4", "fc": "#dde8f5" if name in ("core", "detail")
                      else "#f5ecd9", "ec": "0.3"})
        if name in external:
            ax.text(x + 0.75, y, external[name], ha="left", va="center", fontsize=8, color="0.3")
    ax.text(1.6, 5.2, "tests/  benchmarks/  examples/  (may include any layer; "
            "no header includes them)", ha="center", fontsize=8.5, color="0.25")
    ax.set_xlim(-0.8, 4.6)
    ax.set_ylim(-0.6, 5.5)
    ax.axis("off")
    ax.set_title("liekit's include layers: an arrow A -> B means A may include B")
    fig.text(0.01, 0.01, stamp, fontsize=7, color="0.4")
    fig.savefig(png, dpi=110)
    plt.close(fig)


# Pictures that need no example: (name for --only, plot function taking (png, stamp), png name).
DIAGRAMS = [("layers", layers, "layers.png")]

PICTURES = [
    # (example executable, csv name, plot function, png name)
    ("ceres_pose_graph", "ceres_pose_graph.csv", pose_graph, "ceres_pose_graph.png"),
    ("spline_fit", "spline_fit.csv", spline_fit, "spline_fit.png"),
    ("banana", "banana.csv", banana, "banana.png"),
    ("control_attitude", "control_attitude.csv", control_attitude, "control_attitude.png"),
    ("control_quadrotor", "control_quadrotor.csv", control_quadrotor, "control_quadrotor.png"),
    ("control_unicycle", "control_unicycle.csv", control_unicycle, "control_unicycle.png"),
    # An optional fifth item: more arguments for the example, paths relative to the repository
    # (the picture is skipped when such a file is absent).
    ("attitude", "attitude.csv", attitude, "attitude.png",
     ["../shared/data/broad/06_undisturbed_fast_rotation_A.csv"]),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build/default", help="CMake build folder")
    parser.add_argument("--out", default="docs/images", help="where the PNG files go")
    parser.add_argument("--only", nargs="+", metavar="EXAMPLE",
                        help="draw only these examples' pictures (e.g. --only banana)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    repo = pathlib.Path(__file__).resolve().parent.parent
    commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    stamp = (f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d}, commit {commit}, "
             "python3 scripts/plot.py")
    for name, draw, png in DIAGRAMS:
        if args.only and name not in args.only:
            continue
        draw(out / png, stamp)
        print(f"wrote {out / png}")
    for exe, csv_name, plot, png, *extra in PICTURES:
        inputs = [repo / arg for arg in (extra[0] if extra else [])]
        if any(not path.exists() for path in inputs):
            print(f"plot.py: skipped {png}: {', '.join(str(p) for p in inputs)} not found")
            continue
        if args.only and exe not in args.only:
            continue
        program = pathlib.Path(args.build) / "examples" / exe
        if not program.exists():
            sys.exit(f"plot.py: {program} was not built (cmake --build {args.build})")
        csv_path = out / csv_name
        subprocess.run([str(program), str(csv_path), *map(str, inputs)], check=True,
                       stdout=subprocess.DEVNULL)
        plot(read_csv(csv_path), out / png)
        csv_path.unlink()
        print(f"wrote {out / png}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Draws the pictures of docs/ from the CSV files the examples write.

    python3 scripts/plot.py [--build build/default] [--out docs/images]

Runs each known example with a CSV path, then plots that CSV with matplotlib (Debian:
python3-matplotlib).  One function per picture; each names the example it comes from.
"""
import argparse
import csv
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
    fig.suptitle("Cubic B-spline on SE3 fitted to noisy samples (liekit::fit_bspline)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


PICTURES = [
    # (example executable, csv name, plot function, png name)
    ("ceres_pose_graph", "ceres_pose_graph.csv", pose_graph, "ceres_pose_graph.png"),
    ("spline_fit", "spline_fit.csv", spline_fit, "spline_fit.png"),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build/default", help="CMake build folder")
    parser.add_argument("--out", default="docs/images", help="where the PNG files go")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for exe, csv_name, plot, png in PICTURES:
        program = pathlib.Path(args.build) / "examples" / exe
        if not program.exists():
            sys.exit(f"plot.py: {program} was not built (cmake --build {args.build})")
        csv_path = out / csv_name
        subprocess.run([str(program), str(csv_path)], check=True, stdout=subprocess.DEVNULL)
        plot(read_csv(csv_path), out / png)
        csv_path.unlink()
        print(f"wrote {out / png}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Checks the include layers of liekit's headers (docs/architecture.md states the same rules).

Every header under include/liekit belongs to one layer, given by its folder (an umbrella
header include/liekit/<component>.hpp belongs to its component). A header may include the
headers of the layers listed for its own layer in ALLOWED, and the external libraries listed
in EXTERNAL; nothing under include/ may reach tests/ or benchmarks/ or name a path outside
the repository (such as the shared data folder of the developers' checkout).

    scripts/check_layers.py [ROOT]     exit 0 when every include keeps the rules, 1 otherwise
    scripts/check_layers.py --self-test   checks that each rule catches a planted violation
"""
from __future__ import annotations

import pathlib
import re
import sys
import tempfile

# The layers, lowest first, and what each may include of liekit.
LAYERS = ["detail", "core", "ceres", "optim", "spline", "posegraph", "estimation", "control"]
ALLOWED = {
    "detail": {"detail"},
    "core": {"detail", "core"},
    "optim": {"detail", "core", "optim"},
    # the Ceres layer adapts the core's groups and the optimizer's residuals to Ceres
    "ceres": {"detail", "core", "optim", "ceres"},
    "spline": {"detail", "core", "optim", "spline"},
    "posegraph": {"detail", "core", "optim", "spline", "posegraph"},
    "estimation": {"detail", "core", "optim", "spline", "estimation"},
    "control": {"detail", "core", "optim", "spline", "control"},
}
# External libraries each layer may include (the standard library and Eigen: everyone).
EXTERNAL = {
    "ceres": {"ceres"},
    "optim": {"cholmod"},
}
COMPONENTS = {"ceres", "optim", "spline", "posegraph", "estimation", "control"}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
OUTSIDE_PATH = re.compile(r"\.\./shared|/work/|\.\./\.\./\.\.")


def layer_of(rel: pathlib.PurePosixPath) -> str:
    """The layer of a header, from its path relative to include/liekit."""
    if len(rel.parts) == 1:
        stem = rel.stem
        return stem if stem in COMPONENTS else "core"
    return rel.parts[0]


def external_of(target: str) -> str | None:
    """The external library an angle-bracket include names, or None for std / Eigen."""
    head = target.split("/")[0]
    if head.startswith("ceres"):
        return "ceres"
    if head.startswith("cholmod") or head.startswith("suitesparse"):
        return "cholmod"
    if head.startswith("gtest") or head.startswith("gmock") or head.startswith("benchmark"):
        return "test"
    return None


def check(root: pathlib.Path) -> list[str]:
    """Every violation under root/include/liekit, as 'file:line: message'."""
    base = root / "include" / "liekit"
    errors: list[str] = []
    for path in sorted(base.rglob("*.hpp")):
        rel = pathlib.PurePosixPath(path.relative_to(base).as_posix())
        layer = layer_of(rel)
        if layer not in ALLOWED:
            errors.append(f"{path}:1: folder '{layer}' is not a layer of docs/architecture.md")
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            where = f"{path.relative_to(root)}:{number}"
            if OUTSIDE_PATH.search(line):
                errors.append(f"{where}: names a path outside the repository")
            match = INCLUDE.match(line)
            if not match:
                continue
            quote, target = match.groups()
            if quote == '"':
                resolved = (base / rel.parent / target).resolve()
                try:
                    inner = pathlib.PurePosixPath(resolved.relative_to(base.resolve()).as_posix())
                except ValueError:
                    errors.append(f"{where}: includes {target}, outside include/liekit")
                    continue
                to = layer_of(inner)
            elif target.startswith("liekit/"):
                to = layer_of(pathlib.PurePosixPath(target).relative_to("liekit"))
            else:
                lib = external_of(target)
                if lib is not None and lib not in EXTERNAL.get(layer, set()):
                    errors.append(f"{where}: {layer} may not include <{target}>")
                continue
            if to not in ALLOWED[layer]:
                errors.append(f"{where}: {layer} may not include {to} ({target})")
    return errors


def self_test() -> int:
    """Plants one violation per rule in a copy-free scratch tree and expects each to be caught."""
    cases = {
        "core includes a component": ("so9.hpp", '#include "optim/problem.hpp"\n'),
        "detail includes a group": ("detail/x.hpp", '#include "../so3.hpp"\n'),
        "optim includes ceres": ("optim/x.hpp", '#include "../ceres/manifold.hpp"\n'),
        "optim includes an application": ("optim/y.hpp", '#include "../posegraph/g2o.hpp"\n'),
        "core includes Ceres": ("x.hpp", "#include <ceres/jet.h>\n"),
        "a header reaches tests/": ("spline/x.hpp", '#include "../../../tests/test_kit.hpp"\n'),
        "an application includes a peer": ("spline/y.hpp", '#include "../control/pd.hpp"\n'),
        "a path outside the repository": ("control/x.hpp", "// see ../shared/data/README.md\n"),
        "a header includes gtest": ("posegraph/x.hpp", "#include <gtest/gtest.h>\n"),
    }
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for name, (file, text) in cases.items():
            for old in (root / "include").rglob("*.hpp") if (root / "include").exists() else []:
                old.unlink()
            target = root / "include" / "liekit" / file
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(text, encoding="utf-8")
            caught = check(root)
            print(f"self-test: {name}: {'caught' if caught else 'MISSED'}")
            failures += not caught
        for old in (root / "include").rglob("*.hpp"):
            old.unlink()
        good = root / "include" / "liekit" / "control" / "ok.hpp"
        good.write_text('#include "../optim/qp.hpp"\n#include <Eigen/Core>\n', encoding="utf-8")
        clean = not check(root)
        print(f"self-test: an allowed include passes: {'yes' if clean else 'NO'}")
        failures += not clean
    print(f"{len(cases) + 1 - failures} passed, {failures} failed")
    return 1 if failures else 0


def main(argv: list[str]) -> int:
    if argv[1:2] == ["--self-test"]:
        return self_test()
    root = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(__file__).resolve().parents[1]
    errors = check(root)
    for e in errors:
        print(e, file=sys.stderr)
    headers = len(list((root / "include" / "liekit").rglob("*.hpp")))
    print(f"check_layers: {headers} headers, {len(errors)} violations")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

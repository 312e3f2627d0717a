#!/usr/bin/env python3
"""Writes the generated blocks of the markdown files (scripts/figures.sh).

    python3 scripts/figures_blocks.py write NAME STAMP OUTPUT FILE.md...
    python3 scripts/figures_blocks.py check OUTDIR FILE.md...
    python3 scripts/figures_blocks.py list FILE.md...

A block is the text between a line `<!-- figures:NAME -->` and a line `<!-- /figures:NAME -->`.
`write` replaces the inside of every block NAME in the files by the line STAMP, a blank line
and the text of the file OUTPUT as it is (what the measurement printed); it fails when no file
has the block, or a block is not closed, and touches nothing outside the blocks.  `check`
compares every block with OUTDIR/NAME.txt (the saved output of its last run) and names the
blocks that differ.  `list` prints each block's name and file.
"""
import pathlib
import re
import sys

OPEN = re.compile(r"^<!-- figures:([a-z0-9-]+) -->$")


def blocks(lines, path):
    """[(name, index of the opening line, index of the closing line)]."""
    found, i = [], 0
    while i < len(lines):
        m = OPEN.match(lines[i])
        if m:
            close = f"<!-- /figures:{m.group(1)} -->"
            try:
                j = lines.index(close, i + 1)
            except ValueError:
                sys.exit(f"figures_blocks.py: {path}:{i + 1}: block '{m.group(1)}' is not "
                         f"closed by '{close}'")
            found.append((m.group(1), i, j))
            i = j
        i += 1
    return found


def read(path):
    return pathlib.Path(path).read_text(encoding="utf-8").split("\n")


def write(name, stamp, output, files):
    body = pathlib.Path(output).read_text(encoding="utf-8").rstrip("\n").split("\n")
    written = 0
    for path in files:
        lines = read(path)
        spans = [b for b in blocks(lines, path) if b[0] == name]
        for _, i, j in reversed(spans):
            lines[i + 1:j] = [stamp, ""] + body
        if spans:
            pathlib.Path(path).write_text("\n".join(lines), encoding="utf-8")
            written += len(spans)
            print(f"figures: wrote block {name} in {path}")
    if not written:
        sys.exit(f"figures_blocks.py: no block '{name}' in {', '.join(files)}")


def check(outdir, files):
    bad = []
    for path in files:
        lines = read(path)
        for name, i, j in blocks(lines, path):
            saved = pathlib.Path(outdir) / f"{name}.txt"
            if not saved.exists():
                continue
            body = saved.read_text(encoding="utf-8").rstrip("\n").split("\n")
            if lines[i + 3:j] != body or lines[i + 2] != "":
                bad.append(f"{path}: {name}")
    for b in bad:
        print(f"figures: block differs from its last output: {b}")
    return 1 if bad else 0


def main(argv):
    if len(argv) >= 6 and argv[1] == "write":
        write(argv[2], argv[3], argv[4], argv[5:])
        return 0
    if len(argv) >= 3 and argv[1] == "check":
        return check(argv[2], argv[3:])
    if len(argv) >= 2 and argv[1] == "list":
        for path in argv[2:]:
            for name, i, _ in blocks(read(path), path):
                print(f"{name} {path}:{i + 1}")
        return 0
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv))

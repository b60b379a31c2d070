#!/usr/bin/env python3
"""Regenerates (or, with --check, compares) the tables of cli/SCHEMA.md that
`stickslip schema --markdown KIND.KEY` prints from the field tables.

Each generated table follows a line `<!-- stickslip schema --markdown KIND.KEY -->`
and ends at the first line that does not start with "|".

  scripts/schema_tables.py [--check] [--cli build/cli/stickslip] [cli/SCHEMA.md]
"""
import argparse
import pathlib
import re
import subprocess
import sys

MARKER = re.compile(r"^<!-- stickslip schema --markdown (\S+) -->$")


def regenerate(text, cli):
    """`text` with every marked table replaced by the CLI's; the list of paths."""
    lines = text.split("\n")
    out, paths, i = [], [], 0
    while i < len(lines):
        out.append(lines[i])
        m = MARKER.match(lines[i])
        i += 1
        if not m:
            continue
        paths.append(m.group(1))
        while i < len(lines) and lines[i].startswith("|"):
            i += 1
        table = subprocess.run([cli, "schema", "--markdown", m.group(1)], check=True,
                               capture_output=True, text=True).stdout
        out.extend(table.rstrip("\n").split("\n"))
    return "\n".join(out), paths


def main():
    root = pathlib.Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", nargs="?", default=str(root / "cli" / "SCHEMA.md"))
    parser.add_argument("--cli", default=str(root / "build" / "cli" / "stickslip"))
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 if stale")
    args = parser.parse_args()
    path = pathlib.Path(args.file)
    text = path.read_text()
    new, paths = regenerate(text, args.cli)
    if args.check:
        if new != text:
            print(f"{path}: tables differ from `stickslip schema --markdown`; run {sys.argv[0]}")
            return 1
        return 0
    path.write_text(new)
    print(f"{path}: {len(paths)} tables ({', '.join(paths)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

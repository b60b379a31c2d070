"""Command line of rig.py: `python3 rig.py JOB.json --out DIR` (placeholder)."""


def main(argv):
    raise SystemExit("not yet")

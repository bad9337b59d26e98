#!/usr/bin/env python3
"""same_table.py A.csv B.csv [ROWS]: the two tables have the same header and the same rows in the same
order, the timing columns (wall_s, collisions_per_s) aside; with ROWS, each has that many rows.
Exit 1 naming the first difference."""
import csv
import sys

TIMING = ("wall_s", "collisions_per_s")


def load(path):
    with open(path) as f:
        header = next(csv.reader(f))
    with open(path) as f:
        rows = [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]
    return header, rows


def main():
    (ha, a), (hb, b) = load(sys.argv[1]), load(sys.argv[2])
    if len(sys.argv) > 3 and len(a) != int(sys.argv[3]):
        sys.exit(f"{sys.argv[1]}: {len(a)} rows, expected {sys.argv[3]}")
    if ha != hb:
        sys.exit(f"headers differ: {sys.argv[1]} vs {sys.argv[2]}")
    if len(a) != len(b):
        sys.exit(f"{len(a)} rows in {sys.argv[1]}, {len(b)} in {sys.argv[2]}")
    for ra, rb in zip(a, b):
        if ra != rb:
            diff = {k: (ra[k], rb.get(k)) for k in ra if ra[k] != rb.get(k)}
            sys.exit(f"row {ra.get('index', '?')} differs: {diff}")


main()

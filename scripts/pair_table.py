#!/usr/bin/env python3
"""The by-displacement table of pair_sweep.py's rows (JSON lines), several files side by side: per
displacement bin the right pairs of all (< 2 m and < 5 deg), the wrong ones, and the right pairs' mean
rotation / translation error.

  python3 scripts/pair_table.py ROWS.jsonl[=LABEL] ... [--bins 0,10,15,20,30] [--seqs 500,501]

A row's bin is the half-open interval [lo, hi) of --bins that holds its displacement; rows outside every
bin are left out. --seqs keeps the rows of those sequences only.
"""
import argparse
import json
import sys


def load(path, seqs):
    try:
        with open(path) as f:
            rows = [json.loads(line) for line in f if line.strip()]
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"pair_table.py: {path}: {e}")
    return [r for r in rows if not seqs or r["sequence"] in seqs]


def cell(rows):
    if not rows:
        return "-"
    right = [r for r in rows if r["right"]]
    wrong = sum(1 for r in rows if r["status"] == "ok" and not r["right"])
    text = f"{len(right)}/{len(rows)} ({100 * len(right) / len(rows):.0f} %)"
    if wrong:
        text += f", {wrong} wrong"
    if right:
        text += (f"; {sum(r['rot_err_deg'] for r in right) / len(right):.3f} deg / "
                 f"{100 * sum(r['trans_err_m'] for r in right) / len(right):.1f} cm")
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+", help="ROWS.jsonl or ROWS.jsonl=LABEL")
    ap.add_argument("--bins", default="0,10,15,20,30", help="bin edges (m), ascending")
    ap.add_argument("--seqs", default="", help="comma-separated sequences to keep (default: all)")
    a = ap.parse_args()
    try:
        edges = [float(x) for x in a.bins.split(",")]
    except ValueError:
        sys.exit(f"pair_table.py: --bins '{a.bins}': expected comma-separated numbers")
    if len(edges) < 2 or any(lo >= hi for lo, hi in zip(edges, edges[1:])):
        sys.exit(f"pair_table.py: --bins '{a.bins}': at least two ascending edges")
    seqs = set(s for s in a.seqs.split(",") if s)
    bins = list(zip(edges, edges[1:]))
    print("| pairs | " + " | ".join(f"{lo:g}-{hi:g} m" for lo, hi in bins) + " |")
    print("|---|" + "---|" * len(bins))
    for spec in a.files:
        path, _, label = spec.partition("=")
        rows = load(path, seqs)
        cells = [cell([r for r in rows if lo <= r["displacement_m"] < hi]) for lo, hi in bins]
        print(f"| {label or path} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

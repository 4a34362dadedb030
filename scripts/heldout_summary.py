#!/usr/bin/env python3
"""The Markdown table of a scripts/heldout_set.sh run: per held-out world and frame delta, each system's t_rel
[%] against the exact trajectory (truth/, where the world has one) with the reference's in brackets (poses/,
what KITTI's devkit reads), "lost" where a step is more than 1 m off the exact trajectory; then per system and
delta the worlds held (no step lost) of those run and the median t_rel over the held ones.

usage: heldout_summary.py OUT [--root ROOT] [--worlds "21 22 ..."]
  OUT holds runs_NN.txt (StickyPillars, A-LOAM's step under the same gate and map, KISS-ICP) and
  runs_baseline_NN.txt (the A-LOAM baseline) as heldout_table.sh writes them; ROOT (default OUT) the worlds,
  whose sequences/NN/simulator.yaml names the profile.
"""
import argparse
import os
import re
import sys

import odometry_runs
from run_experiments import simulator_value

LINE = re.compile(r"^(\S+)\s+delta (\d+)\s+t_rel\s+(\S+) %\s+r_rel\s+(\S+)\s+max_step_m (\S+).*?(?:exact (\S+) / (\S+))?\s*$")
COLUMNS = [("runs", "stickypillars", "A-LOAM + StickyPillars"), ("runs_baseline", "loam", "A-LOAM"),
           ("runs", "loam", "A-LOAM's step, same gate and map"), ("runs", "kiss-icp", "KISS-ICP")]


def read_rows(path):
    """(name, delta) -> (t_rel, exact t_rel or None, max step m) from one heldout_table.sh output."""
    rows = {}
    if os.path.exists(path):
        for line in open(path):
            m = LINE.match(line.rstrip("\n"))
            if m:
                exact = float(m.group(6)) if m.group(6) else None
                t = float(m.group(3)) if m.group(3) != "-" else None
                rows[(m.group(1), int(m.group(2)))] = (t, exact, float(m.group(5)))
    return rows


def cell(row):
    if row is None:
        return "-"
    t, exact, step = row
    main = exact if exact is not None else t
    text = "-" if main is None else f"{main:.2f}"
    if exact is not None and t is not None:
        text += f" ({t:.2f})"
    return text + (" lost" if step > odometry_runs.LOST_M else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--root", default=None)
    ap.add_argument("--worlds", default=None)
    a = ap.parse_args()
    root = a.root or a.out
    worlds = (a.worlds.split() if a.worlds else
              sorted(f[len("runs_"):-len(".txt")] for f in os.listdir(a.out)
                     if re.fullmatch(r"runs_\d+\.txt", f)))
    if not worlds:
        sys.exit(f"heldout_summary.py: no runs_NN.txt under {a.out}")
    files = {w: {kind: read_rows(os.path.join(a.out, f"{kind}_{w}.txt")) for kind in ("runs", "runs_baseline")}
             for w in worlds}
    print("| world | profile | delta | " + " | ".join(c[2] for c in COLUMNS) + " |")
    print("|---|---|---|" + "---|" * len(COLUMNS))
    all_deltas = sorted({d for w in worlds for rows in files[w].values() for (_, d) in rows})
    for w in worlds:
        deltas = sorted({d for rows in files[w].values() for (_, d) in rows})
        for d in deltas:
            cells = [cell(files[w][kind].get((name, d))) for kind, name, _ in COLUMNS]
            profile = simulator_value(root, w, "profile") or "?"
            print(f"| {w} | {profile} | {d} | " + " | ".join(cells) + " |")
    # Per system and delta over the worlds run at that delta: how many held, and the median t_rel of those.
    print()
    print("| delta | " + " | ".join(c[2] for c in COLUMNS) + " |")
    print("|---|" + "---|" * len(COLUMNS))
    for d in all_deltas:
        cells = []
        for kind, name, _ in COLUMNS:
            runs = [(exact if exact is not None else t, t, step)
                    for w in worlds if (name, d) in files[w][kind] for t, exact, step in [files[w][kind][(name, d)]]]
            held, total, median, _ = odometry_runs.held_medians(runs)
            cells.append(f"{held} of {total}" + (f", {median:.2f}" if held else ""))
        print(f"| {d} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

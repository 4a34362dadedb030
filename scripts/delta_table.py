#!/usr/bin/env python3
"""Markdown tables of two scripts/delta_sweep.sh runs side by side: per sequence and delta, each front-end's
t_rel (%) before -> after with the ratio, KISS-ICP's beside; on a drive without ground truth the largest step
error (m) against KISS-ICP at delta 1 instead. Rows "lost" where a step is more than 1 m off.

usage: delta_table.py BEFORE_DIR AFTER_DIR [--frontends "stickypillars loam cv"] [--labels "before" "after"]
"""
import argparse
import json
import os

from heldout_summary import read_rows


def table_rows(path):
    """(name, delta) -> max_step_m from a heldout_table.sh output file."""
    return {key: step for key, (_, _, step) in read_rows(path).items()}


def t_rel(run_dir, seq, name, delta):
    path = (os.path.join(run_dir, seq, "kiss_d%d.txt.eval.json" % delta) if name == "kiss-icp"
            else os.path.join(run_dir, seq, name, "d%d" % delta, "%s.txt.eval.json" % seq))
    if not os.path.exists(path):
        return None
    return json.load(open(path))["t_rel"]


def cell(value, step, unit):
    if value is None:
        return "-"
    text = ("%.3f" % value) if unit == "%" else ("%.3f m" % value)
    return text + (" (lost)" if step is not None and step > 1.0 else "")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--frontends", default="stickypillars loam cv")
    ap.add_argument("--labels", nargs=2, default=["before", "after"])
    args = ap.parse_args()
    frontends = args.frontends.split()
    seqs = sorted(s[:-6] for s in os.listdir(args.after) if s.endswith(".table"))
    for seq in seqs:
        before, after = table_rows(os.path.join(args.before, seq + ".table")), table_rows(os.path.join(args.after, seq + ".table"))
        deltas = sorted({d for (_, d) in after})
        # A sequence with ground truth has an evaluation of some run (KISS-ICP's may not have run: --no-kiss).
        has_gt = any(t_rel(args.after, seq, name, d) is not None for name in frontends + ["kiss-icp"] for d in deltas)
        unit = "%" if has_gt else "m"
        what = "t_rel %" if has_gt else "largest step error against KISS-ICP at delta 1, m"
        print("\n### %s (%s)\n" % (seq, what))
        head = ["delta"] + ["%s %s -> %s" % (fe, args.labels[0], args.labels[1]) for fe in frontends] + ["KISS-ICP"]
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for d in deltas:
            cells = [str(d)]
            for fe in frontends:
                if has_gt:
                    b, a = t_rel(args.before, seq, fe, d), t_rel(args.after, seq, fe, d)
                else:
                    b, a = before.get((fe, d)), after.get((fe, d))
                text = "%s -> %s" % (cell(b, before.get((fe, d)), unit), cell(a, after.get((fe, d)), unit))
                if a is not None and b:
                    text += " (%.2fx)" % (a / b)
                cells.append(text)
            k = t_rel(args.after, seq, "kiss-icp", d) if has_gt else after.get(("kiss-icp", d))
            cells.append(cell(k, after.get(("kiss-icp", d)), unit))
            print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

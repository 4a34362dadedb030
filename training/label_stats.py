#!/usr/bin/env python3
"""Ground-truth statistics per frame delta matches, unmatched and ignored key-points a pair.

    /usr/bin/python3 training/label_stats.py --root build/sim_kitti --seqs 00,01,...,06 --pairs 40
"""
import argparse
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

from sptrain.data import PairSource  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default="build/sim_kitti")
    ap.add_argument("--seqs", default="00,01,02,03,04,05,06")
    ap.add_argument("--deltas", default="1,5,10")
    ap.add_argument("--pairs", type=int, default=40, help="pairs a delta")
    ap.add_argument("--config", default="", help="matcher YAML")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    src = PairSource(a.root, a.seqs.split(","), config=a.config)
    print("| delta | pairs | matches | unmatched | ignored | (per pair, of 500 key-points a scan) |")
    print("|---|---|---|---|---|---|")
    for delta in (int(d) for d in a.deltas.split(",")):
        rng = random.Random(a.seed + delta)
        rows = []
        for k in range(a.pairs):
            seq = k % len(src.seqs)
            i = rng.randrange(len(src.seqs[seq]) - delta)
            g = src.pair(seq, i, delta)["gt"]
            rows.append((len(g["matches"]), (len(g["unmatched_a"]) + len(g["unmatched_b"])) / 2,
                         (g["ignored_a"] + g["ignored_b"]) / 2))
        m, u, ig = np.mean(rows, axis=0)
        lo = np.percentile([r[0] for r in rows], 10)
        print(f"| {delta} | {len(rows)} | {m:.0f} (p10 {lo:.0f}) | {u:.0f} | {ig:.0f} | |", flush=True)


if __name__ == "__main__":
    main()

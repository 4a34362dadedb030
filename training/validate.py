#!/usr/bin/env python3
"""Validation of trained weights with the C++ matcher (the product's path: key-points, pillars, network,
Sinkhorn, mutual matches at the matcher's P >= 0.1, the pose by pose.estimator, consensus by default; no
ICP), per frame delta on held-out simulated sequences, and on the real KITTI scans of ../shared/kitti when
present.

    /usr/bin/python3 training/validate.py --weights models/stickypillars.safetensors \
        --root build/sim_kitti --seqs 07,08,09,10 --pairs 10 --json results/validation.json

A kept match is correct when its key-points lie within 0.5 m of each other under the true motion;
registration succeeds below 2 m and 5 deg. Prints a Markdown table.
"""
import argparse
import json
import os
import random
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

from sptrain import core  # noqa: E402
from sptrain.metrics import correct_matches, pose_fields, summarise  # noqa: E402


def pair_row(matcher, a, b, T):
    t0 = time.perf_counter()
    r = matcher.match(a, b)
    ms = (time.perf_counter() - t0) * 1000
    m = np.asarray(r["matches"]).reshape(-1, 2)
    correct = int(correct_matches(r["keypoints_a"], r["keypoints_b"], m, T).sum())
    row = {"kept": len(m), "correct": correct, "inliers": r["inliers"], "ms": ms}
    row.update(pose_fields(r["status"], r["T_a_b"], T))
    return row


def fmt(name, s):
    return (f"| {name} | {s['pairs']} | {100 * s['precision']:.1f} % | {s['kept_per_pair']:.0f} | "
            f"{s['rot_err_deg']:.3f} | {s['trans_err_m']:.3f} | {100 * s['success']:.1f} % | {s['refused']} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--weights", required=True)
    ap.add_argument("--root", default="build/sim_kitti")
    ap.add_argument("--seqs", default="07,08,09,10")
    ap.add_argument("--deltas", default="1,2,3,4,5,6,7,8,9,10")
    ap.add_argument("--pairs", type=int, default=10, help="pairs a sequence and delta")
    ap.add_argument("--sinkhorn-iterations", type=int, default=0, help="0: the config's (100)")
    ap.add_argument("--min-confidence", type=float, default=-1, help="matching.min_confidence (-1: the config's)")
    ap.add_argument("--estimator", default="", help="pose.estimator: consensus, ransac or ransac_then_consensus "
                    "(empty: the config's, consensus)")
    ap.add_argument("--kitti", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "kitti"))
    ap.add_argument("--json", default="")
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    c = core()
    text = "threads: 1\n"
    if a.sinkhorn_iterations:
        text += f"sinkhorn:\n  iterations: {a.sinkhorn_iterations}\n"
    if a.estimator:
        text += f"pose:\n  estimator: {a.estimator}\n"
    if a.min_confidence >= 0:
        text += f"matching:\n  min_confidence: {a.min_confidence}\n"
    fd, config = tempfile.mkstemp(suffix=".yaml")
    os.write(fd, text.encode())
    os.close(fd)
    matcher = c.Matcher(a.weights, config)
    rng = random.Random(a.seed)
    seqs = [(s, c.Sequence(a.root, s)) for s in a.seqs.split(",")]
    print("| pairs | n | precision | kept a pair | rot. err. [deg] | transl. err. [m] | success | refused |")
    print("|---|---|---|---|---|---|---|---|")
    result = {"weights": a.weights, "deltas": {}}
    all_rows = []
    for delta in (int(d) for d in a.deltas.split(",")):
        rows = []
        for name, s in seqs:
            for _ in range(a.pairs):
                i = rng.randrange(len(s) - delta)
                T = np.linalg.inv(s.gt_lidar(i)) @ s.gt_lidar(i + delta)
                # the scans as sp_match reads them (KITTI's elevation artefact undone)
                rows.append(pair_row(matcher, c.correct_elevation(s.cloud(i)), c.correct_elevation(s.cloud(i + delta)), T))
        all_rows += rows
        result["deltas"][delta] = summarise(rows)
        print(fmt(f"simulated delta {delta}", result["deltas"][delta]), flush=True)
    result["all"] = summarise(all_rows)
    print(fmt("simulated delta 1-10", result["all"]))
    velo = os.path.join(a.kitti, "sequences", "00", "velodyne")
    sem = os.path.join(a.kitti, "semantic_kitti_poses", "00.txt")
    if os.path.exists(os.path.join(velo, "000000.bin")) and os.path.exists(sem):
        P = c.read_poses(sem)
        Tr = c.read_calib_tr(os.path.join(a.kitti, "sequences", "00", "calib.txt"))
        lidar = [np.linalg.inv(Tr) @ p @ Tr for p in P]
        result["real"] = {}
        for i, j in ((0, 1), (0, 2), (1, 2)):
            T = np.linalg.inv(lidar[i]) @ lidar[j]
            row = pair_row(matcher, c.correct_elevation(c.read_bin(f"{velo}/{i:06d}.bin")),
                           c.correct_elevation(c.read_bin(f"{velo}/{j:06d}.bin")), T)
            result["real"][f"{i}-{j}"] = row
            print(fmt(f"real KITTI 00 {i}-{j}", summarise([row])))
    if a.json:
        os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)
    os.unlink(config)


if __name__ == "__main__":
    main()

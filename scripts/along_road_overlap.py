#!/usr/bin/env python3
"""How well a pair's full scans fix the motion along the road, under the true motion.

For each pair I-J of a sequence with ground truth: the off-ground points of scan J (z above the sensor's
ground by more than --clearance, within --range) are laid on scan I by the true pose, then shifted along
I's x (the road) by s = -reach..reach. Each shift's overlap is the share of J's points that land in a voxel
(--voxel) holding one of I's points. The ratio is the best overlap at |s| >= --min-shift over the overlap
at s = 0: near 1, the geometry alone does not fix the motion along the road (guard rails, a median
barrier); above 1, something that moves with the car (a vehicle alongside) favours a wrong motion.

usage: /usr/bin/python3 scripts/along_road_overlap.py ROOT SEQ I-J [I-J ...] [--voxel 0.15] [--json OUT]
"""
import argparse
import json
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, 'training'))
from sptrain import frame_pairs, ground_truth_sequence  # noqa: E402


def voxel_keys(points, voxel):
    v = np.floor(points / voxel).astype(np.int64)
    return (v[:, 0] * 73856093) ^ (v[:, 1] * 19349663) ^ (v[:, 2] * 83492791)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('root')
    ap.add_argument('seq')
    ap.add_argument('pairs', nargs='+', help='I-J frame pairs')
    ap.add_argument('--voxel', type=float, default=0.15, help='m')
    ap.add_argument('--clearance', type=float, default=0.5, help='m above the ground under the sensor')
    ap.add_argument('--mount-height', type=float, default=1.73, help='m, the sensor above the road')
    ap.add_argument('--range', type=float, default=50.0, help='m, x-y')
    ap.add_argument('--reach', type=float, default=4.0, help='m of shift each way')
    ap.add_argument('--step', type=float, default=0.25, help='m')
    ap.add_argument('--min-shift', type=float, default=1.5, help='m')
    ap.add_argument('--json', help='write the rows here')
    a = ap.parse_args()
    seq = ground_truth_sequence(a.root, a.seq, 'along_road_overlap.py')
    pairs = frame_pairs(a.pairs, len(seq), 'along_road_overlap.py')

    def off_ground(k):
        p = seq.cloud(k)[:, :3]
        keep = (p[:, 2] > a.clearance - a.mount_height) & (np.linalg.norm(p[:, :2], axis=1) < a.range)
        return p[keep]

    shifts = np.arange(-a.reach, a.reach + 1e-9, a.step)
    rows = []
    for pair, (i, j) in zip(a.pairs, pairs):
        A, B = off_ground(i), off_ground(j)
        T = np.linalg.inv(seq.gt_lidar(i)) @ seq.gt_lidar(j)
        occupied = np.unique(voxel_keys(A, a.voxel))
        Bt = B @ T[:3, :3].T + T[:3, 3]
        overlap = [float(np.isin(voxel_keys(Bt + [s, 0, 0], a.voxel), occupied).mean()) for s in shifts]
        at0 = overlap[int(np.argmin(np.abs(shifts)))]
        far = [(o, s) for o, s in zip(overlap, shifts) if abs(s) >= a.min_shift - 1e-9]
        best, best_s = max(far)
        row = {'pair': pair, 'displacement_m': float(np.linalg.norm(T[:3, 3])), 'overlap': at0,
               'best_shifted_overlap': best, 'best_shift_m': float(best_s), 'ratio': best / at0 if at0 else float('inf')}
        rows.append(row)
        print(f"{pair}: {row['displacement_m']:.1f} m apart, overlap {at0:.3f}, shifted {best:.3f} at "
              f"{best_s:+.2f} m, ratio {row['ratio']:.2f}", flush=True)
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(rows, f, indent=1)


if __name__ == '__main__':
    main()

#!/usr/bin/env python3
"""Frames FIRST..LAST of a KITTI pose file, re-based so that frame FIRST is the identity: a stretch of a
real trajectory to drive the simulator along (sp_simulate --poses OUT).

usage: scripts/cut_poses.py SRC FIRST LAST OUT

The paper ignores the first 500 frames of sequence 08 (poor ground truth: the pose climbs ~15 m within
~20 m of travel), so a world shaped by 08 beyond that start is cut from frame 500 on. Plain Python: no
packages needed.
"""
import sys

from kitti_poses import read_pose_rows


def read_poses(path):
    return [[m[0:4], m[4:8], m[8:12]] for m in read_pose_rows(path, "cut_poses.py")]


def inverse(P):  # [R | t] -> [R^T | -R^T t]
    R = [[P[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * P[k][3] for k in range(3)) for i in range(3)]
    return [R[i] + [t[i]] for i in range(3)]


def compose(A, B):  # A * B, both 3 x 4 rigid transforms
    return [[sum(A[i][k] * B[k][j] for k in range(3)) + (A[i][3] if j == 3 else 0.0) for j in range(4)]
            for i in range(3)]


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.strip().splitlines()[3])
    src, out = sys.argv[1], sys.argv[4]
    try:
        first, last = int(sys.argv[2]), int(sys.argv[3])
    except ValueError:
        sys.exit(f"cut_poses.py: FIRST and LAST must be frame numbers, got '{sys.argv[2]}' '{sys.argv[3]}'")
    poses = read_poses(src)
    if not 0 <= first < last < len(poses):
        sys.exit(f"cut_poses.py: frames {first}..{last} are not within {src}'s 0..{len(poses) - 1}")
    base = inverse(poses[first])
    with open(out, "w") as f:
        for P in poses[first:last + 1]:
            f.write(" ".join("%.9e" % x for row in compose(base, P) for x in row) + "\n")
    print(f"wrote {out}: frames {first}..{last} of {src} ({last - first + 1} poses)")


if __name__ == "__main__":
    main()

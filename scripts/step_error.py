#!/usr/bin/env python3
"""Largest per-step error of an odometry run against a reference trajectory (> 1 m = lost).
usage: step_error.py RESULT.txt FRAMES.txt REFERENCE.txt [REFERENCE_FRAMES.txt]
The reference is a KITTI pose file of every frame (ground truth), or another run with its frames file
(e.g. KISS-ICP at delta 1 where there is no ground truth). Prints max_step_m, max_step_deg, the step."""
import math
import sys


def load(path):
    out = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        if len(v) == 12:
            out.append([v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]])
    return out


def frames_of(path):
    return [int(x) for x in open(path).read().split()]


def inv(T):
    R = [[T[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * T[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def main():
    result, frames = load(sys.argv[1]), frames_of(sys.argv[2])
    ref = load(sys.argv[3])
    ref_frames = frames_of(sys.argv[4]) if len(sys.argv) > 4 else list(range(len(ref)))
    ref_at = dict(zip(ref_frames, ref))
    worst = (0.0, 0.0, -1)
    for k in range(1, min(len(result), len(frames))):
        a, b = frames[k - 1], frames[k]
        if a not in ref_at or b not in ref_at:
            continue
        E = mul(inv(mul(inv(ref_at[a]), ref_at[b])), mul(inv(result[k - 1]), result[k]))
        m = math.sqrt(sum(E[i][3] ** 2 for i in range(3)))
        deg = math.degrees(math.acos(max(-1.0, min(1.0, (E[0][0] + E[1][1] + E[2][2] - 1) / 2))))
        if m > worst[0]:
            worst = (m, deg, b)
    print(f"max_step_m {worst[0]:.3f} max_step_deg {worst[1]:.2f} at_frame {worst[2]}")


main()

#!/usr/bin/env python3
"""The mean per-step pose error of a trajectory against its ground truth, as a signed vector: a bias, not
a spread. A steady rotation about one axis (a pitch drift from too-low far ground, a yaw drift) shows as a
mean well above zero on that axis, where random per-step errors average out.

usage: scripts/step_bias.py GT.txt RESULT.txt [FRAMES.txt]
  KITTI-format poses (camera frame: x right, y down, z forward); FRAMES (sp_odom's NN_frames.txt) maps each
  result line to its ground-truth line. Prints the mean and standard deviation of the per-step rotation
  error (deg about x, y, z) and translation error (m), and the step length: the sum of the result's step
  lengths against the truth's (a scale bias, which the per-step means spread over three axes).
"""
import math
import sys

from kitti_poses import read_pose_rows


def load(path):
    return [[a[0:4], a[4:8], a[8:12], [0.0, 0.0, 0.0, 1.0]] for a in read_pose_rows(path, "step_bias.py")]


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def inv(T):
    R = [[T[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * T[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def rotation_vector_deg(T):
    c = max(-1.0, min(1.0, (T[0][0] + T[1][1] + T[2][2] - 1) / 2))
    th = math.acos(c)
    if th < 1e-12:
        return [0.0, 0.0, 0.0]
    w = [T[2][1] - T[1][2], T[0][2] - T[2][0], T[1][0] - T[0][1]]
    s = math.degrees(th) / (2 * math.sin(th))
    return [x * s for x in w]


def mean_std(rows):
    n = len(rows)
    m = [sum(r[i] for r in rows) / n for i in range(3)]
    s = [math.sqrt(sum((r[i] - m[i]) ** 2 for r in rows) / n) for i in range(3)]
    return m, s


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    gt, est = load(sys.argv[1]), load(sys.argv[2])
    frames = list(range(len(est)))
    if len(sys.argv) == 4:
        with open(sys.argv[3]) as f:
            frames = [int(line) for line in f if line.strip()]
    if len(frames) != len(est):
        sys.exit(f"step_bias.py: {len(est)} poses but {len(frames)} frame indices")
    if len(est) < 2 or max(frames) >= len(gt):
        sys.exit("step_bias.py: needs two poses or more, each with a ground-truth line")
    rot, trans, length, gt_length = [], [], 0.0, 0.0
    for k in range(1, len(est)):
        g = mul(inv(gt[frames[k - 1]]), gt[frames[k]])
        e = mul(inv(est[k - 1]), est[k])
        D = mul(inv(g), e)
        rot.append(rotation_vector_deg(D))
        trans.append([D[0][3], D[1][3], D[2][3]])
        length += math.sqrt(sum(e[i][3] ** 2 for i in range(3)))
        gt_length += math.sqrt(sum(g[i][3] ** 2 for i in range(3)))
    (rm, rs), (tm, ts) = mean_std(rot), mean_std(trans)
    print("rotation error per step [deg] about x y z: mean %+.5f %+.5f %+.5f  std %.5f %.5f %.5f" % (*rm, *rs))
    print("translation error per step [m] along x y z: mean %+.5f %+.5f %+.5f  std %.5f %.5f %.5f" % (*tm, *ts))
    if gt_length > 0:  # a scale bias: the steps' lengths summed against the truth's
        print("step length: %+.3f %% (%.3f m over %.3f m)" % (100 * (length - gt_length) / gt_length, length - gt_length, gt_length))


if __name__ == "__main__":
    main()

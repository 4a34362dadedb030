"""Training pairs from the simulated KITTI-like set: frame pairs with delta 1-10, the C++ features under a
random augmentation (training/augment.hpp), ground truth from the C++ labeller (matcher/ground_truth.hpp)."""
import math
import random
from dataclasses import dataclass

import numpy as np
import torch

from . import core


@dataclass
class AugmentConfig:
    # A random yaw of the whole pair (the world's orientation), plus a small extra yaw of each scan: the
    # relative rotation of odometry pairs stays as small as a car's (independent random yaws would ask
    # the network for rotation-invariant descriptors, which KITTI-like pairs never need; measured: with
    # them nothing was learned in 0.5 h).
    max_yaw_deg: float = 180.0
    max_relative_yaw_deg: float = 3.0
    max_tilt_deg: float = 2.0       # small roll and pitch of each scan
    dropout: float = 0.1            # point dropout probability (up to)
    jitter: float = 0.01            # m, coordinate noise (up to)


def rotation(yaw, roll, pitch):
    cy, sy, cr, sr, cp, sp_ = math.cos(yaw), math.sin(yaw), math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
    return Rz @ Ry @ Rx


class PairSource:
    """Random (sequence, i, i + delta) pairs; `sample` returns a dict with tensors and ground truth."""

    def __init__(self, root, sequences, min_delta=1, max_delta=10, points_per_pillar=128, config="",
                 match_distance=0.1, unmatched_distance=0.5, keypoints=500):
        c = core()
        self.c = c
        self.seqs = [c.Sequence(root, s) for s in sequences]
        self.names = list(sequences)
        for s, name in zip(self.seqs, self.names):
            if not s.has_ground_truth():
                raise SystemExit(f"sequence {name} under {root} has no ground truth (poses/{name}.txt)")
        self.min_delta, self.max_delta = min_delta, max_delta
        self.points_per_pillar, self.config = points_per_pillar, config
        self.match_distance, self.unmatched_distance = match_distance, unmatched_distance
        self.keypoints = keypoints

    def features(self, seq, i, R, dropout, jitter, seed):
        return self.c.describe(self.seqs[seq].cloud(i), R, dropout, jitter, seed, self.points_per_pillar, self.config)

    def pair(self, seq, i, delta, rng=None, aug=None):
        """Features and ground truth of frames i and i + delta of sequence `seq` (index into sequences)."""
        s = self.seqs[seq]
        j = i + delta
        if aug is not None:
            yaw = rng.uniform(-aug.max_yaw_deg, aug.max_yaw_deg)

            def one():
                return rotation(math.radians(yaw + rng.uniform(-aug.max_relative_yaw_deg, aug.max_relative_yaw_deg)),
                                math.radians(rng.uniform(-aug.max_tilt_deg, aug.max_tilt_deg)),
                                math.radians(rng.uniform(-aug.max_tilt_deg, aug.max_tilt_deg)))

            Ra, Rb = one(), one()
            drop, jit = rng.uniform(0, aug.dropout), rng.uniform(0, aug.jitter)
            seeds = rng.randrange(1 << 30), rng.randrange(1 << 30)
        else:
            Ra = Rb = np.eye(3)
            drop = jit = 0.0
            seeds = 0, 0
        fa = self.features(seq, i, Ra, drop, jit, seeds[0])
        fb = self.features(seq, j, Rb, drop, jit, seeds[1])
        T = np.linalg.inv(s.gt_lidar(i)) @ s.gt_lidar(j)  # maps j's points into i's frame
        A, Bm = np.eye(4), np.eye(4)
        A[:3, :3], Bm[:3, :3] = Ra, Rb
        T_ab = A @ T @ Bm.T  # in the rotated frames
        gt = self.c.label(fa["keypoints"], fb["keypoints"], T_ab, self.match_distance, self.unmatched_distance)
        return {"kp_a": fa["keypoints"], "pillars_a": fa["pillars"], "kp_b": fb["keypoints"],
                "pillars_b": fb["pillars"], "T_a_b": T_ab, "gt": gt, "name": f"{self.names[seq]}:{i}-{j}"}

    def random_pair(self, rng, aug):
        """A pair with exactly `keypoints` key-points a side (so pairs stack into a batch)."""
        for _ in range(100):
            seq = rng.randrange(len(self.seqs))
            delta = rng.randint(self.min_delta, self.max_delta)
            if len(self.seqs[seq]) <= delta:
                continue
            i = rng.randrange(len(self.seqs[seq]) - delta)
            p = self.pair(seq, i, delta, rng, aug)
            if len(p["kp_a"]) == self.keypoints and len(p["kp_b"]) == self.keypoints:
                return p
        raise RuntimeError("no pair with the full key-point count found in 100 draws")


def stack(pairs):
    """Batch tensors from pairs of equal key-point counts."""
    t = lambda k: torch.from_numpy(np.stack([p[k] for p in pairs])).float()
    return t("kp_a"), t("pillars_a"), t("kp_b"), t("pillars_b")


def gt_tensors(p):
    g = p["gt"]
    return (torch.from_numpy(np.asarray(g["matches"], dtype=np.int64).reshape(-1, 2)),
            torch.tensor(g["unmatched_a"], dtype=torch.int64), torch.tensor(g["unmatched_b"], dtype=torch.int64))

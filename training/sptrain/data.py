"""Training pairs from sequences with ground truth: frame pairs drawn by frame delta (the paper's 1-10) or
by the distance between the two scans (uniform in metres, so that far pairs are as common as near ones
whatever the speed), the C++ features under a random augmentation (training/augment.hpp), ground truth
from the C++ labeller (matcher/analysis/ground_truth.hpp)."""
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


@dataclass
class PairingConfig:
    """How a random pair is drawn. "delta": frames i and i + delta, delta uniform in [min_delta, max_delta]
    (the paper's recipe: on slow routes almost no pair is more than ~6 m apart). "displacement": a distance
    d uniform in [min_displacement_m, max_displacement_m], the partner the first frame (forwards or
    backwards) at least d away from frame i, kept when the two headings differ by at most max_turn_deg."""
    mode: str = "delta"
    min_delta: int = 1
    max_delta: int = 10
    min_displacement_m: float = 0.0
    max_displacement_m: float = 15.0   # KITTI 01 at delta 5 is ~12 m between scans
    max_turn_deg: float = 30.0         # a crossing's turn between the two scans

    def __post_init__(self):
        if self.mode not in ("delta", "displacement"):
            raise ValueError(f"pairing mode '{self.mode}': expected delta or displacement")
        if not (1 <= self.min_delta <= self.max_delta):
            raise ValueError(f"pairing deltas {self.min_delta}-{self.max_delta}: need 1 <= min <= max")
        if not (0 <= self.min_displacement_m <= self.max_displacement_m):
            raise ValueError(f"pairing displacements {self.min_displacement_m}-{self.max_displacement_m} m: "
                             "need 0 <= min <= max")


def heading_change_deg(T_i, T_j):
    """Yaw between two LiDAR poses (rotation about the vertical), degrees in [0, 180]."""
    R = T_i[:3, :3].T @ T_j[:3, :3]
    return abs(math.degrees(math.atan2(R[1, 0], R[0, 0])))


def displacement_partner(positions, i, distance, direction):
    """The first frame j beyond i in `direction` (+1 / -1) whose position is at least `distance` from
    frame i's, or None when the sequence ends first."""
    d = np.linalg.norm(positions - positions[i], axis=1)
    order = range(i + direction, len(positions) if direction > 0 else -1, direction)
    for j in order:
        if d[j] >= distance:
            return j
    return None


class PairSource:
    """Random pairs of frames of the given sequences (PairingConfig); `pair` returns a dict with the
    features of both frames and their ground truth."""

    def __init__(self, root, sequences, min_delta=1, max_delta=10, points_per_pillar=128, config="",
                 match_distance=0.1, unmatched_distance=0.5, keypoints=500, pairing=None):
        c = core()
        self.c = c
        self.seqs = [c.Sequence(root, s) for s in sequences]
        self.names = list(sequences)
        for s, name in zip(self.seqs, self.names):
            if not s.has_ground_truth():
                raise SystemExit(f"sequence {name} under {root} has no ground truth (poses/{name}.txt)")
        self.pairing = pairing or PairingConfig(min_delta=min_delta, max_delta=max_delta)
        self._poses = {}  # sequence index -> LiDAR poses (n, 4, 4), read once for displacement pairing
        self.points_per_pillar, self.config = points_per_pillar, config
        self.match_distance, self.unmatched_distance = match_distance, unmatched_distance
        self.keypoints = keypoints

    def features(self, seq, i, R, dropout, jitter, seed):
        # The scan as sp_odom and sp_match hand it to the matcher: KITTI's elevation artefact undone.
        cloud = self.c.correct_elevation(self.seqs[seq].cloud(i), self.c.KITTI_ELEVATION_CORRECTION_DEG)
        return self.c.describe(cloud, R, dropout, jitter, seed, self.points_per_pillar, self.config)

    def pair(self, seq, i, delta, rng=None, aug=None):
        """Features and ground truth of frames i and i + delta (delta may be negative) of sequence `seq`
        (index into sequences)."""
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
                "pillars_b": fb["pillars"], "T_a_b": T_ab, "gt": gt, "name": f"{self.names[seq]}:{i}-{j}",
                "displacement_m": float(np.linalg.norm(T[:3, 3]))}

    def poses(self, seq):
        if seq not in self._poses:
            s = self.seqs[seq]
            self._poses[seq] = np.stack([s.gt_lidar(k) for k in range(len(s))])
        return self._poses[seq]

    def draw(self, rng, seq=None, distance=None):
        """(sequence, i, j) of a random pair by the pairing mode, or None when this draw found none (a
        sequence too short for the delta, no frame that far, a turn too sharp). `seq` and `distance` fix
        the sequence and, in displacement mode, the distance (validation bins)."""
        seq = rng.randrange(len(self.seqs)) if seq is None else seq
        n = len(self.seqs[seq])
        pc = self.pairing
        if pc.mode == "delta":
            delta = rng.randint(pc.min_delta, pc.max_delta)
            if n <= delta:
                return None
            i = rng.randrange(n - delta)
            return seq, i, i + delta
        T = self.poses(seq)
        i = rng.randrange(n)
        d = rng.uniform(pc.min_displacement_m, pc.max_displacement_m) if distance is None else distance
        j = displacement_partner(T[:, :3, 3], i, d, rng.choice((1, -1)))
        if j is None or j == i or heading_change_deg(T[i], T[j]) > pc.max_turn_deg:
            return None
        return seq, i, j

    def random_pair(self, rng, aug):
        """A pair with exactly `keypoints` key-points a side (so pairs stack into a batch)."""
        for _ in range(100):
            drawn = self.draw(rng)
            if drawn is None:
                continue
            seq, i, j = drawn
            p = self.pair(seq, i, j - i, rng, aug)
            if len(p["kp_a"]) == self.keypoints and len(p["kp_b"]) == self.keypoints:
                return p
        raise RuntimeError(f"no pair with the full key-point count found in 100 draws ({self.pairing})")


def stack(pairs):
    """Batch tensors from pairs of equal key-point counts."""
    t = lambda k: torch.from_numpy(np.stack([p[k] for p in pairs])).float()
    return t("kp_a"), t("pillars_a"), t("kp_b"), t("pillars_b")


def gt_tensors(p):
    g = p["gt"]
    return (torch.from_numpy(np.asarray(g["matches"], dtype=np.int64).reshape(-1, 2)),
            torch.tensor(g["unmatched_a"], dtype=torch.int64), torch.tensor(g["unmatched_b"], dtype=torch.int64))


class PairStream(torch.utils.data.IterableDataset):
    """An endless stream of random training pairs drawn by `workers` background processes (a GPU step is
    far faster than the C++ features of 2 x batch scans on one core). Every worker opens its own
    PairSource (pybind objects do not cross processes) and its own random stream, seeded by (seed, worker):
    the stream is reproducible for a given worker count, not across counts."""

    def __init__(self, source_args, seed, aug):
        super().__init__()
        self.source_args, self.seed, self.aug = source_args, seed, aug

    def __iter__(self):
        info = torch.utils.data.get_worker_info()
        worker = info.id if info else 0
        src = PairSource(**self.source_args)
        rng = random.Random(f"{self.seed}:{worker}")
        while True:
            yield src.random_pair(rng, self.aug)


def pair_loader(source_args, seed, aug, workers, prefetch=4):
    """Batches of one pair (lists, the trainer stacks them) from `workers` processes."""
    stream = PairStream(source_args, seed, aug)
    return iter(torch.utils.data.DataLoader(stream, batch_size=None, num_workers=workers,
                                            prefetch_factor=prefetch, persistent_workers=True))

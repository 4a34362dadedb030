#!/usr/bin/python3
"""Registration from identity over many pairs of sequences with (pseudo) ground truth, through the C++
matcher (`_spcore.Matcher`, the same as sp_match): right (< 2 m, < 5 deg), wrong, refused, the overlap of
each, and the mean errors over the right ones; the rotation error also split into its yaw (about the
sensor's z) and its tilt (the angle between the two z axes: roll and pitch, which the ground step sets).

  /usr/bin/python3 scripts/pair_sweep.py [SPEC ...] [--config C] [--weights W] [--out rows.jsonl] [--seed 11]
                                        [--delta D] [--elevation-correction DEG]

SPEC is ROOT,SEQ[,POSES][,N]: N pairs drawn uniformly over 0-16 m of displacement (--max-displacement), or every pair when N is
absent; POSES a KITTI pose file (camera frame; the sequence's own poses/SEQ.txt when absent). Without a SPEC:
every pair of ../shared/kitti_raw 81 against build/ref/pgt/poses/81.txt (`sp_pseudo_gt ../shared/kitti_raw
--seq 81 --chain gicp --refine --output build/ref/pgt`, the reference of the documented numbers), and 96 draws each of
the unseen world build/data/unseen 20 and the held-out build/heldout 22 (models/README.md makes them).
With --delta D the pairs are every other pair D frames apart instead. The scans are matched with KITTI's
elevation artefact undone first (--elevation-correction, 0.205 deg as sp_odom and sp_match read them). The
step length (the right pairs' translation lengths against the truth's, summed) shows a scale bias that the
mean errors hide.
Rows are appended to --out as they are produced (JSON lines).
"""
import argparse
import json
import os
import random
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "training"))
from sptrain import core  # noqa: E402
from sptrain.data import displacement_partner  # noqa: E402
from sptrain.metrics import rotation_error_deg, yaw_and_tilt_error_deg  # noqa: E402

DEFAULT_SPECS = [
    os.path.join(REPO, "..", "shared", "kitti_raw") + ",81," + os.path.join(REPO, "build", "ref", "pgt", "poses", "81.txt"),
    os.path.join(REPO, "build", "data", "unseen") + ",20,,96",
    os.path.join(REPO, "build", "heldout") + ",22,,96",
]


def parse_spec(spec):
    parts = spec.split(",")
    if len(parts) < 2 or len(parts) > 4:
        raise SystemExit(f"pair_sweep: '{spec}': expected ROOT,SEQ[,POSES][,N]")
    root, seq = parts[0], parts[1]
    poses = parts[2] if len(parts) > 2 and parts[2] else None
    n = None
    if len(parts) > 3 and parts[3]:
        try:
            n = int(parts[3])
        except ValueError:
            raise SystemExit(f"pair_sweep: '{spec}': N '{parts[3]}' is not an integer")
    return root, seq, poses, n


def lidar_poses(c, root, seq, poses):
    try:
        s = c.Sequence(root, seq)
    except c.Error as e:
        raise SystemExit(f"pair_sweep: {e}")
    if poses is None:
        if not s.has_ground_truth():
            raise SystemExit(f"pair_sweep: {root} {seq}: no poses/{seq}.txt; give POSES")
        return s, np.array([s.gt_lidar(i) for i in range(len(s))])
    if not os.path.exists(poses):
        raise SystemExit(f"pair_sweep: {poses}: no such pose file")
    Tr = c.read_calib_tr(os.path.join(root, "sequences", seq, "calib.txt"))
    P = np.array([np.linalg.inv(Tr) @ p @ Tr for p in c.read_poses(poses)])
    if len(P) < len(s):
        raise SystemExit(f"pair_sweep: {poses}: {len(P)} poses for {len(s)} scans")
    return s, P


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("specs", nargs="*")
    ap.add_argument("--config", default="", help="matcher YAML (configs/matcher.yaml's keys)")
    ap.add_argument("--weights", default=os.path.join(REPO, "models", "stickypillars.safetensors"))
    ap.add_argument("--out", default="", help="append one JSON line a pair here")
    ap.add_argument("--seed", type=int, default=11, help="of the drawn pairs")
    ap.add_argument("--max-displacement", type=float, default=16.0, help="m; drawn pairs are 0 to this apart")
    ap.add_argument("--delta", type=int, default=0,
                    help="instead of N draws: every other pair D frames apart (i, i + D for i = 0, 2D, 4D, ...)")
    ap.add_argument("--elevation-correction", type=float, default=None,
                    help="deg, every point raised by it before matching (default: KITTI's, as sp_odom; 0: as stored)")
    args = ap.parse_args()
    if args.delta < 0:
        raise SystemExit(f"pair_sweep: --delta {args.delta}: a frame delta is 1 or more (0: drawn pairs)")
    c = core()
    matcher = c.Matcher(args.weights, args.config)
    correction = c.KITTI_ELEVATION_CORRECTION_DEG if args.elevation_correction is None else args.elevation_correction
    rng = random.Random(args.seed)
    out = open(args.out, "a") if args.out else None
    summary = []
    for spec in args.specs or DEFAULT_SPECS:
        root, seq, poses, n = parse_spec(spec)
        s, P = lidar_poses(c, root, seq, poses)
        if args.delta > 0:
            pairs = [(i, i + args.delta) for i in range(0, len(s) - args.delta, 2 * args.delta)]
        elif n is None:
            pairs = [(i, j) for i in range(len(s)) for j in range(i + 1, len(s))]
        else:
            pairs = []
            for _ in range(n):
                d = rng.uniform(0, args.max_displacement)
                i = rng.randrange(len(s))
                j = displacement_partner(P[:, :3, 3], i, d, rng.choice((1, -1)))
                if j is not None:
                    pairs.append((i, j))
        rows = []
        for i, j in pairs:
            T = np.linalg.inv(P[i]) @ P[j]
            r = matcher.match(c.correct_elevation(s.cloud(i), correction), c.correct_elevation(s.cloud(j), correction))
            te = float(np.linalg.norm(r["T_a_b"][:3, 3] - T[:3, 3]))
            re = float(rotation_error_deg(r["T_a_b"], T))
            yaw, tilt = yaw_and_tilt_error_deg(r["T_a_b"], T)
            ok = r["status"] == "ok"
            length = float(np.linalg.norm(T[:3, 3]))
            row = dict(sequence=seq, source=i, target=j, displacement_m=length,
                       status=r["status"], right=bool(ok and te < 2 and re < 5), rot_err_deg=re, trans_err_m=te,
                       length_err_m=float(np.linalg.norm(r["T_a_b"][:3, 3])) - length,
                       yaw_err_deg=yaw, tilt_err_deg=tilt,
                       overlap=r["overlap"], inliers=r["inliers"], ground_applied=r["ground_applied"])
            rows.append(row)
            if out:
                out.write(json.dumps(row) + "\n")
                out.flush()
        right = [r for r in rows if r["right"]]
        wrong = [r for r in rows if r["status"] == "ok" and not r["right"]]
        refused = [r for r in rows if r["status"] != "ok"]
        line = (f"{seq}: {len(rows)} pairs, right {len(right)}, wrong {len(wrong)}, refused {len(refused)}")
        if right:
            line += (f"; right: {np.mean([r['rot_err_deg'] for r in right]):.3f} deg / "
                     f"{np.mean([r['trans_err_m'] for r in right]):.3f} m (yaw "
                     f"{np.mean([r['yaw_err_deg'] for r in right]):.3f}, tilt "
                     f"{np.mean([r['tilt_err_deg'] for r in right]):.3f} deg), overlap >= "
                     f"{min(r['overlap'] for r in right):.2f}; step length "
                     f"{100 * sum(r['length_err_m'] for r in right) / max(1e-9, sum(r['displacement_m'] for r in right)):+.3f} %")
        if wrong:
            line += "; wrong overlaps " + ", ".join(f"{r['overlap']:.2f}" for r in wrong)
        if refused:
            line += f"; refused at {min(r['displacement_m'] for r in refused):.1f}-{max(r['displacement_m'] for r in refused):.1f} m"
        print(line, flush=True)
        summary.append(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())

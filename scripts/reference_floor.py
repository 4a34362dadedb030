#!/usr/bin/env python3
"""The evaluation's floor: what a reference's own errors add to a result's t_rel / r_rel.

KITTI's reference (poses/NN.txt) is the GPS/IMU's trajectory moved into the camera frame through the
calibration: an error of the LiDAR-to-reference calibration, or the GPS/IMU's own noise, is in every
table's denominator. This perturbs a simulated sequence's exact reference the way each error source would
and evaluates the same results (poses + frames files) against each perturbed reference with sp_eval:
  calibration: a rotation of theta about one axis between the frame the reference is given in and the
               LiDAR's (T' = D T D^-1), theta in --calib-deg;
  noise:       white position noise (sigma --pos-sigma m a frame) and rotation noise (--rot-sigma-deg a
               frame), seeded, the order of an RTK GPS/IMU's (OXTS RT3003 datasheet: 0.02 m, 0.03 / 0.1 deg).
usage: /usr/bin/python3 scripts/reference_floor.py --gt ROOT/poses/SEQ.txt --result NAME=POSES:FRAMES ...
       [--calib-deg 0.05,0.1,0.2] [--pos-sigma 0.02] [--rot-sigma-deg 0.05] [--build build] [--out DIR]
Prints one row a result and reference: t_rel % / r_rel deg/100 m; writes OUT/floor.tsv as it goes.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from kitti_poses import read_pose_rows


def read_poses(path):
    poses = []
    for row in read_pose_rows(path, "reference_floor.py"):
        T = np.eye(4)
        T[:3, :4] = np.array(row).reshape(3, 4)
        poses.append(T)
    if not poses:
        sys.exit(f"reference_floor.py: {path}: no poses")
    return poses


def write_poses(path, poses):
    with open(path, "w") as f:
        for T in poses:
            f.write(" ".join(f"{x:.9e}" for x in T[:3, :4].reshape(-1)) + "\n")


def rotation(axis, deg):
    a = np.asarray(axis, float)
    a /= np.linalg.norm(a)
    t = math.radians(deg)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def calibrated(poses, axis, deg):
    D = np.eye(4)
    D[:3, :3] = rotation(axis, deg)
    Di = np.linalg.inv(D)
    return [D @ T @ Di for T in poses]


def noisy(poses, pos_sigma, rot_sigma_deg, seed):
    rng = np.random.default_rng(seed)
    out = []
    for T in poses:
        N = np.eye(4)
        w = rng.normal(0.0, rot_sigma_deg, 3)
        if np.linalg.norm(w) > 0:
            N[:3, :3] = rotation(w, float(np.linalg.norm(w)))
        N[:3, 3] = rng.normal(0.0, pos_sigma, 3)
        out.append(T @ N)
    return out


def evaluate(build, gt, poses, frames):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as j:
        path = j.name
    try:
        cmd = [os.path.join(build, "apps", "sp_eval"), "--gt", gt, "--result", poses, "--json", path]
        if frames:
            cmd += ["--frames", frames]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        e = json.load(open(path))
        return e["t_rel"], e["r_rel"]
    except subprocess.CalledProcessError as err:
        sys.exit(f"sp_eval failed on {poses}: {err.stderr.decode().strip()}")
    finally:
        os.unlink(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gt", required=True)
    ap.add_argument("--result", action="append", required=True, help="NAME=POSES[:FRAMES]")
    ap.add_argument("--calib-deg", default="0.05,0.1,0.2")
    ap.add_argument("--pos-sigma", type=float, default=0.02)
    ap.add_argument("--rot-sigma-deg", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--build", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build"))
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    results = []
    for spec in a.result:
        if "=" not in spec:
            sys.exit(f"--result '{spec}': expected NAME=POSES[:FRAMES]")
        name, rest = spec.split("=", 1)
        poses, _, frames = rest.partition(":")
        for p in (poses, frames):
            if p and not os.path.exists(p):
                sys.exit(f"--result {name}: {p} does not exist")
        results.append((name, poses, frames))
    try:
        calib = [float(x) for x in a.calib_deg.split(",") if x]
    except ValueError:
        sys.exit(f"--calib-deg '{a.calib_deg}': expected numbers separated by commas")
    out = a.out or tempfile.mkdtemp(prefix="reference_floor.")
    os.makedirs(out, exist_ok=True)
    truth = read_poses(a.gt)
    references = [("exact", truth)]
    for deg in calib:
        for axis_name, axis in (("yaw", (0, 1, 0)), ("pitch", (1, 0, 0)), ("roll", (0, 0, 1))):
            # the camera frame: y down (yaw about y), x right (pitch about x), z forward (roll about z)
            references.append((f"calib {axis_name} {deg:g} deg", calibrated(truth, axis, deg)))
    references.append((f"noise {a.pos_sigma:g} m, {a.rot_sigma_deg:g} deg a frame",
                       noisy(truth, a.pos_sigma, a.rot_sigma_deg, a.seed)))
    tsv = open(os.path.join(out, "floor.tsv"), "w")
    tsv.write("reference\tresult\tt_rel\tr_rel\n")
    print(f"{'reference':36s} " + " ".join(f"{n:>22s}" for n, _, _ in results))
    for k, (label, ref) in enumerate(references):
        gt_path = os.path.join(out, f"reference_{k}.txt")
        write_poses(gt_path, ref)
        cells = []
        for name, poses, frames in results:
            t, r = evaluate(a.build, gt_path, poses, frames)
            tsv.write(f"{label}\t{name}\t{t:.4f}\t{r:.5f}\n")
            tsv.flush()
            cells.append(f"{t:9.4f} % / {r:8.5f}")
        print(f"{label:36s} " + " ".join(f"{c:>22s}" for c in cells))
    print(f"per row: {os.path.join(out, 'floor.tsv')}")


if __name__ == "__main__":
    main()

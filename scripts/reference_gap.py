#!/usr/bin/python3
"""The gap between two references of one real drive: KITTI's official poses of sequence 00 (the GPS/IMU's
trajectory moved into the camera frame through the calibration) and SemanticKITTI's (a LiDAR-only SLAM
trajectory with loop closures, consistent with the scans to about 2 cm a step). A perfect LiDAR odometry
is consistent with the scans, so what SemanticKITTI's poses score against the official ones is a floor
under every LiDAR odometry's t_rel on real KITTI; its parts are what the simulator's `kitti` reference
reproduces (simulator/realism.cpp, docs/realism.md "The reference").

  /usr/bin/python3 scripts/reference_gap.py [--official P] [--lidar P] [--window 100] [--build build] [--out DIR]

Measures, and prints as Markdown (and OUT/reference_gap.json):
  floor:        sp_eval's t_rel / r_rel of the LiDAR poses against the official ones, as given, without
                the constant frame rotation, without the scale, and without both;
  frame, scale: the rotation D (T' = D^-1 T D) and the length ratio that best map the official relative
                motions 50 frames apart onto the LiDAR ones (Kabsch on their translations);
  noise:        per component of the step difference (A^-1 B for the relative motions A, B of one step), its
                std, its lag-1 correlation rho and the std of the absolute-pose noise that a stationary
                first-order autoregression with that rho needs: sigma_step / sqrt(2 (1 - rho)).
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

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(REPO, "..", "shared", "kitti")
COMPONENTS = ["x (right)", "y (down)", "z (forward)", "pitch (about x)", "heading (about y)", "roll (about z)"]


def load(path):
    rows = np.array(read_pose_rows(path, "reference_gap.py")).reshape(-1, 3, 4)
    T = np.tile(np.eye(4), (len(rows), 1, 1))
    T[:, :3, :] = rows
    return T


def log_rotation_deg(R):
    """Small-angle rotation vector (deg) of a rotation matrix."""
    return np.degrees(np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0)


def frame_and_scale(official, lidar, lag=50, min_length=3.0):
    """Rotation D and scale s with lidar's relative translations ~ s D official's (Kabsch over lags)."""
    ta, tb = [], []
    for i in range(0, len(official) - lag, 5):
        a = np.linalg.inv(official[i]) @ official[i + lag]
        b = np.linalg.inv(lidar[i]) @ lidar[i + lag]
        if np.linalg.norm(a[:3, 3]) < min_length:
            continue
        ta.append(a[:3, 3])
        tb.append(b[:3, 3])
    ta, tb = np.array(ta), np.array(tb)
    U, _, Vt = np.linalg.svd(ta.T @ tb)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    scale = np.linalg.norm(tb, axis=1).sum() / np.linalg.norm(ta, axis=1).sum()
    return R, scale, len(ta)


def step_noise(official, lidar, window=100):
    """Per component of the step difference d (A^-1 B for one step's motions A and B): its std, its lag-1
    correlation, and the wander of the accumulated difference over `window` frames (the std of its sum
    less that sum's moving average over the window). A first-order autoregression of the absolute pose
    error x_i = rho x_(i-1) + ... with std s has steps of std s sqrt(2 (1 - rho)); taking s = the wander
    gives the one with both moments: rho = 1 - (step std / wander)^2 / 2."""
    diffs = []
    for i in range(len(official) - 1):
        a = np.linalg.inv(official[i]) @ official[i + 1]
        b = np.linalg.inv(lidar[i]) @ lidar[i + 1]
        d = np.linalg.inv(a) @ b
        diffs.append(np.r_[d[:3, 3], log_rotation_deg(d[:3, :3])])
    diffs = np.array(diffs)
    out = []
    box = np.ones(window) / window
    for j, name in enumerate(COMPONENTS):
        e = diffs[:, j] - diffs[:, j].mean()
        sigma = float(e.std())
        acc = np.cumsum(e)
        rest = (acc - np.convolve(acc, box, mode="same"))[window:-window]
        wander = float(rest.std())
        out.append({"component": name, "step_std": sigma, "step_correlation": float(np.corrcoef(e[:-1], e[1:])[0, 1]),
                    "wander": wander, "rho": 1.0 - 0.5 * (sigma / wander) ** 2 if wander > 0 else 0.0})
    return out


def evaluate_files(build, gt, result, js):
    """sp_eval of a result file against gt: (t_rel, r_rel, and per length (t_rel, r_rel) at 100 and 800 m)."""
    cmd = [os.path.join(build, "apps", "sp_eval"), "--gt", gt, "--result", result, "--json", js]
    if subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode != 0:
        sys.exit("reference_gap.py: sp_eval failed: " + " ".join(cmd))
    with open(js) as f:
        j = json.load(f)
    by_length = {p["length"]: (p["t_rel"], p["r_rel"]) for p in j.get("per_length", [])}
    return j["t_rel"], j["r_rel"], by_length.get(100.0), by_length.get(800.0)


def evaluate(build, gt, poses, tmp):
    path = os.path.join(tmp, "result.txt")
    np.savetxt(path, poses[:, :3, :].reshape(len(poses), 12), fmt="%.9e")
    return evaluate_files(build, gt, path, os.path.join(tmp, "eval.json"))


def model_check(a, seeds):
    """The simulator's `kitti` reference along the official trajectory, one draw a seed: the exact
    trajectory against it, as the real LiDAR poses against the official ones."""
    rows = []
    for seed in seeds:
        root = os.path.join(a.out, f"model_{seed}")
        cmd = [os.path.join(a.build, "apps", "sp_simulate"), "--output", root, "--seq", "00", "--profile", "urban",
               "--realism", "kitti", "--seed", str(seed), "--poses", a.official, "--no-scans", "--quiet"]
        if subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode != 0:
            sys.exit("reference_gap.py: sp_simulate failed: " + " ".join(cmd))
        rows.append((seed, evaluate_files(a.build, os.path.join(root, "poses", "00.txt"),
                                          os.path.join(root, "truth", "00.txt"), os.path.join(root, "eval.json"))))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--official", default=os.path.join(SHARED, "poses", "00.txt"))
    ap.add_argument("--lidar", default=os.path.join(SHARED, "semantic_kitti_poses", "00.txt"))
    ap.add_argument("--window", type=int, default=100, help="frames over which the accumulated difference wanders")
    ap.add_argument("--model-seeds", default="1000,1001,1002,1003,1004",
                    help="draws of the simulator's kitti reference to set beside the real gap ('': none)")
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--out", default=os.path.join(REPO, "build", "reference_gap"))
    a = ap.parse_args()
    official, lidar = load(a.official), load(a.lidar)
    if len(official) != len(lidar):
        sys.exit(f"reference_gap.py: {a.official} has {len(official)} poses, {a.lidar} {len(lidar)}")
    R, scale, pairs = frame_and_scale(official, lidar)
    D = np.eye(4)
    D[:3, :3] = R
    Dinv = np.linalg.inv(D)
    rotated = np.array([Dinv @ T @ D for T in lidar])
    unscaled = lidar.copy()
    unscaled[:, :3, 3] /= scale
    both = rotated.copy()
    both[:, :3, 3] /= scale
    os.makedirs(a.out, exist_ok=True)
    result = {"official": a.official, "lidar": a.lidar, "frame_rotation_deg": log_rotation_deg(R).tolist(),
              "frame_rotation_angle_deg": float(math.degrees(math.acos(min(1.0, (np.trace(R) - 1) / 2)))),
              "scale": float(scale), "pairs": pairs, "floor": {}, "noise": step_noise(official, lidar, a.window), "window": a.window}
    with tempfile.TemporaryDirectory() as tmp:
        for name, poses in [("as given", lidar), ("frame rotation removed", rotated), ("scale removed", unscaled),
                            ("both removed", both)]:
            result["floor"][name] = evaluate(a.build, a.official, poses, tmp)
    with open(os.path.join(a.out, "reference_gap.json"), "w") as f:
        json.dump(result, f, indent=1)
    rx, ry, rz = result["frame_rotation_deg"]
    print(f"frame rotation D: {result['frame_rotation_angle_deg']:.3f} deg (about camera x / y / z: "
          f"{rx:+.3f} / {ry:+.3f} / {rz:+.3f} deg), scale {scale:.5f} ({pairs} motions 50 frames apart)\n")
    def cells(t, r, at100, at800):
        per = lambda v: f"{v[0]:.3f} / {v[1]:.3f}" if v else "-"
        return f"{t:.3f} | {r:.3f} | {per(at100)} | {per(at800)} |"
    print("| poses against a reference | t_rel % | r_rel deg/100 m | 100 m: t / r | 800 m: t / r |\n|---|---|---|---|---|")
    for name, v in result["floor"].items():
        print(f"| LiDAR (SemanticKITTI) against official, {name} | " + cells(*v))
    seeds = [int(x) for x in a.model_seeds.split(",") if x.strip()]
    result["model"] = {str(seed): v for seed, v in model_check(a, seeds)} if seeds else {}
    for seed, v in result["model"].items():
        print(f"| exact against the simulator's kitti reference, seed {seed} | " + cells(*v))
    with open(os.path.join(a.out, "reference_gap.json"), "w") as f:
        json.dump(result, f, indent=1)
    print(f"\n| step difference | std | lag-1 correlation | wander over {a.window} frames | rho |\n|---|---|---|---|---|")
    for n in result["noise"]:
        unit, k = ("cm", 100.0) if n["component"][0] in "xyz" else ("deg", 1.0)
        print(f"| {n['component']} | {k * n['step_std']:.3f} {unit} | {n['step_correlation']:.2f} | "
              f"{k * n['wander']:.3f} {unit} | {n['rho']:.3f} |")


if __name__ == "__main__":
    main()

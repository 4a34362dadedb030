#!/usr/bin/env python3
"""Many simulated worlds for training, held out by world: every world its own seed and profile, half of
them driven along a slice of a real KITTI trajectory (`sp_simulate --poses`), the rest along procedural
routes. Training worlds and validation worlds never share a seed, and the real trajectories they follow
are disjoint (training 00-06, validation 07-10, as the paper splits KITTI).

    /usr/bin/python3 training/make_worlds.py --root build/worlds --worlds 24 --val-worlds 6 --frames 200
    /usr/bin/python3 training/train.py --root build/worlds --train 100-123 --val 500-505 --pairing displacement

Writes ROOT/sequences/NNN and ROOT/poses/NNN.txt through sp_simulate (training ids from 100, validation
ids from 500), and ROOT/worlds.json (id, split, profile, seed, route) as each world is finished; a rerun
skips finished worlds, so an interrupted run resumes. The disk budget (--max-gb) is checked before each
world: a world that would exceed it is not started, and the run says so. Real pose files are read by the
C++ reader (_spcore), which checks every line and rotation.

Every world is simulated at a realism level (--realism, default `kitti`: docs/realism.md) and, with
--vary-realism (the default), its own sensor unit and scene: the per-laser offsets come from a unit seed of
its own, and the sizes of the errors and of the scene's clutter are drawn per world around the level's
measured values (REALISM_SPREAD), so that the weights learn no one sensor and no one street. The drawn
values are written to ROOT/sim_NNN.yaml (the world's --config) and recorded in worlds.json.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sptrain import core  # noqa: E402

PROFILES = ("urban", "residential", "highway", "country")
TRAIN_TRAJECTORIES = ("00", "01", "02", "03", "04", "05", "06")
VAL_TRAJECTORIES = ("07", "08", "09", "10")
BYTES_PER_FRAME = 1.9e6  # a simulated HDL-64E scan: ~115k points of 16 bytes, plus a little
# Per-world spread of the realism level: each key is multiplied by a factor drawn uniformly in [lo, hi].
# The sensor's factors span what separates units and datasheets (the HDL-64E's range noise is "< 2 cm",
# the per-laser offsets of two real drives 0.63-0.72 cm, the mixed share of real depth edges 8-12 %); the
# scene's span the density of vegetation and traffic between streets of one kind.
REALISM_SPREAD = {
    "sensor": {"range_noise_sigma": (0.5, 1.5), "dropout_probability": (0.5, 2.0),
               "laser_height_error": (0.5, 1.5), "mixed_pixel_probability": (0.5, 1.5)},
    "world": {"trees_per_100m": (0.5, 1.5), "bushes_per_100m": (0.5, 1.5), "forest_density": (0.5, 1.5),
              "parked_cars_per_100m": (0.5, 1.5), "oncoming_per_km": (0.5, 1.5),
              "same_direction_per_km": (0.5, 1.5)},
}


def parse():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default="build/worlds")
    ap.add_argument("--worlds", type=int, default=24, help="training worlds")
    ap.add_argument("--val-worlds", type=int, default=6, help="validation worlds")
    ap.add_argument("--frames", type=int, default=200, help="frames a world (10 Hz)")
    ap.add_argument("--seed", type=int, default=1000, help="first training seed (validation: + 100000)")
    ap.add_argument("--kitti-poses", default=os.path.join(here, "..", "..", "shared", "kitti", "poses"),
                    help="directory of real KITTI poses/NN.txt; absent: procedural routes only")
    ap.add_argument("--max-gb", type=float, default=20.0, help="disk budget of ROOT")
    ap.add_argument("--build", default="build")
    ap.add_argument("--threads", type=int, default=0, help="sp_simulate threads (0: all cores)")
    ap.add_argument("--realism", default="kitti", choices=("clean", "basic", "kitti"), help="sp_simulate's level")
    ap.add_argument("--vary-realism", action=argparse.BooleanOptionalAction, default=True,
                    help="draw each world's sensor unit and error and clutter sizes around the level's")
    a = ap.parse_args()
    if a.worlds < 0 or a.val_worlds < 0 or a.frames < 2:
        sys.exit("make_worlds: --worlds and --val-worlds must be >= 0 and --frames >= 2")
    return a


def trajectory_slice(path, frames, rng, out):
    """`frames` consecutive poses of a KITTI pose file from a random start, re-based so that the first is
    the identity (KITTI's convention); returns the start frame."""
    poses = core().read_poses(path)
    if len(poses) < frames:
        sys.exit(f"{path}: {len(poses)} poses, fewer than --frames {frames}")
    start = rng.randrange(len(poses) - frames + 1)
    base = np.linalg.inv(poses[start])
    with open(out, "w") as f:
        for P in poses[start:start + frames]:
            f.write(" ".join(f"{v:.9e}" for v in (base @ P)[:3].reshape(-1)) + "\n")
    return start


def plan(a):
    """(id, split, profile, seed, trajectory or None) of every world, deterministic in the arguments."""
    have_real = os.path.isdir(a.kitti_poses)
    worlds = []
    for split, count, first_id, seed0, trajectories in (("train", a.worlds, 100, a.seed, TRAIN_TRAJECTORIES),
                                                        ("val", a.val_worlds, 500, a.seed + 100000, VAL_TRAJECTORIES)):
        for k in range(count):
            real = have_real and k % 2 == 1
            worlds.append({"id": str(first_id + k), "split": split, "profile": PROFILES[k % len(PROFILES)],
                           "seed": seed0 + k, "trajectory": trajectories[(k // 2) % len(trajectories)] if real else None})
    return worlds


def effective_config(exe, profile, realism):
    """The simulator's effective config of a profile at a realism level (sp_simulate --print-config)."""
    p = subprocess.run([exe, "--profile", profile, "--realism", realism, "--print-config"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"make_worlds: {exe} --print-config failed: {p.stderr.strip()}")
    return yaml.safe_load(p.stdout)


def varied_realism(exe, w, realism, cache):
    """The keys of one world's sensor unit and scene, drawn from its seed around the level's values."""
    if (w["profile"], realism) not in cache:
        cache[(w["profile"], realism)] = effective_config(exe, w["profile"], realism)
    base = cache[(w["profile"], realism)]
    rng = random.Random(w["seed"] * 7919 + 17)
    drawn = {"sensor": {"unit_seed": w["seed"]}, "world": {}}
    for section, keys in REALISM_SPREAD.items():
        for key, (lo, hi) in keys.items():
            drawn[section][key] = round(float(base[section][key]) * rng.uniform(lo, hi), 6)
    return drawn


def du_bytes(path):
    total = 0
    for d, _, files in os.walk(path):
        total += sum(os.path.getsize(os.path.join(d, f)) for f in files)
    return total


def main():
    a = parse()
    exe = os.path.join(a.build, "apps", "sp_simulate")
    if not os.path.exists(exe):
        sys.exit(f"make_worlds: {exe} is missing: build the project first (cmake --build {a.build} --target sp_simulate)")
    os.makedirs(a.root, exist_ok=True)
    manifest_path = os.path.join(a.root, "worlds.json")
    done = {}
    if os.path.exists(manifest_path):
        with open(manifest_path) as f:
            done = {w["id"]: w for w in json.load(f)["worlds"]}
    budget = a.max_gb * 1e9
    base_configs = {}
    for w in plan(a):
        if w["id"] in done:
            continue
        used = du_bytes(a.root)
        if used + a.frames * BYTES_PER_FRAME > budget:
            print(f"make_worlds: disk budget reached ({used / 1e9:.1f} of {a.max_gb:g} GB): world {w['id']} "
                  "and the rest not generated", file=sys.stderr)
            break
        cmd = [exe, "--output", a.root, "--seq", w["id"], "--profile", w["profile"], "--seed", str(w["seed"]),
               "--frames", str(a.frames), "--threads", str(a.threads), "--realism", a.realism, "--quiet"]
        w["realism"] = a.realism
        if a.vary_realism:
            w["varied"] = varied_realism(exe, w, a.realism, base_configs)
            config = os.path.join(a.root, f"sim_{w['id']}.yaml")
            with open(config, "w") as f:
                yaml.safe_dump(w["varied"], f, sort_keys=True)
            cmd += ["--config", config]
        if w["trajectory"]:
            rng = random.Random(w["seed"])
            sliced = os.path.join(a.root, f"route_{w['id']}.txt")
            w["start_frame"] = trajectory_slice(os.path.join(a.kitti_poses, w["trajectory"] + ".txt"), a.frames, rng, sliced)
            cmd += ["--poses", sliced]
        print(f"world {w['id']} ({w['split']}, {w['profile']}, seed {w['seed']}"
              + (f", KITTI {w['trajectory']} from frame {w['start_frame']}" if w["trajectory"] else ", procedural")
              + ")", flush=True)
        if subprocess.run(cmd).returncode != 0:
            shutil.rmtree(os.path.join(a.root, "sequences", w["id"]), ignore_errors=True)
            sys.exit(f"make_worlds: sp_simulate failed for world {w['id']}: {' '.join(cmd)}")
        done[w["id"]] = w
        with open(manifest_path + ".tmp", "w") as f:  # written as each world is finished
            json.dump({"frames": a.frames, "worlds": sorted(done.values(), key=lambda x: int(x["id"]))}, f, indent=1)
        os.replace(manifest_path + ".tmp", manifest_path)
    train_ids = sorted(int(i) for i, w in done.items() if w["split"] == "train")
    val_ids = sorted(int(i) for i, w in done.items() if w["split"] == "val")
    if train_ids and val_ids:
        print(f"train: /usr/bin/python3 training/train.py --root {a.root} --train {','.join(map(str, train_ids))} "
              f"--val {','.join(map(str, val_ids))} --pairing displacement")


if __name__ == "__main__":
    main()

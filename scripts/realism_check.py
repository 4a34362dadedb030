#!/usr/bin/env python3
"""The check of the simulator's `kitti` level against the published real results (issue [realism] item 2):
worlds along the real KITTI trajectories 00-10 (each with its KITTI character), simulated at several
realism levels with the same world and seed, and every system run on each. Each run is evaluated against
the written reference (poses/NN.txt, what KITTI's devkit compares with) and against the exact trajectory
(truth/NN.txt where the reference has errors), so that the scan side and the reference side of the gap
are apart:
  basic              the scans of the `basic` level, exact reference;
  kitti scans        the `kitti` level's scans against the exact trajectory (the scan-side effects);
  kitti              the same run against its reference (scan side and reference side).
  kitti-no-EFFECT    the `kitti` level with one scan-side effect set back to its `basic` value (the
                     ablation: what that effect costs each system, against the exact trajectory); EFFECT is
                     one of ABLATIONS' names.

  scripts/realism_check.py [--seqs 00,01,...,10] [--frames 600] [--deltas 1] [--levels basic,kitti]
                           [--systems stickypillars,loam,kiss] [--out build/realism_check] [--build build]
                           [--kiss /tmp/sp-peers/kiss_kitti] [--poses-dir ../shared/kitti/poses] [--seed 3800]
                           [--table-only] [--refresh-reference]
  systems: stickypillars, loam (sp_odom's front-ends), NAME-raw (the same without the 0.205 deg elevation
  correction, as A-LOAM itself runs), kiss (KISS-ICP)

Rows go to OUT/rows.jsonl as each run ends; a second call skips the runs that are there (resumable).
Prints a Markdown table of t_rel (%) per sequence and the mean over the sequences.
"""
import argparse
import os
import sys

import yaml

import odometry_runs

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The character of each KITTI sequence (simulator/dataset.cpp's kitti_like_sequences).
PROFILE = {"00": "urban", "01": "highway", "02": "country", "03": "country", "04": "residential",
           "05": "residential", "06": "residential", "07": "urban", "08": "residential", "09": "country",
           "10": "country"}


PROG = "realism_check.py"
# The scan-side effects of the `kitti` level (simulator/realism.cpp), each the sensor keys it sets.
ABLATIONS = {
    "laser-heights": ("laser_height_error",),
    "mixed-pixels": ("mixed_pixel_probability",),
    "ego-shadow": ("ego_half_width", "ego_hood_front", "ego_trunk_rear", "ego_occluders_deg"),
}


def level_flags(a, level, root):
    """sp_simulate's flags for a level: `kitti-no-EFFECT` is `kitti` with EFFECT's keys at their `basic`
    values (read from sp_simulate --print-config, so no value is written twice), in ROOT/ablation.yaml."""
    if not level.startswith("kitti-no-"):
        return ["--realism", level]
    effect = level[len("kitti-no-"):]
    if effect not in ABLATIONS:
        sys.exit(f"realism_check.py: --levels: '{level}': no effect '{effect}' (one of {', '.join(ABLATIONS)})")
    exe = os.path.join(a.build, "apps", "sp_simulate")
    basic = yaml.safe_load(odometry_runs.simulator_config(exe, ["--realism", "basic"], PROG))["sensor"]
    path = os.path.join(root, "ablation.yaml")
    with open(path, "w") as f:
        yaml.safe_dump({"sensor": {k: basic[k] for k in ABLATIONS[effect]}}, f)
    return ["--realism", "kitti", "--config", path]


def run(cmd, log):
    odometry_runs.run(cmd, log, PROG)


def simulate(a, level, seq, root, scans=True):
    """The world of SEQ at `level` under ROOT, once; scans=False writes its trajectory files anew (the
    reference of the present model) and keeps the scans."""
    velo = os.path.join(root, "sequences", seq, "velodyne")
    done = os.path.join(root, "sequences", seq, "done")
    if scans and os.path.exists(done):
        return
    os.makedirs(root, exist_ok=True)
    poses = os.path.join(a.poses_dir, seq + ".txt")
    if not os.path.exists(poses):
        sys.exit(f"realism_check.py: {poses}: no such pose file (--poses-dir)")
    run([os.path.join(a.build, "apps", "sp_simulate"), "--output", root, "--seq", seq, "--frames", str(a.frames),
         "--profile", PROFILE[seq], "--seed", str(a.seed + int(seq)), "--poses", poses,
         "--quiet"] + level_flags(a, level, root) + ([] if scans else ["--no-scans"]), os.path.join(root, f"simulate_{seq}.log"))
    if not os.listdir(velo):
        sys.exit(f"realism_check.py: {velo}: no scans written")
    open(done, "w").close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seqs", default=",".join(sorted(PROFILE)))
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--deltas", default="1")
    ap.add_argument("--levels", default="basic,kitti")
    odometry_runs.add_run_arguments(ap, "realism_check")
    ap.add_argument("--seed", type=int, default=3800, help="world seed of sequence NN: SEED + NN")
    ap.add_argument("--table-only", action="store_true", help="print the table of the rows there, run nothing")
    ap.add_argument("--refresh-reference", action="store_true",
                    help="write each finished world's reference anew with the present model (sp_simulate "
                         "--no-scans, the scans kept) and evaluate its runs against it again; runs nothing new")
    a = ap.parse_args()
    seqs = a.seqs.split(",")
    for s in seqs:
        if s not in PROFILE:
            sys.exit(f"realism_check.py: --seqs: '{s}' is not a KITTI sequence 00-10")
    systems = a.systems.split(",")
    if "kiss" in systems and not a.table_only and not os.access(a.kiss, os.X_OK):
        sys.exit(f"realism_check.py: {a.kiss}: no KISS-ICP binary (bash ../shared/peers/build.sh /tmp/sp-peers)")
    os.makedirs(a.out, exist_ok=True)
    rows_path = os.path.join(a.out, "rows.jsonl")
    rows = odometry_runs.load_rows(rows_path)
    if a.refresh_reference:
        refresh_reference(a, rows, rows_path)
        print_table(rows, seqs, systems, a.levels.split(","), [int(d) for d in a.deltas.split()])
        return
    have = {(r["seq"], r["level"], r["system"], r["delta"]) for r in rows}
    for seq in seqs if not a.table_only else []:
        for level in a.levels.split(","):
            root = os.path.join(a.out, level)
            for delta in [int(d) for d in a.deltas.split()]:
                for system in systems:
                    if (seq, level, system, delta) in have:
                        continue
                    simulate(a, level, seq, root)
                    out = odometry_runs.run_dir(root, seq, system, delta)
                    poses, frames = odometry_runs.odometry(a.build, a.kiss, system, root, seq, delta, out, PROG)
                    row = {"seq": seq, "level": level, "system": system, "delta": delta, "frames": a.frames}
                    row["t_rel"], row["r_rel"] = odometry_runs.evaluate(
                        a.build, os.path.join(root, "poses", seq + ".txt"), poses, frames, out + ".reference.json", PROG)
                    truth = os.path.join(root, "truth", seq + ".txt")
                    if os.path.exists(truth):
                        row["t_rel_truth"], row["r_rel_truth"] = odometry_runs.evaluate(
                            a.build, truth, poses, frames, out + ".truth.json", PROG)
                    rows.append(row)
                    odometry_runs.append_row(rows_path, row)
    print_table(rows, seqs, systems, a.levels.split(","), [int(d) for d in a.deltas.split()])
    if any(level.startswith("kitti-no-") for level in a.levels.split(",")):
        print_ablation(rows, seqs, systems, [int(d) for d in a.deltas.split()])


def print_ablation(rows, seqs, systems, deltas):
    """What each effect costs each system (mean over the sequences that have every run): t_rel against the
    exact trajectory of the `kitti` scans less that of the scans without the effect; the reference's share
    is the `kitti` run against its reference less the same run against the exact trajectory."""
    by = {(r["seq"], r["level"], r["system"], r["delta"]): r for r in rows}
    effects = [("kitti-no-" + e, e) for e in ABLATIONS]
    for delta in deltas:
        print(f"\nWhat each effect costs, t_rel % at delta {delta} (sequences {', '.join(seqs)}; kitti less the "
              "level without it)\n")
        print("| effect | " + " | ".join(systems) + " |")
        print("|---|" + "---|" * len(systems))

        def mean(system, fn):
            vals = [fn(seq) for seq in seqs]
            return None if any(v is None for v in vals) else sum(vals) / len(vals)

        def key(seq, level, system, k):
            r = by.get((seq, level, system, delta))
            return r.get(k) if r else None

        def diff(x, y):
            return None if x is None or y is None else x - y

        def fmt(v):
            return "-" if v is None else f"{v:+.3f}"
        lines = [("all scan-side effects (kitti scans less basic)",
                  lambda s, seq: diff(key(seq, "kitti", s, "t_rel_truth"), key(seq, "basic", s, "t_rel")))]
        lines += [(name, lambda s, seq, lv=lv: diff(key(seq, "kitti", s, "t_rel_truth"), key(seq, lv, s, "t_rel_truth")))
                  for lv, name in effects]
        lines.append(("the reference (kitti less kitti scans)",
                      lambda s, seq: diff(key(seq, "kitti", s, "t_rel"), key(seq, "kitti", s, "t_rel_truth"))))
        for name, fn in lines:
            print(f"| {name} | " + " | ".join(fmt(mean(s, lambda seq, s=s: fn(s, seq))) for s in systems) + " |")
        base = [mean(s, lambda seq, s=s: key(seq, "kitti", s, "t_rel_truth")) for s in systems]
        print("| (kitti scans: each system's own t_rel) | " + " | ".join("-" if v is None else f"{v:.3f}" for v in base) + " |")


def refresh_reference(a, rows, rows_path):
    """Every finished world whose reference has errors gets the present model's reference; its runs'
    t_rel / r_rel against the reference are evaluated again (those against the exact trajectory stay)."""
    worlds = sorted({(r["seq"], r["level"]) for r in rows if "t_rel_truth" in r})
    for seq, level in worlds:
        root = os.path.join(a.out, level)
        simulate(a, level, seq, root, scans=False)
        for r in rows:
            if (r["seq"], r["level"]) == (seq, level):
                odometry_runs.reevaluate_against_reference(a.build, root, seq, r, PROG)
    odometry_runs.write_rows(rows_path, rows)


def print_table(rows, seqs, systems, levels, deltas):
    by = {(r["seq"], r["level"], r["system"], r["delta"]): r for r in rows}
    columns = []  # (label, level, key)
    for level in levels:
        if level == "kitti":
            columns += [("kitti scans", level, "t_rel_truth"), ("kitti", level, "t_rel")]
        elif level.startswith("kitti-no-"):
            columns.append((level + " scans", level, "t_rel_truth"))
        else:
            columns.append((level, level, "t_rel"))
    for delta in deltas:
        print(f"\nt_rel % at delta {delta} (KITTI trajectories, first frames of each)\n")
        print("| seq | " + " | ".join(f"{s}: {c[0]}" for s in systems for c in columns) + " |")
        print("|---|" + "---|" * (len(systems) * len(columns)))
        sums = {}
        for seq in seqs:
            cells = []
            for s in systems:
                for label, level, key in columns:
                    r = by.get((seq, level, s, delta))
                    v = r.get(key) if r else None
                    cells.append("-" if v is None else f"{v:.2f}")
                    if v is not None:
                        sums.setdefault((s, label), []).append(v)
            print(f"| {seq} | " + " | ".join(cells) + " |")
        means = [sums.get((s, c[0])) for s in systems for c in columns]
        print("| mean | " + " | ".join("-" if not m else f"{sum(m) / len(m):.2f}" for m in means) + " |")


if __name__ == "__main__":
    main()

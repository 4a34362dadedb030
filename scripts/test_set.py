#!/usr/bin/env python3
"""The test set: worlds that no choice has seen (issue [realism] item 4). Every profile, along stretches of
the real KITTI trajectories 00-10 spread over the set (one procedural route), at the `kitti` realism level;
the seeds were drawn once from os.urandom and are written below. No setting of the product is chosen on
these worlds: they are run to report (docs/test_set.md). The development set, on which settings are
chosen, is the held-out worlds 21, 22 and 29 (docs/pipeline_robustness.md) and the check worlds of
scripts/realism_check.py.

  scripts/test_set.py [--worlds 60,61,...] [--deltas "1 3 5 10"] [--systems stickypillars,loam,kiss]
                      [--out build/testset] [--build build] [--kiss /tmp/sp-peers/kiss_kitti]
                      [--poses-dir ../shared/kitti/poses] [--realism kitti] [--table-only]

Writes the worlds under OUT/worlds (sequences/ID, poses/ID.txt, truth/ID.txt), and one row a run to
OUT/rows.jsonl as it ends (a second call skips what is there); prints a Markdown table: per world and
delta, each system's t_rel against the reference (poses/, what the devkit compares with) and against the
exact trajectory (truth/), and whether it was lost (a step more than 1 m off the exact trajectory).
"""
import argparse
import os
import subprocess
import sys

import odometry_runs

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROG = "test_set.py"
FRAMES = 400
# id, profile, KITTI trajectory (None: a procedural route), first frame of the stretch, seed.
WORLDS = [
    ("60", "urban", "00", 2000, 246543),
    ("61", "urban", "07", 600, 633789),
    ("62", "urban", "05", 1500, 670934),
    ("63", "residential", "08", 1200, 950460),
    ("64", "residential", "06", 300, 584807),
    ("65", "residential", "02", 3000, 900630),
    ("66", "highway", "01", 300, 323154),
    ("67", "highway", "01", 700, 849689),
    ("68", "highway", None, 0, 929080),
    ("69", "country", "03", 200, 295580),
    ("70", "country", "09", 800, 290617),
    ("71", "country", "10", 400, 598945),
]


def simulate(a, world, root, scans=True):
    """The world under ROOT, once; scans=False writes its trajectory files anew (the reference of the
    present model) and keeps the scans."""
    wid, profile, trajectory, first, seed = world
    done = os.path.join(root, "sequences", wid, "done")
    if scans and os.path.exists(done):
        return
    os.makedirs(os.path.join(root, "cuts"), exist_ok=True)
    cmd = [os.path.join(a.build, "apps", "sp_simulate"), "--output", root, "--seq", wid, "--frames", str(FRAMES),
           "--profile", profile, "--seed", str(seed), "--realism", a.realism, "--quiet"] + ([] if scans else ["--no-scans"])
    if trajectory is not None:
        src = os.path.join(a.poses_dir, trajectory + ".txt")
        if not os.path.exists(src):
            sys.exit(f"{PROG}: {src}: no such pose file (--poses-dir)")
        cut = os.path.join(root, "cuts", f"{wid}.txt")
        odometry_runs.run([sys.executable, os.path.join(REPO, "scripts", "cut_poses.py"), src, str(first),
                           str(first + FRAMES - 1), cut], cut + ".log", PROG)
        cmd += ["--poses", cut]
    odometry_runs.run(cmd, os.path.join(root, f"simulate_{wid}.log"), PROG)
    open(done, "w").close()


def largest_step_error(poses, frames, truth):
    out = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "step_error.py"), poses, frames, truth],
                         capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{PROG}: step_error.py failed on {poses}: {out.stderr}")
    return float(out.stdout.split()[1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worlds", default=",".join(w[0] for w in WORLDS))
    ap.add_argument("--deltas", default="1 3 5 10")
    odometry_runs.add_run_arguments(ap, "testset")
    ap.add_argument("--realism", default="kitti", choices=["clean", "basic", "kitti"])
    ap.add_argument("--table-only", action="store_true", help="print the table of the rows there, run nothing")
    ap.add_argument("--refresh-reference", action="store_true",
                    help="write each finished world's reference anew with the present model (sp_simulate "
                         "--no-scans, the scans kept) and evaluate its runs against it again; runs nothing new")
    a = ap.parse_args()
    by_id = {w[0]: w for w in WORLDS}
    ids = a.worlds.split(",")
    for i in ids:
        if i not in by_id:
            sys.exit(f"{PROG}: --worlds: '{i}' is not a test world ({', '.join(by_id)})")
    systems, deltas = a.systems.split(","), [int(d) for d in a.deltas.split()]
    if "kiss" in systems and not a.table_only and not os.access(a.kiss, os.X_OK):
        sys.exit(f"{PROG}: {a.kiss}: no KISS-ICP binary (bash ../shared/peers/build.sh /tmp/sp-peers)")
    os.makedirs(a.out, exist_ok=True)
    rows_path = os.path.join(a.out, "rows.jsonl")
    rows = odometry_runs.load_rows(rows_path)
    have = {(r["world"], r["system"], r["delta"], r["realism"]) for r in rows}
    root = os.path.join(a.out, "worlds", a.realism)
    if a.refresh_reference:
        for wid in sorted({r["world"] for r in rows if r["realism"] == a.realism}):
            simulate(a, by_id[wid], root, scans=False)
            for r in rows:
                if (r["world"], r["realism"]) == (wid, a.realism):
                    odometry_runs.reevaluate_against_reference(a.build, root, wid, r, PROG)
        odometry_runs.write_rows(rows_path, rows)
        a.table_only = True
    for wid in ids if not a.table_only else []:
        for delta in deltas:
            for system in systems:
                if (wid, system, delta, a.realism) in have:
                    continue
                simulate(a, by_id[wid], root)
                out = odometry_runs.run_dir(root, wid, system, delta)
                poses, frames = odometry_runs.odometry(a.build, a.kiss, system, root, wid, delta, out, PROG)
                truth = odometry_runs.exact_trajectory(root, wid)
                row = {"world": wid, "profile": by_id[wid][1], "system": system, "delta": delta, "realism": a.realism}
                row["t_rel"], row["r_rel"] = odometry_runs.evaluate(
                    a.build, os.path.join(root, "poses", wid + ".txt"), poses, frames, out + ".reference.json", PROG)
                row["t_rel_truth"], row["r_rel_truth"] = odometry_runs.evaluate(a.build, truth, poses, frames,
                                                                                 out + ".truth.json", PROG)
                row["max_step_m"] = largest_step_error(poses, frames, truth)
                rows.append(row)
                odometry_runs.append_row(rows_path, row)
    print_table([r for r in rows if r["realism"] == a.realism], ids, systems, deltas)


def print_table(rows, ids, systems, deltas):
    by = {(r["world"], r["system"], r["delta"]): r for r in rows}
    for delta in deltas:
        print(f"\nt_rel % at delta {delta}: against the reference / against the exact trajectory "
              f"(lost: a step > 1 m off)\n")
        print("| world | profile | " + " | ".join(systems) + " |")
        print("|---|---|" + "---|" * len(systems))
        sums = {s: [] for s in systems}
        for wid in ids:
            cells = []
            for s in systems:
                r = by.get((wid, s, delta))
                if r is None:
                    cells.append("-")
                    continue
                lost = " lost" if r["max_step_m"] > odometry_runs.LOST_M else ""
                cells.append(f"{r['t_rel']:.2f} / {r['t_rel_truth']:.2f}{lost}")
                sums[s].append(r)
            profile = next((r["profile"] for r in rows if r["world"] == wid), "")
            print(f"| {wid} | {profile} | " + " | ".join(cells) + " |")
        mean = []
        for s in systems:
            v = sums[s]
            mean.append("-" if not v else f"{sum(r['t_rel'] for r in v) / len(v):.2f} / "
                                          f"{sum(r['t_rel_truth'] for r in v) / len(v):.2f}")
        print("| mean | | " + " | ".join(mean) + " |")
    print("\nWorlds held (no step > 1 m off) and over those the median t_rel % against the exact trajectory "
          "(against the reference)\n")
    print("| delta | " + " | ".join(systems) + " |")
    print("|---|" + "---|" * len(systems))
    for delta in deltas:
        cells = []
        for s in systems:
            runs = [(r["t_rel_truth"], r["t_rel"], r["max_step_m"]) for wid in ids
                    for r in [by.get((wid, s, delta))] if r is not None]
            held, total, exact, ref = odometry_runs.held_medians(runs)
            cells.append(f"{held} of {total}" + (f", {exact:.2f} ({ref:.2f})" if held else ""))
        print(f"| {delta} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

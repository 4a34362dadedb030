#!/usr/bin/env python3
"""Reproduces the paper's Tables 2 and 3 (t_rel / r_rel per sequence and mean, frame deltas 1, 3, 5) on a
dataset root: real KITTI when given, the simulated KITTI-like set otherwise (generated when missing).

Every (front-end, sequence, delta) run is `sp_odom --skip delta` followed by `sp_eval --frames`; finished
runs (their eval JSON exists) are skipped, so an interrupted experiment resumes where it stopped. Runs go in
parallel across cores. Writes DIR/tables.md, DIR/summary.json and DIR/plots/NN_dD.svg (ground truth and
every front-end, like the paper's Figure 4).

  scripts/run_experiments.py [--kitti-root ROOT] [--seqs 07,08,09,10] [--deltas 1,3,5]
                             [--frontends loam,stickypillars] [--jobs N] [--output DIR] [--build DIR]
Only the Python standard library is used.
"""
import argparse
import concurrent.futures as cf
import json
import os
import subprocess
import sys

PAPER_TABLE3 = {  # mean over KITTI 00-10, real data (../shared/reference/kitti.md)
    "loam": {1: (1.14, 0.40), 3: (9.83, 0.53), 5: (39.47, 8.39)},
    "stickypillars": {1: (0.82, 0.30), 3: (0.85, 0.34), 5: (1.02, 0.40)},
}
LABELS = {"loam": "A-LOAM", "cv": "constant velocity + mapping", "stickypillars": "A-LOAM + StickyPillars"}


def run(cmd, log):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode


def one_run(args, root, frontend, seq, delta):
    out = os.path.join(args.output, "runs", frontend, f"d{delta}")
    os.makedirs(out, exist_ok=True)
    eval_json = os.path.join(out, f"{seq}_eval.json")
    if os.path.exists(eval_json):
        return frontend, seq, delta, "cached"
    log = os.path.join(out, f"{seq}.log")
    odom = [os.path.join(args.build, "apps", "sp_odom"), "--kitti-root", root, "--seq", seq, "--skip", str(delta),
            "--frontend", frontend, "--output", out, "--quiet"]
    if run(odom, log) != 0:
        return frontend, seq, delta, f"sp_odom failed (see {log})"
    ev = [os.path.join(args.build, "apps", "sp_eval"), "--gt", os.path.join(root, "poses", f"{seq}.txt"),
          "--result", os.path.join(out, f"{seq}.txt"), "--frames", os.path.join(out, f"{seq}_frames.txt"),
          "--json", eval_json + ".tmp", "--errors", os.path.join(out, f"{seq}_errors.txt")]
    if run(ev, log) != 0:
        return frontend, seq, delta, f"sp_eval failed (see {log})"
    os.replace(eval_json + ".tmp", eval_json)  # only a complete evaluation marks the run finished
    return frontend, seq, delta, "done"


def fmt(v):
    return "-" if v is None else f"{v:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kitti-root", default=os.environ.get("SP_KITTI_ROOT", ""))
    ap.add_argument("--seqs", default="07,08,09,10")
    ap.add_argument("--deltas", default="1,3,5")
    ap.add_argument("--frontends", default="loam,stickypillars")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--output", default="results/experiments")
    ap.add_argument("--build", default="build")
    ap.add_argument("--sim-frames", type=int, default=0, help="frames of generated sequences (0: default)")
    args = ap.parse_args()
    seqs = [s.strip() for s in args.seqs.split(",") if s.strip()]
    deltas = [int(d) for d in args.deltas.split(",")]
    frontends = [f.strip() for f in args.frontends.split(",") if f.strip()]
    os.makedirs(args.output, exist_ok=True)

    # Data: the given root, or the simulated KITTI-like set (generated once, before the parallel runs).
    root = args.kitti_root or os.path.join(args.build, "sim_kitti")
    missing = [s for s in seqs if not os.path.isdir(os.path.join(root, "sequences", s, "velodyne"))]
    if missing and args.kitti_root:
        sys.exit(f"run_experiments: {root} lacks sequences {','.join(missing)}")
    if missing:
        cmd = [os.path.join(args.build, "apps", "sp_simulate"), "--output", root, "--dataset", "--only",
               ",".join(missing), "--quiet"]
        if args.sim_frames:
            cmd += ["--frames", str(args.sim_frames)]
        print("simulating", ",".join(missing), "under", root, flush=True)
        if subprocess.run(cmd).returncode != 0:
            sys.exit("run_experiments: simulation failed")

    # Front-ends that cannot run here (e.g. StickyPillars before its weights ship) are reported, not fatal.
    available = []
    for f in frontends:
        probe = subprocess.run([os.path.join(args.build, "apps", "sp_odom"), "--kitti-root", root, "--seq", seqs[0],
                                "--frontend", f, "--last", "0", "--output", os.path.join(args.output, "probe"),
                                "--quiet"], capture_output=True, text=True)
        if probe.returncode == 0:
            available.append(f)
        else:
            print(f"front-end {f} unavailable: {probe.stderr.strip().splitlines()[-1] if probe.stderr.strip() else ''}")

    jobs = [(f, s, d) for f in available for s in seqs for d in deltas]
    status = {}
    with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(one_run, args, root, f, s, d) for f, s, d in jobs]
        for k, fut in enumerate(cf.as_completed(futures), 1):
            f, s, d, st = fut.result()
            status[(f, s, d)] = st
            print(f"[{k}/{len(jobs)}] {f} seq {s} delta {d}: {st}", flush=True)

    # Tables in the paper's layout.
    res = {}
    for f, s, d in jobs:
        p = os.path.join(args.output, "runs", f, f"d{d}", f"{s}_eval.json")
        if os.path.exists(p):
            with open(p) as fh:
                j = json.load(fh)
            res[(f, s, d)] = (j["t_rel"], j["r_rel"], j["segments"])

    def mean(f, d):
        vals = [res[(f, s, d)] for s in seqs if (f, s, d) in res and res[(f, s, d)][2] > 0]
        if not vals:
            return None, None
        return sum(v[0] for v in vals) / len(vals), sum(v[1] for v in vals) / len(vals)

    lines = [f"# Experiments on {root}", "",
             "t_rel [%] / r_rel [deg/100 m] by the KITTI devkit metric (100-800 m segments); the mean is the "
             "average of the sequences' values, as in the paper's tables.", ""]
    lines += ["## Table 2: odometry at delta 1", "", "| Seq. | " + " | ".join(LABELS.get(f, f) for f in available) + " |",
              "|---|" + "---|" * len(available)]
    for s in seqs:
        row = [f"{fmt(res.get((f, s, 1), (None,))[0])} / {fmt(res.get((f, s, 1), (None, None))[1])}" for f in available]
        lines.append(f"| {s} | " + " | ".join(row) + " |")
    lines.append("| mean | " + " | ".join(f"{fmt(mean(f, 1)[0])} / {fmt(mean(f, 1)[1])}" for f in available) + " |")
    lines += ["", "Paper (real KITTI, delta 1, mean over 00-10): A-LOAM 1.14 / 0.40, A-LOAM + StickyPillars 0.82 / 0.30.", ""]
    lines += ["## Table 3: frame skipping", "",
              "| Seq. | " + " | ".join(f"{LABELS.get(f, f)} d={d}" for f in available for d in deltas) + " |",
              "|---|" + "---|" * (len(available) * len(deltas))]
    for s in seqs:
        row = [f"{fmt(res.get((f, s, d), (None,))[0])} / {fmt(res.get((f, s, d), (None, None))[1])}"
               for f in available for d in deltas]
        lines.append(f"| {s} | " + " | ".join(row) + " |")
    lines.append("| mean | " + " | ".join(f"{fmt(mean(f, d)[0])} / {fmt(mean(f, d)[1])}" for f in available for d in deltas) + " |")
    paper = [f"{fmt(PAPER_TABLE3[f][d][0])} / {fmt(PAPER_TABLE3[f][d][1])}" if f in PAPER_TABLE3 and d in PAPER_TABLE3[f]
             else "-" for f in available for d in deltas]
    lines.append("| paper mean 00-10 (real KITTI) | " + " | ".join(paper) + " |")
    missing_runs = [f"{f} {s} d{d}: {st}" for (f, s, d), st in sorted(status.items()) if st not in ("done", "cached")]
    if missing_runs:
        lines += ["", "Runs that failed: " + "; ".join(missing_runs)]
    with open(os.path.join(args.output, "tables.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with open(os.path.join(args.output, "summary.json"), "w") as fh:
        json.dump({"root": root, "runs": [{"frontend": f, "sequence": s, "delta": d, "t_rel": v[0], "r_rel": v[1],
                                           "segments": v[2]} for (f, s, d), v in sorted(res.items())]}, fh, indent=2)

    # Trajectory plots per sequence and delta.
    os.makedirs(os.path.join(args.output, "plots"), exist_ok=True)
    for s in seqs:
        for d in deltas:
            cmd = [os.path.join(args.build, "apps", "sp_plot_trajectories"), "--gt", os.path.join(root, "poses", f"{s}.txt"),
                   "--output", os.path.join(args.output, "plots", f"{s}_d{d}.svg"), "--title", f"Sequence {s}, delta {d}"]
            have = False
            for f in available:
                out = os.path.join(args.output, "runs", f, f"d{d}")
                if (f, s, d) in res:
                    cmd += ["--result", os.path.join(out, f"{s}.txt"), "--label", LABELS.get(f, f)]
                    have = True
            if have:
                subprocess.run(cmd, stdout=subprocess.DEVNULL)
    print("\n".join(lines))
    print(f"\nwritten: {args.output}/tables.md, summary.json, plots/*.svg")
    return 1 if missing_runs else 0


if __name__ == "__main__":
    sys.exit(main())

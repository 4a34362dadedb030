#!/usr/bin/env python3
"""t_rel at a frame delta D over several first frames, so that a change is judged beyond one sample's noise.

At delta D one run sees a sequence's frames F, F + D, F + 2 D, ...: on a world of 600 frames that is 60
frames at delta 10 and 7-11 devkit segments, all from the one choice of F. Each first frame F in 0..D-1 is
another draw of the same world at the same delta (other frame pairs, other segment starts), so the spread
of t_rel over F is what one run's t_rel is worth, and the mean over F is the number to compare.

usage: offset_sweep.py ROOT SEQ [--deltas "10 15 20"] [--offsets 5] [--build LABEL=DIR ...]
                        [--config LABEL=FILE ...] [--frontend NAME]
                        [--kiss BIN | --no-kiss] [--out DIR] [--eval-build DIR]
  Offsets: round(i D / N) for i < N (every first frame where N >= D). Each --build (default: this checkout's
  build/) runs sp_odom with --frontend (and that label's --config: an ablation); KISS-ICP (../shared/peers,
  its KITTI defaults) runs the same frames.
  The reference is ROOT/truth/SEQ.txt where it exists (a `kitti`-level world's exact trajectory), else
  ROOT/poses/SEQ.txt; a sequence without either is refused. Rows go to OUT/rows.jsonl as they are produced
  and a finished row is not run again (unless its program, the front-end, the weights or the reference
  changed). The table (markdown) is printed at the end: t_rel over the first frames a system held, how many
  it lost, and each further build's ratio to the first on the first frames both held (a lost run's t_rel
  says only that it was lost).
"""
import argparse
import os
import statistics
import subprocess
import sys

import odometry_runs

PROG = "offset_sweep.py"


def offsets_of(delta, n):
    """The first frames of delta's runs: n of 0..delta-1, evenly spread (all of them when n >= delta)."""
    return sorted({round(i * delta / n) for i in range(min(n, delta))})


def largest_step_m(poses, frames, reference):
    out = subprocess.run([sys.executable, os.path.join(odometry_runs.REPO, "scripts", "step_error.py"), poses, frames,
                          reference], capture_output=True, text=True, check=True).stdout.split()
    return float(out[out.index("max_step_m") + 1])


def one_run(system, build, kiss, frontend, config, root, seq, delta, first, out, reference, eval_build):
    """(t_rel %, r_rel, largest step error m) of one run from frame `first` at `delta`, every run evaluated
    by the one sp_eval of eval_build (a build compared against need not have one)."""
    os.makedirs(out, exist_ok=True)
    poses, frames = os.path.join(out, seq + ".txt"), os.path.join(out, seq + "_frames.txt")
    if system == "kiss-icp":
        cmd = [kiss, "--root", root, "--seq", seq, "--skip", str(delta), "--first", str(first), "--out", poses,
               "--frames", frames]
    else:
        cmd = [os.path.join(build, "apps", "sp_odom"), "--kitti-root", root, "--seq", seq, "--skip", str(delta),
               "--first", str(first), "--frontend", frontend, "--output", out, "--quiet"]
        cmd += ["--config", config] if config else []
    odometry_runs.run(cmd, out + ".log", PROG)
    t_rel, r_rel = odometry_runs.evaluate(eval_build, reference, poses, frames, os.path.join(out, "eval.json"), PROG)
    return t_rel, r_rel, largest_step_m(poses, frames, reference)


def made_by_stamp(label, build, kiss, frontend, reference, config=None):
    """What a row was made by: the program (sp_odom with the front-end, the weights and its --config, or
    KISS-ICP) and the reference, by content. A row counts as finished only with the same stamp: a rebuilt
    build under the same label runs again."""
    if label == "kiss-icp":
        programs = [kiss]
    else:
        programs = [os.path.join(build, "apps", "sp_odom"), os.path.join(odometry_runs.REPO, "models",
                                                                         "stickypillars.safetensors")]
        programs += [config] if config else []
    return ("" if label == "kiss-icp" else frontend + ":") + "+".join(
        odometry_runs.sha256_12(p) for p in programs if os.path.isfile(p)) + "@" + odometry_runs.sha256_12(reference)


def summary(values):
    """mean, its standard error, min, max of a list of t_rel."""
    mean = statistics.fmean(values)
    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else 0.0
    return mean, se, min(values), max(values)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("root")
    ap.add_argument("seq")
    ap.add_argument("--deltas", default="10 15 20")
    ap.add_argument("--offsets", type=int, default=5)
    ap.add_argument("--build", action="append", default=[], help="LABEL=DIR, repeatable")
    ap.add_argument("--config", action="append", default=[],
                    help="LABEL=FILE: sp_odom's --config for that build's runs (an ablation), repeatable")
    ap.add_argument("--frontend", default="stickypillars")
    ap.add_argument("--kiss", default="/tmp/sp-peers/kiss_kitti")
    ap.add_argument("--no-kiss", action="store_true")
    ap.add_argument("--out", default=None)
    ap.add_argument("--eval-build", default=os.path.join(odometry_runs.REPO, "build"),
                    help="the build whose sp_eval evaluates every run")
    a = ap.parse_args()
    if a.offsets < 1:
        sys.exit(f"{PROG}: --offsets {a.offsets}: at least 1")
    try:
        deltas = [int(d) for d in a.deltas.split()]
    except ValueError:
        sys.exit(f"{PROG}: --deltas '{a.deltas}': whole numbers expected")
    if not deltas or min(deltas) < 1:
        sys.exit(f"{PROG}: --deltas '{a.deltas}': frame deltas of at least 1 expected")
    if not os.path.isfile(os.path.join(a.eval_build, "apps", "sp_eval")):
        sys.exit(f"{PROG}: --eval-build {a.eval_build}: apps/sp_eval not found (build this checkout first)")
    builds = []
    for b in a.build or ["this=" + os.path.join(odometry_runs.REPO, "build")]:
        label, sep, path = b.partition("=")
        if not sep or not label or label == "kiss-icp" or label in [l for l, _ in builds]:
            sys.exit(f"{PROG}: --build '{b}': LABEL=DIR expected, each label once (not kiss-icp)")
        if not os.path.isfile(os.path.join(path, "apps", "sp_odom")):
            sys.exit(f"{PROG}: --build '{b}': {path}/apps/sp_odom not found")
        builds.append((label, os.path.abspath(path)))
    configs = {}
    for c in a.config:
        label, sep, path = c.partition("=")
        if not sep or label not in [l for l, _ in builds] or label in configs:
            sys.exit(f"{PROG}: --config '{c}': LABEL=FILE expected, LABEL one of the --build labels, once")
        if not os.path.isfile(path):
            sys.exit(f"{PROG}: --config '{c}': {path} not found")
        configs[label] = os.path.abspath(path)
    reference = odometry_runs.exact_trajectory(a.root, a.seq)
    if not os.path.isfile(reference):
        sys.exit(f"{PROG}: {a.root}: neither truth/{a.seq}.txt nor poses/{a.seq}.txt: a reference is needed")
    with_kiss = not a.no_kiss and os.path.isfile(a.kiss)
    if not a.no_kiss and not with_kiss:
        print(f"{PROG}: {a.kiss} not found, KISS-ICP left out (build it: bash ../shared/peers/build.sh /tmp/sp-peers)",
              file=sys.stderr)
    out = a.out or os.path.join(odometry_runs.REPO, "build", "offset_sweep", a.seq)
    os.makedirs(out, exist_ok=True)
    rows_path = os.path.join(out, "rows.jsonl")
    systems = builds + ([("kiss-icp", None)] if with_kiss else [])
    made_by = {label: made_by_stamp(label, path, a.kiss, a.frontend, reference, configs.get(label))
               for label, path in systems}
    done = {(r["system"], r["delta"], r["first"]): r for r in odometry_runs.load_rows(rows_path)
            if r["system"] in made_by and r.get("made_by") == made_by[r["system"]]}
    for delta in deltas:
        for first in offsets_of(delta, a.offsets):
            for label, build in systems:
                if (label, delta, first) in done:
                    continue
                t_rel, r_rel, step = one_run(label, build, a.kiss, a.frontend, configs.get(label), a.root, a.seq,
                                             delta, first, os.path.join(out, label, f"d{delta}_f{first}"),
                                             reference, a.eval_build)
                row = {"system": label, "delta": delta, "first": first, "t_rel": t_rel, "r_rel": r_rel,
                       "max_step_m": step, "made_by": made_by[label]}
                odometry_runs.append_row(rows_path, row)
                done[(label, delta, first)] = row
                print(f"{label} delta {delta} first {first}: t_rel {t_rel:.3f} %, largest step {step:.2f} m",
                      file=sys.stderr)
    labels = [label for label, _ in systems]
    compared = [label for label, _ in builds[1:]]
    print(f"{a.root} {a.seq}, {a.frontend}: t_rel % over the first frames not lost (a step more than 1 m off): "
          f"mean +- standard error (min-max), and how many were lost; a ratio to {builds[0][0]} is over the first "
          f"frames both held")
    print()
    ratios = "".join(f" | {c} / {builds[0][0]}" for c in compared)
    print("| delta | first frames | " + " | ".join(labels) + ratios + " |")
    print("|---|---|" + "---|" * (len(labels) + len(compared)))
    for delta in deltas:
        rows = {label: {f: done[(label, delta, f)] for f in offsets_of(delta, a.offsets)} for label in labels}
        held = {label: {f: r["t_rel"] for f, r in rows[label].items() if r["max_step_m"] <= odometry_runs.LOST_M}
                for label in labels}
        cells = []
        for label in labels:
            lost = len(rows[label]) - len(held[label])
            if held[label]:
                mean, se, lo, hi = summary(list(held[label].values()))
                text = f"{mean:.3f} +- {se:.3f} ({lo:.3f}-{hi:.3f})"
            else:
                text = "-"
            cells.append(text + (f", {lost} of {len(rows[label])} lost" if lost else ""))
        for label in compared:
            both = sorted(set(held[label]) & set(held[builds[0][0]]))
            base = sum(held[builds[0][0]][f] for f in both)
            ratio = sum(held[label][f] for f in both) / base if both and base > 0 else None
            cells.append(f"{ratio:.2f} x ({len(both)})" if ratio is not None else "-")
        print(f"| {delta} | {','.join(map(str, rows[labels[0]]))} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

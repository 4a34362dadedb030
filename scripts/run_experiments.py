#!/usr/bin/env python3
"""Reproduces the paper's Tables 1-3 on a dataset root (real KITTI when given, the simulated KITTI-like set
otherwise, generated when missing) and writes the product's results document.

Odometry: every (front-end, sequence, delta) run is `sp_odom --skip delta` followed by `sp_eval --frames
--plots`; the peer KISS-ICP (../shared/peers, built into --peers-build when present) runs on the same
sequences and deltas and is evaluated the same way. Registration (Table 1): `sp_register_bench` on the
test sequences 08-10 among --seqs, StickyPillars against ICP / GICP / NDT / the A-LOAM step. The real
drive ../shared/kitti_raw 81 (no ground truth) runs through every system; its agreement with KISS-ICP is
reported. Finished runs (their eval JSON / summary exists) are skipped, so an interrupted experiment
resumes where it stopped; runs go in parallel (--jobs).

Writes DIR/tables.md, DIR/summary.json and DIR/plots/NN_dD.svg (ground truth and every system, like the
paper's Figure 4) and, by default on the default set (simulated 07-10, deltas 1,3,5), docs/results.md
with its figures under docs/figures/ (SVG, PNG copies via rsvg-convert when installed).

  scripts/run_experiments.py [--kitti-root ROOT] [--seqs 07,08,09,10] [--deltas 1,3,5]
                             [--frontends aloam,loam,cv,stickypillars] [--jobs N] [--output DIR] [--build DIR]
                             [--doc PATH | --no-doc] [--shared DIR] [--peers-build DIR] [--weights FILE]
                             [--reg-pairs N] [--reg-methods LIST | --no-registration]
                             [--real-seqs 81] [--real-deltas 1,5,10]
Only the Python standard library is used.
"""
import argparse
import concurrent.futures as cf
import datetime
import hashlib
import json
import math
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys

import odometry_runs

PROG = "run_experiments"
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SEQS, DEFAULT_DELTAS, DEFAULT_FRONTENDS = "07,08,09,10", "1,3,5", "aloam,loam,cv,stickypillars"
REG_SEQS = ("08", "09", "10")  # KITTI's registration test sequences (the paper's Table 1)
PAPER_TABLE3 = {  # mean over KITTI 00-10, real data (../shared/reference/kitti.md)
    "aloam": {1: (1.14, 0.40), 3: (9.83, 0.53), 5: (39.47, 8.39)},
    "stickypillars": {1: (0.82, 0.30), 3: (0.85, 0.34), 5: (1.02, 0.40)},
}
LABELS = {"aloam": "A-LOAM", "loam": "A-LOAM front-end, same gate and map",
          "cv": "constant velocity, same gate and map", "stickypillars": "A-LOAM + StickyPillars", "kiss": "KISS-ICP"}
# The odometry systems: the sp_odom front-end each runs and a config beside it. A-LOAM as the baseline runs
# its step without the motion gate and with A-LOAM's mapping at every delta; "loam" and "cv" run under the
# gate and map StickyPillars gets, so that the tables show what the matcher adds (docs/motion_gate.md).
SYSTEMS = {"aloam": ("loam", os.path.join(REPO, "configs", "aloam_baseline.yaml"))}


def system_frontend(system):
    return SYSTEMS.get(system, (system, None))[0]


def system_config(system):
    """The YAML text of the system's config ("" for sp_odom's defaults)."""
    path = SYSTEMS.get(system, (system, None))[1]
    return open(path).read() if path else ""
KISS = "kiss"


# ---------------------------------------------------------------- running tools

def run(cmd, log):
    """Runs cmd with its output appended to log; returns the exit status."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        try:
            return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
        except OSError as e:  # a program missing or being rebuilt: this run fails, the others go on
            f.write(f"run_experiments: cannot run {cmd[0]}: {e}\n")
            return 127


KITTI_ELEVATION_BIAS_DEG = 0.205  # the HDL-64E artefact KISS-ICP and sp_odom correct by default


def app(args, name):
    return os.path.join(args.build, "apps", name)


def run_dir(args, system, delta, real=False):
    return os.path.join(args.output, "real" if real else "runs", system, f"d{delta}")


def odom_cmd(args, root, system, seq, delta, out):
    cmd = [app(args, "sp_odom"), "--kitti-root", root, "--seq", seq, "--skip", str(delta),
           "--frontend", system_frontend(system), "--output", out, "--quiet"]
    config_text = system_config(system)
    # sp_odom corrects KITTI's 0.205 deg elevation artefact by default (elevation_correction_deg); on a sequence
    # simulated with another bias it undoes exactly that one, as KISS-ICP's correction is switched off there.
    bias = KITTI_ELEVATION_BIAS_DEG if args.real_kitti or root == args.real_root else simulated_bias_deg(root, seq)
    if bias != KITTI_ELEVATION_BIAS_DEG:
        config_text += f"\nelevation_correction_deg: {bias}\n"
    if config_text:
        config = os.path.join(out, "system.yaml")
        os.makedirs(out, exist_ok=True)
        with open(config, "w") as f:
            f.write(config_text)
        cmd += ["--config", config]
    return cmd + (["--weights", args.weights] if args.weights_flag else [])


def kiss_cmd(args, root, seq, delta, out):
    cmd = [args.kiss, "--root", root, "--seq", seq, "--skip", str(delta), "--out", os.path.join(out, f"{seq}.txt"),
           "--frames", os.path.join(out, f"{seq}_frames.txt")]
    # KISS-ICP's 0.205 deg vertical correction undoes KITTI's intrinsic-calibration artefact; the simulator
    # reproduces that artefact (sensor.elevation_bias_deg, 0.205 by default), so the correction is right on
    # its scans too, and wrong only on scans simulated without it.
    return cmd + ([] if args.real_kitti or root == args.real_root or simulated_bias_deg(root, seq) != 0
                  else ["--no-kitti-correction"])


def config_value(lines, name):
    """The value (text) of the key `name` in the lines of an effective simulator config (one key a line,
    each name used once, as sp_simulate writes it); None when absent."""
    for line in lines:
        key, _, value = line.partition(":")
        if key.strip() == name:
            return value.split("#")[0].strip()
    return None


def simulator_value(root, seq, name):
    """The value of the key `name` in a simulated sequence's effective config (sequences/NN/simulator.yaml);
    None when the file or the key is absent."""
    path = os.path.join(root, "sequences", seq, "simulator.yaml")
    if os.path.exists(path):
        with open(path) as f:
            return config_value(f, name)
    return None


def simulated_bias_deg(root, seq):
    """sensor.elevation_bias_deg of a simulated sequence; KITTI's when the file or the key is absent."""
    value = simulator_value(root, seq, "elevation_bias_deg")
    return KITTI_ELEVATION_BIAS_DEG if value is None else float(value)


def eval_cmd(args, root, out, seq, json_path):
    return [app(args, "sp_eval"), "--gt", os.path.join(root, "poses", f"{seq}.txt"),
            "--result", os.path.join(out, f"{seq}.txt"), "--frames", os.path.join(out, f"{seq}_frames.txt"),
            "--json", json_path, "--errors", os.path.join(out, f"{seq}_errors.txt"),
            "--plots", os.path.join(out, f"{seq}_plots")]


def has_truth(root, seq):
    """A simulated sequence whose poses/ is a reference with errors (the `kitti` level) has its exact
    trajectory in truth/NN.txt."""
    return os.path.exists(os.path.join(root, "truth", f"{seq}.txt"))


def exact_eval_cmd(args, root, out, seq, json_path):
    """sp_eval against the exact trajectory (truth/NN.txt)."""
    return [app(args, "sp_eval"), "--gt", os.path.join(root, "truth", f"{seq}.txt"), "--result", os.path.join(out, f"{seq}.txt"),
            "--frames", os.path.join(out, f"{seq}_frames.txt"), "--json", json_path]


def run_kiss(cmd, out, seq, log):
    """KISS-ICP (kiss_cmd) on one sequence; its printed timing goes to out/NN_kiss.json. Returns an error or
    None."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(log, "a") as f:
        f.write(p.stdout + p.stderr)
    m = re.search(r"mean_ms_per_frame ([0-9.]+).*wall_ms_per_frame ([0-9.]+)", p.stdout)
    if p.returncode != 0 or not m:
        return f"kiss_kitti failed (see {log})"
    with open(os.path.join(out, f"{seq}_kiss.json"), "w") as f:
        json.dump({"mean_ms_per_frame": float(m.group(1)), "wall_ms_per_frame": float(m.group(2))}, f)
    return None


_FILE_SHA = {}


def stamp(args, *cmds, inputs=()):
    """What a finished result depends on: its commands, the programs and weights they read, and the data
    files named in inputs (all hashed by content), so that a rebuilt program, other weights or a sequence
    made anew never leave a stale result marked finished."""
    h = hashlib.sha256()

    def file_hash(path):
        if os.path.exists(path):
            if path not in _FILE_SHA:
                _FILE_SHA[path] = odometry_runs.sha256_12(path)
            h.update(_FILE_SHA[path].encode())

    for cmd in cmds:
        h.update(("\0".join(cmd) + "\n").encode())
        for path in (cmd[0], args.weights):
            file_hash(path)
    for path in inputs:
        h.update(path.encode())
        file_hash(path)
    return h.hexdigest()[:16]


def sequence_inputs(root, seq):
    """The files that identify a sequence: its reference, exact trajectory, times and simulator config (a
    sequence made anew changes them)."""
    return [os.path.join(root, "poses", f"{seq}.txt"), os.path.join(root, "truth", f"{seq}.txt"),
            os.path.join(root, "sequences", seq, "times.txt"), os.path.join(root, "sequences", seq, "simulator.yaml")]


def stamped(path, value):
    """True when the stamp file holds value."""
    try:
        with open(path) as f:
            return f.read().strip() == value
    except OSError:
        return False


def write_stamp(path, value):
    with open(path, "w") as f:
        f.write(value + "\n")


def remove_stale(*paths):
    for path in paths:
        if os.path.exists(path):
            os.remove(path)


def one_run(args, root, system, seq, delta):
    """One odometry run (sp_odom or KISS-ICP) and its evaluation; cached when the eval JSON exists and its
    stamp matches the programs, weights and commands of this run."""
    out = run_dir(args, system, delta)
    os.makedirs(out, exist_ok=True)
    eval_json = os.path.join(out, f"{seq}_eval.json")
    cmd = kiss_cmd(args, root, seq, delta, out) if system == KISS else odom_cmd(args, root, system, seq, delta, out)
    evaluate = eval_cmd(args, root, out, seq, eval_json + ".tmp")
    exact_json = os.path.join(out, f"{seq}_eval_exact.json")
    evaluate_exact = exact_eval_cmd(args, root, out, seq, exact_json) if has_truth(root, seq) else None
    want = stamp(args, cmd, evaluate, *([evaluate_exact] if evaluate_exact else []), inputs=sequence_inputs(root, seq))
    stamp_path = os.path.join(out, f"{seq}_stamp.txt")
    if not stamped(stamp_path, want):
        remove_stale(eval_json, exact_json, stamp_path)
    if os.path.exists(eval_json) and os.path.isdir(os.path.join(out, f"{seq}_plots")):
        return system, seq, delta, "cached"
    log = os.path.join(out, f"{seq}.log")
    if not os.path.exists(eval_json):
        if system == KISS:
            err = run_kiss(cmd, out, seq, log)
            if err:
                return system, seq, delta, err
        elif run(cmd, log) != 0:
            return system, seq, delta, f"sp_odom failed (see {log})"
    if run(evaluate, log) != 0 or (evaluate_exact and run(evaluate_exact, log) != 0):
        return system, seq, delta, f"sp_eval failed (see {log})"
    os.replace(eval_json + ".tmp", eval_json)  # only a complete evaluation marks the run finished
    write_stamp(stamp_path, want)
    return system, seq, delta, "done"


def real_run(args, system, seq, delta):
    """One run on a real drive without ground truth; cached when its summary exists and its stamp matches."""
    out = run_dir(args, system, delta, real=True)
    os.makedirs(out, exist_ok=True)
    marker = os.path.join(out, f"{seq}_kiss.json" if system == KISS else f"{seq}_summary.json")
    cmd = (kiss_cmd(args, args.real_root, seq, delta, out) if system == KISS
           else odom_cmd(args, args.real_root, system, seq, delta, out))
    want, stamp_path = stamp(args, cmd), os.path.join(out, f"{seq}_stamp.txt")
    if os.path.exists(marker) and stamped(stamp_path, want):
        return system, seq, delta, "cached"
    remove_stale(marker, stamp_path)
    log = os.path.join(out, f"{seq}.log")
    if system == KISS:
        err = run_kiss(cmd, out, seq, log)
    else:
        err = f"sp_odom failed (see {log})" if run(cmd, log) != 0 else None
    if err:
        return system, seq, delta, err
    write_stamp(stamp_path, want)
    return system, seq, delta, "done"


def registration_cmd(args, root, seqs, methods):
    cmd = [app(args, "sp_register_bench"), "--kitti-root", root, "--seqs", ",".join(seqs), "--methods",
           ",".join(methods), "--threads", "1", "--output", os.path.join(args.output, "registration"), "--quiet"]
    if args.reg_pairs:
        cmd += ["--max-pairs", str(args.reg_pairs)]
    return cmd + (["--weights", args.weights] if args.weights_flag else [])


def registration_run(args, cmd, inputs):
    """Table 1; sp_register_bench itself skips the pairs its CSV already holds, so a CSV of other programs,
    weights or sequences (another stamp) is removed first."""
    out = os.path.join(args.output, "registration")
    want, stamp_path = stamp(args, cmd, inputs=inputs), os.path.join(out, "stamp.txt")
    if os.path.isdir(out) and not stamped(stamp_path, want):
        shutil.rmtree(out)
    os.makedirs(out, exist_ok=True)
    write_stamp(stamp_path, want)
    log = os.path.join(out, "bench.log")
    st = run(cmd, log)
    return "registration", "-", 0, "done" if st == 0 else f"sp_register_bench failed (see {log})"


# ---------------------------------------------------------------- preparing

def build_peers(args):
    """The KISS-ICP driver: --peers-build/kiss_kitti, built from ../shared/peers when missing. Returns a reason
    when it is not available, else None."""
    script = os.path.join(args.shared, "peers", "build.sh")
    if not os.path.exists(script):
        return f"not measured: {args.shared_label}/peers absent"
    if os.path.exists(args.kiss):
        return None
    print(f"building KISS-ICP: bash {script} {args.peers_build}", flush=True)
    p = subprocess.run(["bash", script, args.peers_build], capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(args.kiss):
        print(p.stdout + p.stderr, file=sys.stderr)
        return f"not measured: {args.shared_label}/peers/build.sh failed"
    return None


def sequence_level(root, seq):
    """The realism level a simulated sequence was made at (files written before the key existed: basic)."""
    return simulator_value(root, seq, "realism") or "basic"


def default_level(args):
    """The realism level sp_simulate makes by default (its --print-config)."""
    return config_value(odometry_runs.simulator_config(app(args, "sp_simulate"), [], PROG).splitlines(), "realism")


def simulate(args, root, seqs):
    """The simulated set, made where missing. On the default set a sequence of another realism level than
    sp_simulate's default (one made by an older build, or by the quickstart's other level) is made anew, so
    that the tables never mix levels."""
    missing = [s for s in seqs if not os.path.isdir(os.path.join(root, "sequences", s, "velodyne"))]
    if missing and args.kitti_root:
        sys.exit(f"run_experiments: {root} lacks sequences {','.join(missing)}")
    if not args.kitti_root:
        level = default_level(args)
        for s in seqs:
            if s not in missing and sequence_level(root, s) != level:
                print(f"sequence {s} under {root} is of the {sequence_level(root, s)} level, not {level}: made anew",
                      flush=True)
                shutil.rmtree(os.path.join(root, "sequences", s))
                for sub in ("poses", "truth"):
                    remove_stale(os.path.join(root, sub, f"{s}.txt"))
                missing.append(s)
    if missing:
        cmd = [app(args, "sp_simulate"), "--output", root, "--dataset", "--only", ",".join(missing), "--quiet"]
        if args.sim_frames:
            cmd += ["--frames", str(args.sim_frames)]
        print("simulating", ",".join(missing), "under", root, flush=True)
        if subprocess.run(cmd).returncode != 0:
            sys.exit("run_experiments: simulation failed")


def probe_frontends(args, root, seq, frontends):
    """Front-ends that cannot run here (e.g. StickyPillars without weights) are reported, not fatal."""
    available = []
    for f in frontends:
        probe_dir = os.path.join(args.output, "probe")
        probe = subprocess.run(odom_cmd(args, root, f, seq, 1, probe_dir) + ["--last", "0"],
                               capture_output=True, text=True)
        if probe.returncode == 0:
            available.append(f)
        else:
            print(f"front-end {f} unavailable: {probe.stderr.strip().splitlines()[-1] if probe.stderr.strip() else ''}")
    return available


def scan_count(root, seq):
    """The scans (.bin files) of ROOT/sequences/SEQ/velodyne; 0 when it is missing."""
    velo = os.path.join(root, "sequences", seq, "velodyne")
    return len([f for f in os.listdir(velo) if f.endswith(".bin")]) if os.path.isdir(velo) else 0


def real_deltas(args, seq):
    """The real-drive deltas that leave at least 3 poses on the drive."""
    n = scan_count(args.real_root, seq)
    return [d for d in args.real_deltas if (n - 1) // d + 1 >= 3]


# ---------------------------------------------------------------- collecting

def load_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def read_positions(path):
    """Translations of a KITTI pose file."""
    pts = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) == 12:
                pts.append((v[3], v[7], v[11]))
    return pts


def read_frames(path):
    with open(path) as f:
        return [int(x) for x in f.read().split()]


def path_length(pts):
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))


def rate_round(args, root, systems, seqs):
    """The rate at delta 1, measured anew in every invocation: each system in turn on the first
    --rate-frames frames of each sequence, one program at a time whatever --jobs says. Never cached, so the
    ratios compare runs of one round (a cached run of another day measured another machine state)."""
    for s in seqs:
        rng = ["--first", "0", "--last", str(min(args.rate_frames, scan_count(root, s)) - 1)]
        for f in systems:
            out = os.path.join(args.output, "rate", f)
            os.makedirs(out, exist_ok=True)
            log = os.path.join(out, f"{s}.log")
            remove_stale(os.path.join(out, f"{s}_kiss.json"), os.path.join(out, f"{s}_summary.json"), log)
            if f == KISS:
                err = run_kiss(kiss_cmd(args, root, s, 1, out) + rng, out, s, log)
            else:
                err = f"sp_odom failed (see {log})" if run(odom_cmd(args, root, f, s, 1, out) + rng, log) != 0 else None
            print(f"rate {f} seq {s}: {err or 'done'}", flush=True)


def rate_hz(args, system, seq):
    """Pipeline rate without I/O from rate_round: sp_odom's pipeline_hz, KISS-ICP's RegisterFrame time."""
    out = os.path.join(args.output, "rate", system)
    if system == KISS:
        j = load_json(os.path.join(out, f"{seq}_kiss.json"))
        return 1000.0 / j["mean_ms_per_frame"] if j and j["mean_ms_per_frame"] > 0 else None
    j = load_json(os.path.join(out, f"{seq}_summary.json"))
    return j["pipeline_hz"] if j else None


def real_agreement(args, systems, seq, deltas):
    """Rows (system, delta, frames, path length, end-point distance to KISS-ICP at delta 1 at the same frame)."""
    ref = None
    kd = run_dir(args, KISS, 1, real=True)
    if KISS in systems and os.path.exists(os.path.join(kd, f"{seq}_kiss.json")):
        ref = dict(zip(read_frames(os.path.join(kd, f"{seq}_frames.txt")), read_positions(os.path.join(kd, f"{seq}.txt"))))
    rows = []
    for s in systems:
        for d in deltas:
            out = run_dir(args, s, d, real=True)
            poses, frames = os.path.join(out, f"{seq}.txt"), os.path.join(out, f"{seq}_frames.txt")
            done = os.path.join(out, f"{seq}_kiss.json" if s == KISS else f"{seq}_summary.json")
            if not os.path.exists(done):
                continue
            pts, fr = read_positions(poses), read_frames(frames)
            end = math.dist(pts[-1], ref[fr[-1]]) if ref and fr and fr[-1] in ref else None
            rows.append((s, d, len(pts), fr[-1] if fr else None, path_length(pts), end))
    return rows


# ---------------------------------------------------------------- provenance

def git_version(own=()):
    """Short HEAD, "-dirty" when tracked files differ; the document's own outputs (`own`) do not count."""
    try:
        head = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        changed = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                                 capture_output=True, text=True, check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)", []
    changed = [c[3:] for c in changed if c.strip() and not any(c[3:] == o or c[3:].startswith(o + "/") for o in own)]
    return head + ("-dirty" if changed else ""), changed


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def provenance(args, root):
    doc = os.path.abspath(args.doc)
    own = [rel(doc), rel(os.path.join(os.path.dirname(doc), "figures"))] if args.doc else []
    version, changed = git_version(own)
    return {"command": " ".join(shlex.quote(a) for a in [os.path.relpath(sys.argv[0], REPO)
                                                             if os.path.abspath(sys.argv[0]).startswith(REPO)
                                                             else sys.argv[0]] + sys.argv[1:]),
            "commit": version, "changed": changed,
            "weights": rel(args.weights), "weights_sha256": odometry_runs.sha256_12(args.weights) if os.path.exists(args.weights) else "missing",
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{os.cpu_count()} cores (nproc), {cpu_model()}, {platform.system()} {platform.release()}",
            "load": "/".join(f"{x:.1f}" for x in os.getloadavg()),
            "dataset": dataset_name(args, root), "jobs": args.jobs}


def show(args, cmd):
    """A command as the document prints it: paths under the repository relative, shared paths as ../shared."""
    def one(c):
        if c.startswith(args.shared + os.sep):
            return args.shared_label + c[len(args.shared):]
        return rel(c) if c.startswith(REPO + os.sep) else c
    return " ".join(shlex.quote(one(c)) for c in cmd)


def rel(path):
    a = os.path.abspath(path)
    return os.path.relpath(a, REPO) if a.startswith(REPO + os.sep) else path


REALISM_MEANING = {"clean": "exact geometry and reference", "basic": "an exact reference",
                   "kitti": "KITTI's measured sensor and reference errors, evaluated against the reference as KITTI's devkit is"}


def simulated_levels(root, seqs):
    """The realism level of each simulated sequence (its sequences/NN/simulator.yaml), by level."""
    levels = {}
    for seq in seqs:
        if not os.path.exists(os.path.join(root, "sequences", seq, "simulator.yaml")):
            level = "unknown"
        else:
            level = sequence_level(root, seq)
        levels.setdefault(level, []).append(seq)
    return levels


def dataset_name(args, root):
    if not args.real_kitti:
        levels = "; ".join(f"`{level}` realism ({REALISM_MEANING.get(level, 'not recorded')}): {', '.join(seqs)}"
                           for level, seqs in sorted(simulated_levels(root, args.seq_list).items()))
        return (f"simulated KITTI-like sequences (`sp_simulate`; {levels}) under "
                f"`{rel(root)}`; development-set results (the odometry's settings were chosen on held-out "
                f"worlds of the same kind; the test set and the `kitti` level are docs/test_set.md and docs/realism.md)")
    return f"real KITTI odometry at `{rel(root)}`"


# ---------------------------------------------------------------- tables

def fmt(v, nd=2):
    return "-" if v is None else f"{v:.{nd}f}"


def pair(v):
    return f"{fmt(v[0])} / {fmt(v[1])}" if v else "-"


def mean_of(res, system, seqs, d):
    vals = [res[(system, s, d)] for s in seqs if (system, s, d) in res and res[(system, s, d)][2] > 0]
    if not vals:
        return None
    return sum(v[0] for v in vals) / len(vals), sum(v[1] for v in vals) / len(vals)


def cell(res, system, s, d, absent):
    if system == KISS and absent:
        return absent
    return pair(res.get((system, s, d)))


EXACT_TITLE = " (against the exact trajectory)"


def odometry_tables(res, systems, seqs, deltas, kiss_absent, heading="##", against=""):
    """Tables 2 and 3 in the paper's layout (t_rel [%] / r_rel [deg/100 m]); `against` names a ground
    truth other than poses/ in the titles."""
    cols = [LABELS.get(f, f) for f in systems]
    lines = [f"{heading} Table 2: odometry at delta 1{against}", "", "| Seq. | " + " | ".join(cols) + " |",
             "|---|" + "---|" * len(systems)]
    for s in seqs:
        lines.append(f"| {s} | " + " | ".join(cell(res, f, s, 1, kiss_absent) for f in systems) + " |")
    lines.append("| mean | " + " | ".join(kiss_absent if f == KISS and kiss_absent else pair(mean_of(res, f, seqs, 1))
                                        for f in systems) + " |")
    lines.append("| paper mean 00-10 (real KITTI) | " + " | ".join(
        pair(PAPER_TABLE3[f][1]) if f in PAPER_TABLE3 else "-" for f in systems) + " |")
    lines += ["", f"{heading} Table 3: frame skipping{against}", "",
              "| Seq. | " + " | ".join(f"{LABELS.get(f, f)} d={d}" for f in systems for d in deltas) + " |",
              "|---|" + "---|" * (len(systems) * len(deltas))]
    for s in seqs:
        lines.append(f"| {s} | " + " | ".join(cell(res, f, s, d, kiss_absent) for f in systems for d in deltas) + " |")
    lines.append("| mean | " + " | ".join(kiss_absent if f == KISS and kiss_absent else pair(mean_of(res, f, seqs, d))
                                        for f in systems for d in deltas) + " |")
    lines.append("| paper mean 00-10 (real KITTI) | " + " | ".join(
        pair(PAPER_TABLE3[f][d]) if f in PAPER_TABLE3 and d in PAPER_TABLE3[f] else "-"
        for f in systems for d in deltas) + " |")
    return lines


def rate_table(args, systems, seqs, kiss_absent):
    """Pipeline rate at delta 1 per sequence, and each system's rate as a ratio to KISS-ICP's."""
    ours = [f for f in systems if f != KISS]
    head = [f"{LABELS.get(f, f)} [Hz]" for f in systems] + [f"{LABELS.get(f, f)} / KISS-ICP" for f in ours]
    lines = ["| Seq. | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
    sums = {f: [] for f in systems}
    for s in seqs:
        hz = {f: rate_hz(args, f, s) for f in systems}
        for f in systems:
            if hz[f]:
                sums[f].append(hz[f])
        row = [kiss_absent if f == KISS and kiss_absent else fmt(hz[f], 1) for f in systems]
        row += [f"{hz[f] / hz[KISS]:.2f}" if hz.get(f) and hz.get(KISS) else "-" for f in ours]
        lines.append(f"| {s} | " + " | ".join(row) + " |")
    mean = {f: sum(v) / len(v) if v else None for f, v in sums.items()}
    row = [kiss_absent if f == KISS and kiss_absent else fmt(mean[f], 1) for f in systems]
    row += [f"{mean[f] / mean[KISS]:.2f}" if mean.get(f) and mean.get(KISS) else "-" for f in ours]
    lines.append("| mean | " + " | ".join(row) + " |")
    return lines, mean


def real_table(rows):
    lines = ["| System | delta | poses | last frame | path length [m] | end point to KISS-ICP d=1 [m] |",
             "|---|---|---|---|---|---|"]
    for s, d, n, last, length, end in rows:
        ref = "reference" if s == KISS and d == 1 else fmt(end)
        lines.append(f"| {LABELS.get(s, s)} | {d} | {n} | {last} | {fmt(length)} | {ref} |")
    return lines


# ---------------------------------------------------------------- figures

def to_png(svg, png, width=None):
    """PNG copy of an SVG with rsvg-convert (librsvg2-bin); False when the tool is missing or fails."""
    tool = shutil.which("rsvg-convert")
    if not tool:
        return False
    cmd = [tool, "--background-color", "white", "-o", png] + (["-w", str(width)] if width else []) + [svg]
    return subprocess.run(cmd, capture_output=True).returncode == 0


def side_by_side(svgs, out):
    """One SVG holding several same-size SVG plots in a row."""
    parts, x, h = [], 0, 0
    for path in svgs:
        with open(path) as f:
            body = f.read()
        w = int(re.search(r'width="(\d+)"', body).group(1))
        h = max(h, int(re.search(r'height="(\d+)"', body).group(1)))
        parts.append(body.replace("<svg ", f'<svg x="{x}" ', 1))
        x += w
    with open(out, "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{x}" height="{h}">\n' + "".join(parts) + "</svg>\n")


def velo_relative_pose(poses_file, calib_file, i, j):
    """Tr^-1 P_i^-1 P_j Tr (velodyne frame) as 12 row-major numbers, standard library only."""
    def mat(v):
        return [v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]]

    def mul(a, b):
        return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]

    def inv(m):  # rigid inverse
        rt = [[m[c][r] for c in range(3)] for r in range(3)]
        t = [-sum(rt[r][k] * m[k][3] for k in range(3)) for r in range(3)]
        return [rt[0] + [t[0]], rt[1] + [t[1]], rt[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]

    with open(poses_file) as f:
        lines = f.read().split("\n")
    tr = None
    with open(calib_file) as f:
        for line in f:
            if line.startswith("Tr:"):
                tr = mat([float(x) for x in line.split()[1:13]])
    Pi, Pj = (mat([float(x) for x in lines[k].split()]) for k in (i, j))
    T = mul(mul(inv(tr), mul(inv(Pi), Pj)), tr)
    return [T[r][c] for r in range(3) for c in range(4)]


def match_picture(args):
    """sp_match on real KITTI 00 frames 0 and 1, coloured by SemanticKITTI's pose; the SVG path or a reason."""
    kitti = os.path.join(args.shared, "kitti")
    a, b = (os.path.join(kitti, "sequences", "00", "velodyne", f"00000{k}.bin") for k in (0, 1))
    if not (os.path.exists(a) and os.path.exists(b)):
        return None, f"not made: {args.shared_label}/kitti absent"
    out = os.path.join(args.output, "match")
    os.makedirs(out, exist_ok=True)
    svg, js = os.path.join(out, "kitti00_0_1.svg"), os.path.join(out, "kitti00_0_1.json")
    cmd = [app(args, "sp_match"), a, b, "--svg", svg, "--json", js] + (["--weights", args.weights] if args.weights_flag else [])
    gt = os.path.join(kitti, "semantic_kitti_poses", "00.txt")
    calib = os.path.join(kitti, "sequences", "00", "calib.txt")
    if os.path.exists(gt) and os.path.exists(calib):
        with open(os.path.join(out, "gt_0_1.txt"), "w") as f:
            f.write(" ".join(f"{v:.9f}" for v in velo_relative_pose(gt, calib, 0, 1)) + "\n")
        cmd += ["--gt-pose", os.path.join(out, "gt_0_1.txt")]
    if not os.path.exists(js) and run(cmd, os.path.join(out, "sp_match.log")) != 0:
        return None, f"sp_match failed (see {out}/sp_match.log)"
    return svg, show(args, cmd)


# ---------------------------------------------------------------- the document

def runs_at_a_time(jobs):
    return f"{jobs} run{'' if jobs == 1 else 's'} at a time"


def write_doc(args, ctx):
    """docs/results.md: provenance, Tables 1-3 with KISS-ICP, rates, the real drive, figures."""
    doc_dir = os.path.dirname(os.path.abspath(args.doc))
    fig_dir = os.path.join(doc_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    p, seqs, deltas, systems = ctx["prov"], ctx["seqs"], ctx["deltas"], ctx["systems"]
    o = ["# Results", "",
         "The product's measured results, written by `scripts/run_experiments.py` from the outputs of one run; "
         "rerunning the command below regenerates this file and its figures (finished runs are cached under "
         f"`{rel(args.output)}`, each stamped with the hashes of its programs, weights and command: a rebuilt "
         "program or other weights rerun it).", "",
         "| | |", "|---|---|",
         f"| command | `{p['command']}` |",
         f"| commit | `{p['commit']}`" + (f" (uncommitted: {', '.join(p['changed'][:6])}"
                                         + (" ..." if len(p["changed"]) > 6 else "") + ")" if p["changed"] else "") + " |",
         f"| weights | `{p['weights']}` (sha256 `{p['weights_sha256']}`) |",
         f"| date | {p['date']} |",
         f"| machine | {p['machine']}; {runs_at_a_time(p['jobs'])}; load average {p['load']} (1/5/15 min) when "
         "this file was written |",
         f"| dataset | {p['dataset']} |",
         f"| peer | KISS-ICP: {ctx['kiss_absent'] or '`' + rel(args.kiss) + '` built by ' + args.shared_label + '/peers/build.sh'} |",
         ""]
    o += ["t_rel [%] / r_rel [deg/100 m] are the KITTI devkit metric (100-800 m segments; `sp_eval`); a mean is "
          "the average of the sequences' values, as in the paper. Paper rows are the paper's real-KITTI numbers "
          "(mean over 00-10), a reference, not a measurement of this run.", ""]
    o += summary_section(ctx)
    o += table1_section(args, ctx)
    o += ["## Odometry", "",
          "Per run: `" + show(args, odom_cmd(args, "ROOT", "FRONTEND", "NN", "D", "OUT")) + "` then `"
          + show(args, eval_cmd(args, "ROOT", "OUT", "NN", "OUT/NN_eval.json")) + "`; KISS-ICP: `"
          + show(args, kiss_cmd(args, "ROOT", "NN", "D", "OUT")) + "` (its defaults for KITTI: 100 m range, "
          "1 m voxels, no deskew, and its 0.205 deg vertical correction, which the simulator's scans need as "
          "KITTI's do: they reproduce that artefact), evaluated "
          "the same way. ROOT: " + rel(ctx["root"]) + ", OUT: " + rel(args.output) + "/runs/SYSTEM/dD. Every "
          "system runs with its default threads (at most 2).", ""]
    o += odometry_tables(ctx["res"], systems, seqs, deltas, ctx["kiss_absent"], heading="###")
    if ctx["res_exact"]:
        o += ["", "The same runs against the exact trajectory (`truth/NN.txt`, which the `kitti` level writes beside "
              "its reference): each system's own error, without the reference's (docs/realism.md). Per run: `"
              + show(args, exact_eval_cmd(args, "ROOT", "OUT", "NN", "OUT/NN_eval_exact.json"))
              + "`.", ""]
        o += odometry_tables(ctx["res_exact"], systems, seqs, deltas, ctx["kiss_absent"], heading="###", against=EXACT_TITLE)
    o += ["", "### Pipeline rate at delta 1", "",
          "Frames a second without I/O: `pipeline_hz` of sp_odom's `NN_summary.json` (features, front-end, "
          "mapping), KISS-ICP's printed `mean_ms_per_frame` (RegisterFrame); each system's rate as a ratio to "
          "KISS-ICP's. Measured anew by every run of the command, never cached: "
          + (f"frames 0-{args.rate_frames - 1}" if args.rate_frames > 0 else "no frames (`--rate-frames 0`)")
          + " of each sequence at delta 1, every system in turn, one program at a time (`--rate-frames`), so the "
          "ratios compare runs of one round. A load that changes during the round (other work on the machine: "
          "see the load average above) still scatters the per-sequence ratios; `scripts/rate_ratio.sh --repeat` "
          "gives medians of interleaved rounds.", ""]
    o += ctx["rate_lines"]
    o += [""] + real_section(args, ctx)
    o += [""] + figures_section(args, ctx, fig_dir)
    failed = ctx["failed"]
    if failed:
        o += ["", "## Runs that failed", "", "; ".join(failed)]
    with open(args.doc, "w") as f:
        f.write("\n".join(o) + "\n")


def summary_section(ctx):
    """One line a system: the mean t_rel / r_rel at every delta and the rate against KISS-ICP's."""
    seqs, deltas, systems, res, rates = ctx["seqs"], ctx["deltas"], ctx["systems"], ctx["res"], ctx["rates"]
    o = ["## Summary", "", f"Means over {', '.join(seqs)} (t_rel [%] / r_rel [deg/100 m]); rate at delta 1.", "",
         "| System | " + " | ".join(f"delta {d}" for d in deltas) + " | rate [Hz] | rate / KISS-ICP |",
         "|---|" + "---|" * (len(deltas) + 2)]
    for f in systems:
        hz, kiss = rates.get(f), rates.get(KISS)
        o.append(f"| {LABELS.get(f, f)} | " + " | ".join(pair(mean_of(res, f, seqs, d)) for d in deltas)
                 + f" | {fmt(hz, 1)} | {fmt(hz / kiss) if hz and kiss else '-'} |")
    if ctx["kiss_absent"]:
        o.append("| KISS-ICP | " + " | ".join(ctx["kiss_absent"] for _ in deltas) + " | - | - |")
    return o + [""]


def table1_section(args, ctx):
    o = ["## Table 1: registration", ""]
    if ctx["reg_cmd"] is None:
        return o + [ctx["reg_absent"], ""]
    md = os.path.join(args.output, "registration", "registration.md")
    if not os.path.exists(md):
        return o + ["not measured: sp_register_bench failed", ""]
    with open(md) as f:
        table = f.read().rstrip("\n").split("\n")
    o += [f"The paper's protocol (DeepVCP's): sequences {','.join(ctx['reg_seqs'])}, a source every 30 frames, "
          "every other frame within 5 m as target, every method from identity, errors against ground truth, "
          "recall at (2 m, 5 deg); times a pair on one core. Every method reads the scans with KITTI's 0.205 deg "
          "elevation artefact undone, as sp_odom and KISS-ICP do (`bench.methods.elevation_correction_deg`). "
          + (f"An even subsample of {args.reg_pairs} pairs a sequence. " if args.reg_pairs else "")
          + "Command: `" + show(args, ctx["reg_cmd"]) + "`.", ""]
    return o + table + [""]


def real_section(args, ctx):
    o = ["## A real drive: agreement with KISS-ICP (no ground truth)", ""]
    if not ctx["real"]:
        return o + [ctx["real_absent"]]
    for seq, rows in ctx["real"].items():
        o += [f"`{args.real_label}/sequences/{seq}` (real KITTI raw, Velodyne HDL-64E). It has no ground truth: "
              "the last column is the distance between a trajectory's last position and KISS-ICP's (delta 1) "
              "at the same frame, i.e. agreement between two odometries, **not accuracy**. Commands as above "
              f"with `--kitti-root {args.real_label}` (`--root` for KISS-ICP).", ""]
        o += real_table(rows) + [""]
        if ctx["kiss_absent"]:
            o += [f"End points to KISS-ICP: {ctx['kiss_absent']}.", ""]
    return o


def copy_fig(src, fig_dir, name):
    shutil.copyfile(src, os.path.join(fig_dir, name))
    return f"figures/{name}"


def figures_section(args, ctx, fig_dir):
    o = ["## Figures", ""]
    seqs, deltas, systems = ctx["seqs"], ctx["deltas"], ctx["systems"]
    pngs = []
    first = "07" if "07" in seqs else seqs[0]
    plots = {(s, d): os.path.join(args.output, "plots", f"{s}_d{d}.svg") for s in seqs for d in deltas}
    wide = [plots[(first, d)] for d in (deltas[0], deltas[-1]) if os.path.exists(plots[(first, d)])]
    if wide:
        both = os.path.join(args.output, "plots", f"trajectory_{first}.svg")
        side_by_side(sorted(set(wide), key=wide.index), both)
        png = os.path.join(fig_dir, f"trajectory_{first}.png")
        if to_png(both, png, width=1100):
            pngs.append(png)
            o += [f"![Sequence {first} at delta {deltas[0]} and {deltas[-1]}](figures/trajectory_{first}.png)", ""]
    o += ["Trajectories from above (camera x-z, like the paper's Figure 4), ground truth dashed, every system "
          "of the run (`sp_plot_trajectories`):", ""]
    o.append("| Seq. | " + " | ".join(f"delta {d}" for d in deltas) + " |")
    o.append("|---|" + "---|" * len(deltas))
    for s in seqs:
        row = [f"[{s} d{d}]({copy_fig(plots[(s, d)], fig_dir, f'{s}_d{d}.svg')})" if os.path.exists(plots[(s, d)])
               else "-" for d in deltas]
        o.append(f"| {s} | " + " | ".join(row) + " |")
    o += ["", f"Translation error against path length on {first} (`sp_eval --plots`, `tl.svg`; rotation in "
          "`rl.svg` of the run directory):", ""]
    o.append("| System | " + " | ".join(f"delta {d}" for d in deltas) + " |")
    o.append("|---|" + "---|" * len(deltas))
    for f in systems:
        row = []
        for d in deltas:
            tl = os.path.join(run_dir(args, f, d), f"{first}_plots", "tl.svg")
            row.append(f"[t_rel vs length]({copy_fig(tl, fig_dir, f'{first}_d{d}_tl_{f}.svg')})" if os.path.exists(tl) else "-")
        o.append(f"| {LABELS.get(f, f)} | " + " | ".join(row) + " |")
    o += ["", "The match picture (the paper's Figure 3) of a real pair, KITTI 00 frames 0 and 1: scan A grey, scan B "
          "mapped into A in light blue, match lines green when within 0.5 m under SemanticKITTI's pose, red "
          "otherwise.", ""]
    svg, how = ctx["match"]
    if svg is None:
        o.append(how)
    else:
        j = load_json(os.path.splitext(svg)[0] + ".json") or {}
        if "correct_matches" in j:
            o += [f"Status {j['status']}: {j['matches']} matches kept, {j['correct_matches']} of them correct (their "
                  "lines are short, B being drawn through the true pose), "
                  f"{j['matches'] - j['correct_matches']} wrong (the long red lines), {j['inliers']} inliers of the "
                  "robust pose fit.", ""]
        png = os.path.join(fig_dir, "match_kitti00.png")
        name = copy_fig(svg, fig_dir, "match_kitti00.svg") if os.path.getsize(svg) < 200_000 else None
        if to_png(svg, png, width=640):
            pngs.append(png)
            o.append("![StickyPillars matches on KITTI 00, frames 0 and 1](figures/match_kitti00.png)")
        elif name:
            o.append(f"![StickyPillars matches on KITTI 00, frames 0 and 1]({name})")
        else:
            o.append(f"The picture (`{rel(svg)}`, {os.path.getsize(svg) // 1000} kB) is too large to copy beside the "
                     "document as SVG, and its PNG copy needs rsvg-convert.")
        o += ["", f"Command: `{how}`."]
    if not shutil.which("rsvg-convert"):
        o += ["", "PNG copies not made: rsvg-convert missing (`scripts/setup.sh --with-docs`)."]
        print("note: rsvg-convert missing, no PNG copies (scripts/setup.sh --with-docs installs librsvg2-bin)")
    for png in pngs:
        if os.path.getsize(png) > 200_000:
            print(f"note: {png} is {os.path.getsize(png) // 1000} KB")
    return o


# ---------------------------------------------------------------- main

def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kitti-root", default=os.environ.get("SP_KITTI_ROOT", ""))
    ap.add_argument("--seqs", default=DEFAULT_SEQS)
    ap.add_argument("--deltas", default=DEFAULT_DELTAS)
    ap.add_argument("--frontends", default=DEFAULT_FRONTENDS)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--output", default="results/experiments")
    ap.add_argument("--build", default="build")
    ap.add_argument("--sim-frames", type=int, default=0, help="frames of generated sequences (0: default)")
    ap.add_argument("--doc", default=None,
                    help="results document to write (default: docs/results.md on the default set, none otherwise)")
    ap.add_argument("--no-doc", action="store_true", help="write no results document")
    ap.add_argument("--shared", default=os.path.join(REPO, "..", "shared"),
                    help="shared material: peers/ (KISS-ICP), kitti/ (match picture), kitti_raw/ (real drive)")
    ap.add_argument("--peers-build", default="/tmp/sp-peers", help="where KISS-ICP is built (kiss_kitti)")
    ap.add_argument("--weights", default=os.path.join(REPO, "models", "stickypillars.safetensors"),
                    help="StickyPillars weights (default: the shipped models/stickypillars.safetensors)")
    ap.add_argument("--reg-pairs", type=int, default=40, help="Table 1: pairs a sequence (even subsample; 0: all)")
    ap.add_argument("--reg-methods", default="icp_p2p,icp_p2plane,gicp,ndt,loam,stickypillars")
    ap.add_argument("--no-registration", action="store_true", help="leave Table 1 out")
    ap.add_argument("--rate-frames", type=int, default=200,
                    help="the rate round: frames 0..N-1 of each sequence, every system in turn (0: not measured)")
    ap.add_argument("--real-seqs", default="81", help="real drives without ground truth under SHARED/kitti_raw")
    ap.add_argument("--real-deltas", default="1,5,10")
    args = ap.parse_args()
    try:
        args.seq_list = [s.strip() for s in args.seqs.split(",") if s.strip()]
        args.delta_list = [int(d) for d in args.deltas.split(",") if d.strip()]
        args.real_deltas = [int(d) for d in args.real_deltas.split(",") if d.strip()]
    except ValueError as e:
        ap.error(f"--deltas / --real-deltas take comma-separated integers ({e})")
    if not args.seq_list or not args.delta_list or min(args.delta_list + args.real_deltas + [1]) < 1:
        ap.error("--seqs and --deltas need at least one entry; deltas are >= 1")
    if args.jobs < 1 or args.reg_pairs < 0 or args.rate_frames < 0:
        ap.error("--jobs >= 1, --reg-pairs >= 0 and --rate-frames >= 0")
    if not os.path.exists(app(args, "sp_odom")):
        ap.error(f"{app(args, 'sp_odom')} missing: build first (cmake --build {args.build}) or pass --build DIR")
    args.weights_flag = os.path.abspath(args.weights) != os.path.join(REPO, "models", "stickypillars.safetensors")
    if args.weights_flag and not os.path.exists(args.weights):
        ap.error(f"--weights {args.weights}: no such file")
    default_set = (not args.kitti_root and args.seqs == DEFAULT_SEQS and args.deltas == DEFAULT_DELTAS
                   and args.frontends == DEFAULT_FRONTENDS)
    if args.no_doc:
        args.doc = None
    elif args.doc is None and default_set:
        args.doc = os.path.join(REPO, "docs", "results.md")
    args.shared = os.path.normpath(args.shared)
    args.shared_label = "../shared" if args.shared == os.path.normpath(os.path.join(REPO, "..", "shared")) else args.shared
    args.kiss = os.path.join(args.peers_build, "kiss_kitti")
    args.real_root = os.path.join(args.shared, "kitti_raw")
    args.real_label = f"{args.shared_label}/kitti_raw"
    return args


def main():
    args = parse_args()
    seqs, deltas = args.seq_list, args.delta_list
    frontends = [f.strip() for f in args.frontends.split(",") if f.strip()]
    os.makedirs(args.output, exist_ok=True)
    root = args.kitti_root or os.path.join(args.build, "sim_kitti")
    simulate(args, root, seqs)
    args.real_kitti = not os.path.exists(os.path.join(root, "sequences", seqs[0], "simulator.yaml"))
    available = probe_frontends(args, root, seqs[0], frontends)

    kiss_absent = build_peers(args)
    if kiss_absent:
        print(f"KISS-ICP {kiss_absent}", flush=True)
    systems = available + ([] if kiss_absent else [KISS])

    jobs = [(f, s, d) for f in systems for s in seqs for d in deltas]
    reg_seqs = [s for s in seqs if s in REG_SEQS]
    reg_methods = [m for m in args.reg_methods.split(",") if m and (m != "stickypillars" or "stickypillars" in available)]
    reg_cmd, reg_absent = None, ""
    if args.no_registration:
        reg_absent = "not measured: --no-registration"
    elif not reg_seqs:
        reg_absent = f"not measured: no registration test sequence ({','.join(REG_SEQS)}) among --seqs"
    else:
        reg_cmd = registration_cmd(args, root, reg_seqs, reg_methods)
    real_seqs = [s for s in args.real_seqs.split(",") if s.strip()]
    real_jobs = []
    real_absent = ""
    if not real_seqs:
        real_absent = "not measured: --real-seqs empty"
    elif not os.path.isdir(args.real_root):
        real_absent = f"not measured: {args.real_label} absent"
    else:
        real_jobs = [(f, s, d) for s in real_seqs for f in systems for d in real_deltas(args, s)]

    status = {}
    total = len(jobs) + len(real_jobs) + (reg_cmd is not None)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(registration_run, args, reg_cmd,
                                  [f for s in reg_seqs for f in sequence_inputs(root, s)])] if reg_cmd else []  # the longest first
        futures += [pool.submit(one_run, args, root, f, s, d) for f, s, d in jobs]
        futures += [pool.submit(real_run, args, f, s, d) for f, s, d in real_jobs]
        for k, fut in enumerate(cf.as_completed(futures), 1):
            f, s, d, st = fut.result()
            status[(f, s, d)] = st
            what = "registration benchmark" if f == "registration" else f"{f} seq {s} delta {d}"
            print(f"[{k}/{total}] {what}: {st}", flush=True)

    res, res_exact = {}, {}
    for f, s, d in jobs:
        for table, name in ((res, "eval"), (res_exact, "eval_exact")):
            j = load_json(os.path.join(run_dir(args, f, d), f"{s}_{name}.json"))
            if j:
                table[(f, s, d)] = (j["t_rel"], j["r_rel"], j["segments"])

    lines = [f"# Experiments on {root}", "",
             "t_rel [%] / r_rel [deg/100 m] by the KITTI devkit metric (100-800 m segments); the mean is the "
             "average of the sequences' values, as in the paper's tables.", ""]
    lines += odometry_tables(res, systems, seqs, deltas, "")
    if res_exact:
        lines += [""] + odometry_tables(res_exact, systems, seqs, deltas, "", against=EXACT_TITLE)
    if args.rate_frames > 0:
        rate_round(args, root, systems, seqs)
    rate_lines, rates = (rate_table(args, systems, seqs, kiss_absent) if args.rate_frames > 0
                         else (["not measured: --rate-frames 0"], {}))
    lines += ["", "## Pipeline rate at delta 1", ""] + rate_lines
    failed = [f"{f} {s} d{d}: {st}" for (f, s, d), st in sorted(status.items()) if st not in ("done", "cached")]
    if failed:
        lines += ["", "Runs that failed: " + "; ".join(failed)]
    with open(os.path.join(args.output, "tables.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    real = {s: real_agreement(args, systems, s, real_deltas(args, s)) for s in real_seqs} if real_jobs else {}
    with open(os.path.join(args.output, "summary.json"), "w") as fh:
        json.dump({"root": root,
                   "runs": [dict({"frontend": f, "sequence": s, "delta": d, "t_rel": v[0], "r_rel": v[1], "segments": v[2]},
                                 **({"t_rel_exact": res_exact[(f, s, d)][0], "r_rel_exact": res_exact[(f, s, d)][1]}
                                    if (f, s, d) in res_exact else {}))
                            for (f, s, d), v in sorted(res.items())],
                   "rates_hz_delta1": rates,
                   "registration": load_json(os.path.join(args.output, "registration", "registration.json")),
                   "real": {s: [{"system": r[0], "delta": r[1], "poses": r[2], "last_frame": r[3],
                                 "path_length_m": r[4], "end_point_to_kiss_d1_m": r[5]} for r in rows]
                            for s, rows in real.items()}}, fh, indent=2)

    plot_trajectories(args, root, systems, seqs, deltas, res)
    print("\n".join(lines))
    print(f"\nwritten: {args.output}/tables.md, summary.json, plots/*.svg")
    if args.doc:
        ctx = {"prov": provenance(args, root), "root": root, "seqs": seqs, "deltas": deltas, "systems": systems, "res": res,
               "res_exact": res_exact,
               "kiss_absent": kiss_absent, "reg_cmd": reg_cmd, "reg_absent": reg_absent, "reg_seqs": reg_seqs,
               "rate_lines": rate_lines, "rates": rates, "real": real, "real_absent": real_absent, "failed": failed,
               "match": match_picture(args)}
        write_doc(args, ctx)
        print(f"written: {args.doc} (figures in {os.path.join(os.path.dirname(os.path.abspath(args.doc)), 'figures')})")
    return 1 if failed else 0


def plot_trajectories(args, root, systems, seqs, deltas, res):
    """plots/NN_dD.svg: ground truth and every system of the run per sequence and delta."""
    os.makedirs(os.path.join(args.output, "plots"), exist_ok=True)
    for s in seqs:
        for d in deltas:
            cmd = [app(args, "sp_plot_trajectories"), "--gt", os.path.join(root, "poses", f"{s}.txt"),
                   "--output", os.path.join(args.output, "plots", f"{s}_d{d}.svg"), "--title", f"Sequence {s}, delta {d}"]
            have = [f for f in systems if (f, s, d) in res]
            for f in have:
                out = run_dir(args, f, d)
                cmd += ["--result", os.path.join(out, f"{s}.txt"), "--frames", os.path.join(out, f"{s}_frames.txt"),
                        "--label", LABELS.get(f, f)]
            if have:
                subprocess.run(cmd, stdout=subprocess.DEVNULL)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Pair fidelity: are simulated scan pairs as hard to register as real ones at the same displacement?

The same pairs of each set are registered from identity by three methods, and scored against the set's
reference (a pair is right when it is returned and is < 2 m and < 5 deg off):
  sp    StickyPillars: the C++ matcher through `_spcore.Matcher` (the one sp_match runs; shipped weights);
  gicp  PCL GICP: `sp_register_bench --by-displacement --methods gicp` (its pair selection is the one below);
  kiss  KISS-ICP's step: `kiss_kitti --first i --skip j-i --last j` (2 frames, zero-velocity guess), its
        camera-frame pose taken to the LiDAR frame through the sequence's Tr (Tr^-1 * P_i^-1 * P_j * Tr).
Pair sets (every set's pairs: all pairs i < j closer than the last --bins edge, binned by --sample-bin
(1 m) of reference displacement and evenly subsampled to the set's count a bin, as sp_register_bench draws
them; 1 m rather than 2 m so that a 2 m bin holds pairs of both frame offsets that fall in it):
  real00       ../shared/kitti 00, scans 0-2 (3 pairs) against SemanticKITTI's poses (~3 cm / 0.1 deg);
  real81       ../shared/kitti_raw 81 (22 scans, 0.8 m a frame) against the pseudo ground truth
               `sp_pseudo_gt ../shared/kitti_raw --seq 81 --chain gicp --refine --output build/ref/pgt`;
  urban        simulated urban street along KITTI 00's first 40 poses (sp_simulate --seq 50 --seed 5150),
               against the simulator's exact poses;
  residential  the same trajectory, residential profile (--seq 51 --seed 5151);
  urban_pgt    the urban pairs against a pseudo ground truth made of the simulated scans exactly as 81's is,
               so that the effect of the reference on the measured errors shows.
Also measured: the pseudo ground truth's own error against the truth (simulated urban, and real 00 against
SemanticKITTI), per bin.

usage: /usr/bin/python3 scripts/pair_fidelity.py [--out build/pair_fidelity] [--sets real00,real81,...]
         [--methods sp,gicp,kiss] [--sim-pairs-per-bin 6] [--real-pairs-per-bin 0] [--sample-bin 1]
         [--bins 0,2,4,8,12,18]
         [--bin-dir build/apps] [--spcore-dir build/training] [--kiss /tmp/sp-peers/kiss_kitti]
         [--pgt81 build/ref/pgt/poses/81.txt] [--shared ../shared] [--weights models/stickypillars.safetensors]
         [--fresh]
Missing inputs that the project makes (the simulated worlds, the pseudo ground truths, the 3-pose
SemanticKITTI file) are made first, each command printed. Rows (one a pair and method, JSON) are appended
to OUT/rows.jsonl as they are produced; a rerun skips the pairs already there (--fresh starts over).
The table is printed and written to OUT/table.md. Everything runs on one thread (OMP_NUM_THREADS=1).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from kitti_poses import read_pose_rows  # noqa: E402
import odometry_runs  # noqa: E402

PROG = "pair_fidelity.py"
RIGHT_T_M = 2.0    # the paper's recall thresholds (Table 1), as sp_register_bench and pair_sweep.py
RIGHT_R_DEG = 5.0
NEAR_M = 0.3       # m: the second table's tighter count
METHODS = ("sp", "gicp", "kiss")
METHOD_NAMES = {"sp": "StickyPillars", "gicp": "GICP (PCL)", "kiss": "KISS-ICP step"}
SET_NAMES = {"real00": "real 00 / SemanticKITTI", "real81": "real 81 / pseudo-GT", "urban": "sim urban / truth",
             "residential": "sim residential / truth", "urban_pgt": "sim urban / pseudo-GT"}
ALL_SETS = ("real00", "real81", "urban", "residential", "urban_pgt")
SIM = {"urban": ("50", "urban", 5150), "residential": ("51", "residential", 5151)}
SIM_FRAMES = 40


# ---- pure helpers (tests: training/tests/test_pair_fidelity.py) ----

def pose_matrices(rows):
    """KITTI pose rows (12 numbers, row-major 3 x 4) -> list of 4 x 4."""
    out = []
    for r in rows:
        T = np.eye(4)
        T[:3, :4] = np.asarray(r, dtype=float).reshape(3, 4)
        out.append(T)
    return out


def read_calib_tr(path):
    """Tr (LiDAR -> camera 0) of a KITTI calib.txt as 4 x 4; exits naming the file when it or Tr is missing."""
    if not os.path.exists(path):
        sys.exit(f"{PROG}: {path}: no such calibration file")
    with open(path) as f:
        for line in f:
            if line.startswith("Tr:"):
                v = line.split()[1:]
                if len(v) != 12:
                    sys.exit(f"{PROG}: {path}: Tr has {len(v)} numbers, expected 12")
                return pose_matrices([[float(x) for x in v]])[0]
    sys.exit(f"{PROG}: {path}: no 'Tr:' line")


def lidar_poses(camera_poses, Tr):
    """Camera-frame poses P_i -> LiDAR-frame poses Tr^-1 * P_i * Tr (so that relative poses are
    Tr^-1 * P_i^-1 * P_j * Tr)."""
    Ti = np.linalg.inv(Tr)
    return [Ti @ P @ Tr for P in camera_poses]


def relative(Pi, Pj):
    return np.linalg.inv(Pi) @ Pj


def pair_errors(T_est, T_ref):
    """(translation error m, rotation error deg): |t_est - t_ref| and the angle of R_est^T R_ref (the same
    as sp_register_bench's 2 asin(|R - R_ref|_F / sqrt 8) and pair_sweep.py's)."""
    te = float(np.linalg.norm(T_est[:3, 3] - T_ref[:3, 3]))
    c = (np.trace(T_est[:3, :3].T @ T_ref[:3, :3]) - 1.0) / 2.0
    return te, math.degrees(math.acos(max(-1.0, min(1.0, c))))


def yaw_and_tilt_error_deg(T_est, T_ref):
    """The rotation error split (as training/sptrain/metrics.py's): |yaw| about z and the tilt, the angle
    between the two z axes (roll and pitch together), degrees."""
    dR = T_ref[:3, :3].T @ T_est[:3, :3]
    yaw = math.degrees(math.atan2(dR[1, 0] - dR[0, 1], dR[0, 0] + dR[1, 1]))
    return abs(yaw), math.degrees(math.acos(max(-1.0, min(1.0, dR[2, 2]))))


def signed_pitch_deg(T_est, T_ref):
    """Signed pitch of R_ref^T R_est (about the LiDAR's y axis; exact for a pure pitch), degrees: unlike the
    tilt, a bias shared by the pairs shows in its mean."""
    dR = T_ref[:3, :3].T @ T_est[:3, :3]
    return math.degrees(math.atan2(dR[0, 2] - dR[2, 0], dR[0, 0] + dR[2, 2]))


def length_bias_percent(T_ests, T_refs):
    """Step length bias: sum(|t_est| - |t_ref|) / sum(|t_ref|), percent (pair_sweep.py's step length)."""
    num = sum(np.linalg.norm(a[:3, 3]) - np.linalg.norm(b[:3, 3]) for a, b in zip(T_ests, T_refs))
    den = sum(np.linalg.norm(b[:3, 3]) for b in T_refs)
    return 100.0 * num / den if den > 0 else None


def is_right(ok, trans_m, rot_deg):
    return bool(ok and trans_m < RIGHT_T_M and rot_deg < RIGHT_R_DEG)


def bin_index(d, edges):
    """Index k of the report bin [edges[k], edges[k+1]) holding displacement d, None outside."""
    for k in range(len(edges) - 1):
        if edges[k] <= d < edges[k + 1]:
            return k
    return None


def bin_label(edges, k):
    return f"{edges[k]:g}-{edges[k + 1]:g} m"


def select_pairs(positions, bin_width, max_displacement, per_bin):
    """sp_register_bench's select_displacement_pairs: every pair s < t closer than max_displacement, in
    bins of bin_width; of a bin of n pairs (in (s, t) order) the k = min(n, per_bin) at (2i+1)n/(2k).
    Returns (s, t, displacement) ordered by bin, then as drawn."""
    nb = max(1, int(math.ceil(max_displacement / bin_width - 1e-9)))
    bins = [[] for _ in range(nb)]
    p = np.asarray(positions, dtype=float)
    for s in range(len(p)):
        for t in range(s + 1, len(p)):
            d = float(np.linalg.norm(p[t] - p[s]))
            if d >= max_displacement:
                continue
            bins[min(nb - 1, int(d / bin_width))].append((s, t, d))
    out = []
    for b in bins:
        n = len(b)
        k = min(n, per_bin)
        out += [b[(2 * i + 1) * n // (2 * k)] for i in range(k)]
    return out


def summarize(rows):
    """(right, total, mean translation error cm, mean rotation error deg over the right ones)."""
    right = [r for r in rows if r["right"]]
    if not right:
        return 0, len(rows), None, None
    return (len(right), len(rows), 100.0 * sum(r["trans_err_m"] for r in right) / len(right),
            sum(r["rot_err_deg"] for r in right) / len(right))


# ---- running ----

def need(path, what, hint=""):
    if not os.path.exists(path):
        sys.exit(f"{PROG}: {path}: no such {what}" + (f" ({hint})" if hint else ""))
    return path


def run(cmd, log=True, **kw):
    if log:
        print("$ " + " ".join(cmd), file=sys.stderr, flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if p.returncode != 0:
        sys.exit(f"{PROG}: {cmd[0]} failed ({p.returncode}):\n{p.stdout[-3000:]}")
    return p.stdout


def n_scans(root, seq):
    d = os.path.join(root, "sequences", seq, "velodyne")
    need(d, "scan folder")
    n = len([f for f in os.listdir(d) if f.endswith(".bin")])
    if n < 2:
        sys.exit(f"{PROG}: {d}: {n} scans, a pair needs 2")
    return n


def make_pgt(args, root, seq, out_dir):
    path = os.path.join(out_dir, "poses", f"{seq}.txt")
    if not os.path.exists(path):
        run([os.path.join(args.bin_dir, "sp_pseudo_gt"), root, "--seq", seq, "--chain", "gicp", "--refine",
             "--output", out_dir, "--quiet"])
    return need(path, "pseudo ground truth")


def prepare_sets(args):
    """set name -> dict(root, seq, ref (camera-frame pose file, one pose a scan), Tr, truth)."""
    shared = args.shared
    kitti_poses00 = os.path.join(shared, "kitti", "poses", "00.txt")
    sets = {}
    for name in args.sets:
        if name == "real00":
            root = os.path.join(shared, "kitti")
            n = n_scans(root, "00")
            sem = need(os.path.join(shared, "kitti", "semantic_kitti_poses", "00.txt"), "pose file")
            ref = os.path.join(args.out, "ref", "00_semantic_first.txt")
            rows = read_pose_rows(sem, PROG)
            if len(rows) < n:
                sys.exit(f"{PROG}: {sem}: {len(rows)} poses for {n} scans")
            os.makedirs(os.path.dirname(ref), exist_ok=True)
            with open(ref, "w") as f:  # sp_register_bench wants one pose a scan
                f.writelines(" ".join(repr(x) for x in r) + "\n" for r in rows[:n])
            sets[name] = dict(root=root, seq="00", ref=ref)
        elif name == "real81":
            root = os.path.join(shared, "kitti_raw")
            n_scans(root, "81")
            if not os.path.exists(args.pgt81):
                out_dir = os.path.dirname(os.path.dirname(args.pgt81))
                make_pgt(args, root, "81", out_dir)
            sets[name] = dict(root=root, seq="81", ref=need(args.pgt81, "pseudo ground truth"))
        elif name in SIM or name == "urban_pgt":
            seq, profile, seed = SIM["urban" if name == "urban_pgt" else name]
            root = os.path.join(args.out, "sim")
            if not os.path.exists(os.path.join(root, "poses", f"{seq}.txt")):
                run([os.path.join(args.bin_dir, "sp_simulate"), "--output", root, "--seq", seq, "--frames",
                     str(SIM_FRAMES), "--profile", profile, "--seed", str(seed), "--poses", need(kitti_poses00, "pose file"),
                     "--realism", args.realism, "--threads", "1", "--quiet"])
            ref = odometry_runs.exact_trajectory(root, seq)  # pair errors against the exact trajectory
            if name == "urban_pgt":
                ref = make_pgt(args, root, seq, os.path.join(args.out, "ref", f"pgt_sim{seq}"))
            sets[name] = dict(root=root, seq=seq, ref=ref)
        else:
            sys.exit(f"{PROG}: unknown set '{name}' (sets: {', '.join(ALL_SETS)})")
    for name, s in sets.items():
        s["Tr"] = read_calib_tr(os.path.join(s["root"], "sequences", s["seq"], "calib.txt"))
        n = n_scans(s["root"], s["seq"])
        P = pose_matrices(read_pose_rows(s["ref"], PROG))
        if len(P) < n:
            sys.exit(f"{PROG}: {s['ref']}: {len(P)} poses for {n} scans")
        s["L"] = lidar_poses(P[:n], s["Tr"])
        per_bin = args.real_pairs_per_bin if name.startswith("real") else args.sim_pairs_per_bin
        s["per_bin"] = per_bin if per_bin > 0 else 1000000
        s["pairs"] = select_pairs([T[:3, 3] for T in s["L"]], args.sample_bin, args.bins[-1], s["per_bin"])
    return sets


class Rows:
    """OUT/rows.jsonl: appended a row at a time; keys (set, method, source, target) already there are done.
    Estimates are cached by (root, seq, method, source, target) so that another reference of the same
    scans does not register them again."""

    def __init__(self, path, fresh):
        self.path = path
        self.rows = {}
        self.estimates = {}
        if fresh and os.path.exists(path):
            os.remove(path)
        if os.path.exists(path):
            with open(path) as f:
                for n, line in enumerate(f, 1):
                    if not line.strip():
                        continue
                    try:
                        r = json.loads(line)
                    except json.JSONDecodeError:
                        sys.exit(f"{PROG}: {path}:{n}: not JSON (delete the file or run with --fresh)")
                    self._keep(r)
        self.f = open(path, "a")

    def _keep(self, r):
        self.rows[(r["set"], r["method"], r["source"], r["target"])] = r
        if r.get("T_est") is not None:
            self.estimates[(r["root"], r["seq"], r["method"], r["source"], r["target"])] = (r["ok"], r["status"], r["T_est"], r.get("seconds"))

    def has(self, sname, method, s, t):
        return (sname, method, s, t) in self.rows

    def add(self, r):
        self._keep(r)
        self.f.write(json.dumps(r) + "\n")
        self.f.flush()


def make_row(sname, S, method, s, t, d, ok, status, T_est=None, te=None, re=None, seconds=None):
    if T_est is not None:
        te, re = pair_errors(T_est, relative(S["L"][s], S["L"][t]))
    if not ok:
        te = re = None
    return dict(set=sname, root=S["root"], seq=S["seq"], method=method, source=s, target=t, displacement_m=round(d, 4),
                ok=bool(ok), status=status, right=bool(ok) and is_right(ok, te, re),
                trans_err_m=te, rot_err_deg=re,
                T_est=None if T_est is None else [float(x) for x in np.asarray(T_est).reshape(-1)], seconds=seconds)


def run_sp(args, sname, S, rows, state):
    todo = [p for p in S["pairs"] if not rows.has(sname, "sp", p[0], p[1])]
    if not todo:
        return
    if "matcher" not in state:
        sys.path.insert(0, args.spcore_dir)
        try:
            import _spcore
        except ImportError as e:
            sys.exit(f"{PROG}: _spcore not found in {args.spcore_dir} ({e}; build the target _spcore or give --spcore-dir)")
        state["c"] = _spcore
        state["matcher"] = _spcore.Matcher(need(args.weights, "weight file"), args.config)
        state["seqs"] = {}
    c, m = state["c"], state["matcher"]
    key = (S["root"], S["seq"])
    if key not in state["seqs"]:
        state["seqs"][key] = c.Sequence(S["root"], S["seq"])
    q = state["seqs"][key]
    for s, t, d in todo:
        if reuse_estimate(rows, sname, S, "sp", s, t, d):
            continue
        t0 = time.time()
        # KITTI's elevation artefact undone, as sp_register_bench's GICP and KISS-ICP read the scans
        r = m.match(c.correct_elevation(q.cloud(s)), c.correct_elevation(q.cloud(t)))
        sec = time.time() - t0
        rows.add(make_row(sname, S, "sp", s, t, d, r["status"] == "ok", r["status"], np.asarray(r["T_a_b"]), seconds=round(sec, 3)))


def binned_pairs(args, sets):
    """(set name, set, bin index, the set's pairs in that bin) for every non-empty bin, in table order."""
    for sname in args.sets:
        S = sets[sname]
        for k in range(len(args.bins) - 1):
            pairs = [p for p in S["pairs"] if bin_index(p[2], args.bins) == k]
            if pairs:
                yield sname, S, k, pairs


def reuse_estimate(rows, sname, S, method, s, t, d):
    """Adds the row of pair (s, t) from an estimate an earlier run made of the same scans; False if none."""
    cached = rows.estimates.get((S["root"], S["seq"], method, s, t))
    if not cached:
        return False
    ok, status, T, sec = cached
    rows.add(make_row(sname, S, method, s, t, d, ok, status, np.array(T).reshape(4, 4), seconds=sec))
    return True


def run_kiss(args, sname, S, rows):
    todo = [p for p in S["pairs"] if not rows.has(sname, "kiss", p[0], p[1])]
    if not todo:
        return
    need(args.kiss, "KISS-ICP driver", "bash ../shared/peers/build.sh /tmp/sp-peers builds it")
    tmp = os.path.join(args.out, "kiss_pair.txt")
    Ti = np.linalg.inv(S["Tr"])
    for s, t, d in todo:
        if reuse_estimate(rows, sname, S, "kiss", s, t, d):
            continue
        if os.path.exists(tmp):
            os.remove(tmp)
        t0 = time.time()
        p = subprocess.run([args.kiss, "--root", S["root"], "--seq", S["seq"], "--first", str(s), "--skip", str(t - s),
                            "--last", str(t), "--out", tmp, "--threads", "1"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        sec = round(time.time() - t0, 3)
        P = pose_matrices(read_pose_rows(tmp, PROG)) if p.returncode == 0 and os.path.exists(tmp) else []
        if len(P) != 2:
            rows.add(make_row(sname, S, "kiss", s, t, d, False, f"failed rc {p.returncode}", seconds=sec))
            continue
        T = Ti @ np.linalg.inv(P[0]) @ P[1] @ S["Tr"]
        rows.add(make_row(sname, S, "kiss", s, t, d, True, "ok", T, seconds=sec))


def run_gicp(args, sname, S, rows):
    if all(rows.has(sname, "gicp", s, t) for s, t, _ in S["pairs"]):
        return
    out = os.path.join(args.out, "gicp", sname)
    run([os.path.join(args.bin_dir, "sp_register_bench"), "--by-displacement", "--kitti-root", S["root"], "--seqs",
         S["seq"], "--poses", S["ref"], "--methods", "gicp", "--bin-width", str(args.sample_bin), "--max-displacement",
         str(args.bins[-1]), "--pairs-per-bin", str(S["per_bin"]), "--threads", "1", "--quiet", "--output", out])
    path = need(os.path.join(out, f"displacement_{S['seq']}.csv"), "sp_register_bench CSV")
    got = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["method"] == "gicp":
                got[(int(r["source"]), int(r["target"]))] = r
    want = {(s, t) for s, t, _ in S["pairs"]}
    if set(got) != want:
        sys.exit(f"{PROG}: {path}: sp_register_bench drew other pairs than this script "
                 f"({len(set(got) - want)} extra, {len(want - set(got))} missing)")
    for s, t, d in S["pairs"]:
        if rows.has(sname, "gicp", s, t):
            continue
        r = got[(s, t)]
        ok = r["ok"] == "1"
        rows.add(make_row(sname, S, "gicp", s, t, d, ok, "ok" if ok else "refused", te=float(r["trans_err_m"]),
                          re=float(r["rot_err_deg"]), seconds=round(float(r["runtime_ms"]) / 1000, 3)))


def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def table(args, sets, rows):
    methods = args.methods
    head = "| pair set | bin | pairs | mean d [m] |" + "".join(
        f" {METHOD_NAMES[m]}: right | t [cm] | r [deg] |" for m in methods)
    lines = [head, "|" + "---|" * (4 + 3 * len(methods))]
    for sname, S, k, pairs in binned_pairs(args, sets):
        cells = []
        for m in methods:
            rr = [rows.rows[(sname, m, s, t)] for s, t, _ in pairs if (sname, m, s, t) in rows.rows]
            right, total, tcm, rdeg = summarize(rr)
            cells.append(f" {right}/{total} | {fmt(tcm, '.1f')} | {fmt(rdeg, '.3f')} |")
        dm = sum(p[2] for p in pairs) / len(pairs)
        lines.append(f"| {SET_NAMES[sname]} | {bin_label(args.bins, k)} | {len(pairs)} | {dm:.1f} |" + "".join(cells))
    return "\n".join(lines) + "\n"


def split_table(args, sets, rows):
    """A second look at the same rows: pairs within NEAR_M (and 5 deg), which the 2 m threshold does not
    tell from a pose stuck at zero motion on a pair < 2 m apart; and, for the methods that return a pose
    (sp, kiss), the right pairs' step length bias, rotation error split into yaw and tilt, and signed pitch."""
    methods = args.methods
    head, n = "| pair set | bin |", 2
    for m in methods:
        head += f" {METHOD_NAMES[m]}: < {NEAR_M:g} m |"
        n += 1
        if m != "gicp":
            head += " length [%] | yaw [deg] | tilt [deg] | pitch [deg] |"
            n += 4
    lines = [head, "|" + "---|" * n]
    for sname, S, k, pairs in binned_pairs(args, sets):
        line = f"| {SET_NAMES[sname]} | {bin_label(args.bins, k)} |"
        for m in methods:
            rr = [rows.rows[(sname, m, s, t)] for s, t, _ in pairs if (sname, m, s, t) in rows.rows]
            near = sum(1 for r in rr if r["ok"] and r["trans_err_m"] < NEAR_M and r["rot_err_deg"] < RIGHT_R_DEG)
            line += f" {near}/{len(rr)} |"
            if m == "gicp":
                continue
            right = [r for r in rr if r["right"] and r.get("T_est")]
            if not right:
                line += " - | - | - | - |"
                continue
            E = [np.array(r["T_est"]).reshape(4, 4) for r in right]
            G = [relative(S["L"][r["source"]], S["L"][r["target"]]) for r in right]
            yt = [yaw_and_tilt_error_deg(a, b) for a, b in zip(E, G)]
            line += (f" {length_bias_percent(E, G):+.2f} | {np.mean([y for y, _ in yt]):.3f} |"
                     f" {np.mean([t for _, t in yt]):.3f} | {np.mean([signed_pitch_deg(a, b) for a, b in zip(E, G)]):+.3f} |")
        lines.append(line)
    return "\n".join(lines) + "\n"


def reference_table(args, sets):
    """The pseudo ground truth's own error, pair by pair, where a better reference exists: the simulated
    urban world (truth) and real 00 (SemanticKITTI)."""
    lines = ["| pseudo-GT against | bin | pairs | mean t [cm] | max t [cm] | mean r [deg] | max r [deg] |",
             "|---|---|---|---|---|---|---|"]
    checks = []
    if "urban_pgt" in sets:
        S = sets["urban_pgt"]
        truth = os.path.join(S["root"], "poses", f"{S['seq']}.txt")
        checks.append(("sim urban: truth", S, truth, S["pairs"]))
    if "real00" in sets:
        S = sets["real00"]
        pgt = make_pgt(args, S["root"], S["seq"], os.path.join(args.out, "ref", "pgt_real00"))
        checks.append(("real 00: SemanticKITTI", dict(S, ref=pgt), S["ref"], S["pairs"]))
    for label, S, better, pairs in checks:
        n = len(S["L"])
        P = lidar_poses(pose_matrices(read_pose_rows(S["ref"], PROG))[:n], S["Tr"])
        G = lidar_poses(pose_matrices(read_pose_rows(better, PROG))[:n], S["Tr"])
        for k in range(len(args.bins) - 1):
            e = [pair_errors(relative(P[s], P[t]), relative(G[s], G[t])) for s, t, d in pairs
                 if bin_index(d, args.bins) == k]
            if e:
                te, re = [x[0] for x in e], [x[1] for x in e]
                lines.append(f"| {label} | {bin_label(args.bins, k)} | {len(e)} | {100 * np.mean(te):.1f} | "
                             f"{100 * max(te):.1f} | {np.mean(re):.3f} | {max(re):.3f} |")
    return "\n".join(lines) + "\n" if checks else ""


def parse_list(text, allowed, what):
    v = [x for x in text.split(",") if x]
    bad = [x for x in v if x not in allowed]
    if bad or not v:
        raise SystemExit(f"{PROG}: --{what} {text}: expected a comma list of {', '.join(allowed)}")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "build", "pair_fidelity"), help="rows, table, worlds")
    ap.add_argument("--sets", default=",".join(ALL_SETS), help="comma list of " + ", ".join(ALL_SETS))
    ap.add_argument("--methods", default=",".join(METHODS), help="comma list of " + ", ".join(METHODS))
    ap.add_argument("--sim-pairs-per-bin", type=int, default=6, help="pairs a sampling bin of a simulated set")
    ap.add_argument("--real-pairs-per-bin", type=int, default=0, help="pairs a sampling bin of a real set (0: all)")
    ap.add_argument("--sample-bin", type=float, default=1.0,
                    help="m: width of the bins that are subsampled (sp_register_bench's --bin-width)")
    ap.add_argument("--bins", default="0,2,4,8,12,18", help="report bin edges, m; the last is the farthest pair")
    ap.add_argument("--bin-dir", default=os.path.join(REPO, "build", "apps"), help="sp_register_bench, sp_simulate, sp_pseudo_gt")
    ap.add_argument("--spcore-dir", default=os.path.join(REPO, "build", "training"), help="folder of _spcore*.so")
    ap.add_argument("--kiss", default="/tmp/sp-peers/kiss_kitti")
    ap.add_argument("--pgt81", default=os.path.join(REPO, "build", "ref", "pgt", "poses", "81.txt"),
                    help="pseudo ground truth of kitti_raw 81 (made by sp_pseudo_gt --chain gicp --refine when missing)")
    ap.add_argument("--shared", default=os.path.join(REPO, "..", "shared"))
    ap.add_argument("--weights", default=os.path.join(REPO, "models", "stickypillars.safetensors"))
    ap.add_argument("--config", default="", help="matcher YAML for sp (configs/matcher.yaml's keys)")
    ap.add_argument("--realism", default="basic", choices=("clean", "basic", "kitti"),
                    help="level of the simulated sets (basic: the level of docs/pair_fidelity.md's numbers)")
    ap.add_argument("--fresh", action="store_true", help="delete OUT/rows.jsonl first instead of resuming")
    args = ap.parse_args()
    args.sets = parse_list(args.sets, ALL_SETS, "sets")
    args.methods = parse_list(args.methods, METHODS, "methods")
    try:
        args.bins = [float(x) for x in args.bins.split(",")]
    except ValueError:
        raise SystemExit(f"{PROG}: --bins {args.bins}: expected increasing numbers, e.g. 0,2,4,8,12,18")
    if len(args.bins) < 2 or any(b <= a for a, b in zip(args.bins, args.bins[1:])):
        raise SystemExit(f"{PROG}: --bins {args.bins}: expected at least two increasing edges")
    if args.sample_bin <= 0:
        raise SystemExit(f"{PROG}: --sample-bin {args.sample_bin}: a width in m, more than 0")
    if args.sim_pairs_per_bin < 1 or args.real_pairs_per_bin < 0:
        raise SystemExit(f"{PROG}: --sim-pairs-per-bin is 1 or more, --real-pairs-per-bin 0 (all) or more")
    os.environ["OMP_NUM_THREADS"] = "1"
    need(args.shared, "shared data folder", "give --shared")
    for m, exe in (("gicp", "sp_register_bench"),):
        if m in args.methods:
            need(os.path.join(args.bin_dir, exe), "binary", "build it or give --bin-dir")
    for exe in ("sp_simulate", "sp_pseudo_gt"):
        need(os.path.join(args.bin_dir, exe), "binary", "build it or give --bin-dir")
    if "kiss" in args.methods:
        need(args.kiss, "KISS-ICP driver", "bash ../shared/peers/build.sh /tmp/sp-peers builds it")
    if "sp" in args.methods:
        need(args.weights, "weight file")
        if args.config:
            need(args.config, "matcher config")
    os.makedirs(args.out, exist_ok=True)
    t_start = time.time()
    sets = prepare_sets(args)
    rows = Rows(os.path.join(args.out, "rows.jsonl"), args.fresh)
    state = {}
    for sname in args.sets:
        S = sets[sname]
        for m in args.methods:
            t0 = time.time()
            if m == "sp":
                run_sp(args, sname, S, rows, state)
            elif m == "kiss":
                run_kiss(args, sname, S, rows)
            else:
                run_gicp(args, sname, S, rows)
            print(f"{sname} {m}: {len(S['pairs'])} pairs, {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
    text = ("Registration from identity, right (returned, < 2 m and < 5 deg) / pairs; mean translation [cm] and "
            "rotation [deg] error over the right pairs\n\n" + table(args, sets, rows))
    text += ("\nThe same rows: returned within " + f"{NEAR_M:g}" + " m and 5 deg / pairs; over the right pairs the step "
             "length bias (sum of |t_est| - |t_ref| over sum of |t_ref|), the mean rotation error split into "
             "|yaw| and tilt, and the mean signed pitch (methods that return a pose)\n\n" + split_table(args, sets, rows))
    ref = reference_table(args, sets)
    if ref:
        text += "\nThe pseudo ground truth's own pair errors (sp_pseudo_gt --chain gicp --refine)\n\n" + ref
    text += f"\n(this run {time.time() - t_start:.0f} s; rows in {rows.path})\n"
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())

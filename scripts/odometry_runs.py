"""Shared steps of the experiment scripts that simulate worlds and run every system on them
(realism_check.py, test_set.py, run_experiments.py): a command with its log, sp_simulate's effective config,
sp_eval's t_rel / r_rel, and one odometry run (sp_odom with a front-end, or KISS-ICP) at a frame delta."""
import hashlib
import json
import os
import statistics
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def add_run_arguments(ap, out_default):
    """The flags every such script has: the systems, where results go, the binaries and the real poses."""
    ap.add_argument("--systems", default="stickypillars,loam,kiss")
    ap.add_argument("--out", default=os.path.join(REPO, "build", out_default))
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--kiss", default="/tmp/sp-peers/kiss_kitti")
    ap.add_argument("--poses-dir", default=os.path.join(REPO, "..", "shared", "kitti", "poses"))


def sha256_12(path):
    """The first 12 hex digits of a file's SHA-256 (what a cached result was made by or from)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:12]


def run(cmd, log, prog):
    """Runs cmd with its output in `log`; exits naming the command and the log when it fails."""
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit(f"{prog}: failed (see {log}): {' '.join(cmd)}")


def simulator_config(exe, flags, prog):
    """sp_simulate's effective config for `flags` (its --print-config), as text; exits naming the command
    when it fails."""
    p = subprocess.run([exe, *flags, "--print-config"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{prog}: {exe} --print-config failed: {p.stderr.strip()}")
    return p.stdout


def evaluate(build, gt, poses, frames, out_json, prog):
    """sp_eval of `poses` (with its frames file) against `gt`: (t_rel %, r_rel deg/100 m)."""
    run([os.path.join(build, "apps", "sp_eval"), "--gt", gt, "--result", poses, "--frames", frames, "--json", out_json],
        out_json + ".log", prog)
    with open(out_json) as f:
        j = json.load(f)
    return j["t_rel"], j["r_rel"]


def odometry(build, kiss, system, root, seq, delta, out, prog):
    """One run of `system` (stickypillars, loam: sp_odom's front-ends, with -raw: without the elevation
    correction; kiss: KISS-ICP) on ROOT/SEQ at
    frame delta `delta`, into directory `out`; returns (poses file, frames file)."""
    os.makedirs(out, exist_ok=True)
    poses, frames = os.path.join(out, seq + ".txt"), os.path.join(out, seq + "_frames.txt")
    if system == "kiss":
        run([kiss, "--root", root, "--seq", seq, "--skip", str(delta), "--out", poses, "--frames", frames],
            out + ".log", prog)
    else:
        # NAME-raw: the front-end NAME on the scans as stored, without KITTI's 0.205 deg elevation
        # correction (which A-LOAM itself does not make; KISS-ICP and sp_odom do).
        frontend, extra = system, []
        if system.endswith("-raw"):
            frontend = system[:-len("-raw")]
            raw = os.path.join(out, "raw.yaml")
            with open(raw, "w") as f:
                f.write("elevation_correction_deg: 0\n")
            extra = ["--config", raw]
        run([os.path.join(build, "apps", "sp_odom"), "--kitti-root", root, "--seq", seq, "--skip", str(delta),
             "--frontend", frontend, "--output", out, "--quiet"] + extra, out + ".log", prog)
    return poses, frames


def exact_trajectory(root, seq):
    """The exact trajectory of a simulated sequence: truth/SEQ.txt where its poses/ is a reference with
    errors (the `kitti` level), poses/SEQ.txt itself where that is exact (clean, basic)."""
    truth = os.path.join(root, "truth", seq + ".txt")
    return truth if os.path.exists(truth) else os.path.join(root, "poses", seq + ".txt")


LOST_M = 1.0  # a run is lost where a step is more than this off the exact trajectory


def held_medians(runs):
    """runs: (t_rel against the exact trajectory, t_rel against the reference, largest step error m) of one
    system over worlds. Returns (held, total, median exact t_rel, median reference t_rel) over the held runs
    (the medians None when none held)."""
    held = [r for r in runs if r[2] <= LOST_M]
    if not held:
        return 0, len(runs), None, None
    return len(held), len(runs), statistics.median(r[0] for r in held), statistics.median(r[1] for r in held)


def run_dir(root, seq, system, delta):
    """Where one run of `system` at `delta` on ROOT/SEQ keeps its outputs."""
    return os.path.join(root, "runs", seq, f"{system}_d{delta}")


def reevaluate_against_reference(build, root, seq, row, prog):
    """Sets row's t_rel / r_rel anew from its run's poses against ROOT/poses/SEQ.txt (a rewritten reference)."""
    out = run_dir(root, seq, row["system"], row["delta"])
    row["t_rel"], row["r_rel"] = evaluate(build, os.path.join(root, "poses", seq + ".txt"), os.path.join(out, seq + ".txt"),
                                          os.path.join(out, seq + "_frames.txt"), out + ".reference.json", prog)


def load_rows(path):
    """The rows of a JSON-lines results file (none when it does not exist yet)."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def append_row(path, row):
    """Appends one result row as it is produced, so that an interrupted run loses nothing finished."""
    with open(path, "a") as f:
        f.write(json.dumps(row) + "\n")
    print(json.dumps(row), file=sys.stderr)


def write_rows(path, rows):
    """Rewrites a results file whole (after a re-evaluation), through a temporary file and a rename, so
    that an interruption leaves the old file or the new one."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
    os.replace(tmp, path)

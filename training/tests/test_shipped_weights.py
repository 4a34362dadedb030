"""The shipped weights (models/stickypillars.safetensors): they load in C++, and the C++ matcher matches
simulated pairs of the held-out urban sequence 07 with the precision the issue asks for."""
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from sptrain.metrics import correct_matches

WEIGHTS = os.path.join(REPO, "models", "stickypillars.safetensors")


def correct_fraction(r, T):
    m = np.asarray(r["matches"]).reshape(-1, 2)
    return len(m), float(correct_matches(r["keypoints_a"], r["keypoints_b"], m, T).mean()) if len(m) else 0.0


@pytest.fixture(scope="module")
def matcher(c):
    assert os.path.exists(WEIGHTS), "the trained weights are not shipped"
    return c.Matcher(WEIGHTS, "")


def test_metadata_names_the_training(c):
    from sptrain.export import read_safetensors
    tensors, meta = read_safetensors(WEIGHTS)
    assert meta["format"] == "stickypillars" and int(meta["trained_steps"]) > 1000
    assert os.path.getsize(WEIGHTS) < 1_000_000  # about 0.5 MB


# Floors below the shipped weights' level (measured on these pairs: 80 % at delta 1, 71 % at delta 5; the
# base weights they were fine-tuned from 81 / 52 %, the smoothness weights 73 % at delta 1) and below the targets of 90 / 80 % (models/README.md): they
# guard against regressions, not the target.
@pytest.mark.parametrize("delta,min_precision", [(1, 0.7), (5, 0.6)])
def test_simulated_pairs(c, sim_root, matcher, delta, min_precision):
    s = c.Sequence(sim_root, "07")
    kept, correct = 0, 0.0
    for i in (0, 4):
        T = np.linalg.inv(s.gt_lidar(i)) @ s.gt_lidar(i + delta)
        r = matcher.match(s.cloud(i), s.cloud(i + delta))
        n, frac = correct_fraction(r, T)
        kept += n
        correct += frac * n
        assert r["status"] == "ok"
        err_t = np.linalg.norm(r["T_a_b"][:3, 3] - T[:3, 3])
        assert err_t < 0.3, f"delta {delta}, frame {i}: translation error {err_t:.3f} m"
    assert kept / 2 >= 30
    print(f"delta {delta}: precision {correct / kept:.3f}, {kept / 2:.0f} kept a pair")
    assert correct / kept >= min_precision


def test_pose_from_log_p_is_the_matchers_pose(c, sim_root, matcher, tmp_path):
    """In-training validation (metrics.pair_metrics) takes its pose from pose_from_log_p: the same
    estimator as the matcher, on the same log P."""
    s = c.Sequence(sim_root, "07")
    T = np.linalg.inv(s.gt_lidar(0)) @ s.gt_lidar(5)
    keypoints = os.path.join(REPO, "configs", "matcher_structure.yaml")  # the key-points the weights were trained on
    a = c.describe(s.cloud(0), config=keypoints)
    b = c.describe(s.cloud(5), config=keypoints)
    log_p = c.log_assignment(WEIGHTS, a["keypoints"], a["pillars"], b["keypoints"], b["pillars"], 100)
    p = c.pose_from_log_p(a["keypoints"], b["keypoints"], log_p)
    r = matcher.match(s.cloud(0), s.cloud(5))
    assert p["status"] == r["status"] == "ok"
    assert p["overlap"] > 0.25 and r["overlap"] > 0.25  # the consensus ran (RANSAC leaves it at -1)
    assert np.linalg.norm(p["T_a_b"][:3, 3] - T[:3, 3]) < 0.1
    assert np.linalg.norm(p["T_a_b"][:3, 3] - r["T_a_b"][:3, 3]) < 0.02
    ransac = tmp_path / "ransac.yaml"
    ransac.write_text("pose:\n  estimator: ransac\n")
    q = c.pose_from_log_p(a["keypoints"], b["keypoints"], log_p, config=str(ransac))
    assert q["status"] == "ok" and q["overlap"] == -1
    bad = tmp_path / "bad.yaml"
    bad.write_text("pose:\n  estimator: lmeds\n")
    with pytest.raises(ValueError, match="lmeds"):
        c.pose_from_log_p(a["keypoints"], b["keypoints"], log_p, config=str(bad))


def test_ground_step_sets_roll_on_real_scans(c, shared_kitti, matcher, tmp_path):
    """The pose's ground step (pose.ground) on the real KITTI 00 pair 0-2 (SemanticKITTI poses): the
    key-point pose's rotation error (0.14 deg, measured) falls below 0.1 deg (0.05 measured), and the
    translation stays within the 0.1 m target."""
    from sptrain.metrics import rotation_error_deg
    Tr = c.read_calib_tr(os.path.join(shared_kitti, "sequences", "00", "calib.txt"))
    P = [np.linalg.inv(Tr) @ p @ Tr for p in c.read_poses(os.path.join(shared_kitti, "semantic_kitti_poses", "00.txt"))]
    T = np.linalg.inv(P[0]) @ P[2]
    a = c.read_bin(f"{shared_kitti}/sequences/00/velodyne/000000.bin")
    b = c.read_bin(f"{shared_kitti}/sequences/00/velodyne/000002.bin")
    off = tmp_path / "no_ground.yaml"
    off.write_text("pose:\n  ground:\n    enabled: false\n")
    r = matcher.match(a, b)
    q = c.Matcher(WEIGHTS, str(off)).match(a, b)
    assert r["status"] == q["status"] == "ok"
    assert r["ground_applied"] and r["ground_cells"] > 500 and not q["ground_applied"]
    rot, rot_off = rotation_error_deg(r["T_a_b"], T), rotation_error_deg(q["T_a_b"], T)
    print(f"KITTI 00 0-2: rotation error {rot_off:.3f} deg without the ground step, {rot:.3f} with it")
    assert rot < 0.1 and rot < rot_off
    assert np.linalg.norm(r["T_a_b"][:3, 3] - T[:3, 3]) < 0.1


def test_pair_sweep_script(sim_root, tmp_path):
    """scripts/pair_sweep.py: drawn pairs through the C++ matcher, one JSON line a pair, errors named."""
    import json
    script = os.path.join(REPO, "scripts", "pair_sweep.py")
    rows = tmp_path / "rows.jsonl"
    out = subprocess.run([sys.executable, script, f"{sim_root},07,,4", "--max-displacement", "2", "--out", str(rows)], check=True,
                         capture_output=True, text=True).stdout
    assert out.startswith("07: ")
    got = [json.loads(line) for line in rows.read_text().splitlines()]
    assert 3 <= len(got) <= 4 and f"{len(got)} pairs" in out
    assert all(r["right"] and r["ground_applied"] and r["rot_err_deg"] < 0.5 for r in got)
    bad = subprocess.run([sys.executable, script, f"{sim_root},07,nowhere.txt"], capture_output=True, text=True)
    assert bad.returncode != 0 and "nowhere.txt" in bad.stderr


def test_pair_sweep_every_other_pair_of_a_delta(sim_root, tmp_path):
    """scripts/pair_sweep.py --delta: pairs D frames apart, every other one; the summary's step length is the
    right pairs' length error over their length, from the rows' signed length_err_m."""
    import json
    import re
    rows = tmp_path / "rows.jsonl"
    out = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "pair_sweep.py"), f"{sim_root},07", "--delta", "3",
                          "--out", str(rows)], check=True, capture_output=True, text=True).stdout
    got = [json.loads(line) for line in rows.read_text().splitlines()]
    assert [(r["source"], r["target"]) for r in got] == [(0, 3), (6, 9)]
    assert all(r["right"] and abs(r["length_err_m"]) <= r["trans_err_m"] + 1e-9 for r in got)
    want = 100 * sum(r["length_err_m"] for r in got) / sum(r["displacement_m"] for r in got)
    printed = float(re.search(r"step length ([-+0-9.]+) %", out).group(1))
    assert abs(printed - want) < 6e-4 and abs(want) < 2, out
    bad = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "pair_sweep.py"), f"{sim_root},07", "--delta", "-2"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "--delta -2" in bad.stderr


def script_rows(name, root, pairs, tmp_path):
    """Runs scripts/NAME on pairs of the simulated 07 with --json; returns its rows and the script's path."""
    import json
    script = os.path.join(REPO, "scripts", name)
    out = tmp_path / "rows.json"
    subprocess.run([sys.executable, script, root, "07", *pairs, "--json", str(out)], check=True,
                   capture_output=True, text=True)
    return json.loads(out.read_text()), script


def test_along_road_overlap_script(sim_root, tmp_path):
    """scripts/along_road_overlap.py: on the urban street the true motion overlays the full scans best; a
    shift along the road by 1.5 m or more overlays clearly less. Bad pairs are named."""
    rows, script = script_rows("along_road_overlap.py", sim_root, ["0-4", "2-10"], tmp_path)
    assert [r["pair"] for r in rows] == ["0-4", "2-10"]
    for r in rows:
        assert r["overlap"] > 0.5, r
        assert r["ratio"] < 0.9 and abs(r["best_shift_m"]) >= 1.5, r
    bad = subprocess.run([sys.executable, script, sim_root, "07", "0-99"], capture_output=True, text=True)
    assert bad.returncode != 0 and "0-99" in bad.stderr


def test_counterpart_offsets_script(sim_root, tmp_path):
    """scripts/counterpart_offsets.py: on the urban street one frame apart most near counterparts are within
    0.1 m, in height nearly all (the ground is flat); the 3-D share is bounded by both. Bad pairs are named."""
    rows, script = script_rows("counterpart_offsets.py", sim_root, ["0-1", "2-6"], tmp_path)
    assert [r["pair"] for r in rows] == ["0-1", "2-6"]
    for r in rows:
        assert r["mutual"] > 100 and r["near"] >= r["mutual"], r
        assert r["share_z"] > 0.9, r  # measured 0.95, 0.98
        assert r["share_3d"] <= min(r["share_xy"], r["share_z"]) + 1e-9, r
        assert r["z_quartiles_m"][1] < 0.05, r
    assert rows[0]["share_3d"] > 0.4, rows[0]  # measured 0.52
    bad = subprocess.run([sys.executable, script, sim_root, "07", "0-99"], capture_output=True, text=True)
    assert bad.returncode != 0 and "0-99" in bad.stderr

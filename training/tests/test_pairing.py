"""Pairs drawn by displacement (data.PairingConfig), validation by displacement bin, and data-parallel
training with two local processes."""
import json
import math
import os
import random
import subprocess
import sys

import numpy as np
import pytest

from sptrain.data import PairingConfig, PairSource, displacement_partner, heading_change_deg
from sptrain.metrics import by_displacement, rotation_error_deg, yaw_and_tilt_error_deg

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, ".."))
import train  # noqa: E402


def test_pairing_config_rejects_bad_values():
    with pytest.raises(ValueError, match="pairing mode"):
        PairingConfig(mode="frames")
    with pytest.raises(ValueError, match="deltas"):
        PairingConfig(min_delta=5, max_delta=2)
    with pytest.raises(ValueError, match="displacements"):
        PairingConfig(min_displacement_m=4, max_displacement_m=2)


def _pose(yaw_deg, roll_deg):
    a, b = np.radians(yaw_deg), np.radians(roll_deg)
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    T = np.eye(4)
    T[:3, :3] = Rz @ Rx
    return T


def test_rotation_error_splits_into_yaw_and_tilt():
    truth = _pose(30.0, 1.0)
    # 0.3 deg of yaw and 0.2 deg of roll on top of the truth: each part is found, the whole is both.
    est = truth @ _pose(-0.3, 0.2)
    yaw, tilt = yaw_and_tilt_error_deg(est, truth)
    assert abs(yaw - 0.3) < 1e-9 and abs(tilt - 0.2) < 1e-9
    assert abs(rotation_error_deg(est, truth) - np.hypot(0.3, 0.2)) < 1e-3
    assert yaw_and_tilt_error_deg(truth, truth) == (0.0, 0.0)


def test_displacement_partner_is_the_first_frame_that_far():
    positions = np.array([[0.7 * k, 0.0, 0.0] for k in range(10)])
    assert displacement_partner(positions, 2, 2.0, +1) == 5  # 2.1 m; frame 4 is only 1.4 m away
    assert displacement_partner(positions, 5, 2.0, -1) == 2
    assert displacement_partner(positions, 8, 2.0, +1) is None  # the sequence ends first
    T = np.eye(4)
    T2 = np.eye(4)
    T2[:2, :2] = [[math.cos(0.5), -math.sin(0.5)], [math.sin(0.5), math.cos(0.5)]]
    assert heading_change_deg(T, T2) == pytest.approx(math.degrees(0.5))


def span(src):
    """The distance between the first and the last frame of the fixture (a drive starting slowly)."""
    positions = src.poses(0)[:, :3, 3]
    return float(np.linalg.norm(positions[-1] - positions[0]))


def test_pairs_by_displacement_on_a_simulated_sequence(sim_root):
    src = PairSource(sim_root, ["07"], pairing=PairingConfig("displacement"))
    positions = src.poses(0)[:, :3, 3]
    d = 0.4 * span(src)
    assert d > 0.5
    rng = random.Random(3)
    drawn = [x for x in (src.draw(rng, 0, d) for _ in range(60)) if x is not None]
    assert len(drawn) >= 10
    for _, i, j in drawn:
        assert np.linalg.norm(positions[j] - positions[i]) >= d
        before = j - (1 if j > i else -1)  # the frame before j, walking from i, is closer than d
        assert before == i or np.linalg.norm(positions[before] - positions[i]) < d
    assert any(j < i for _, i, j in drawn) and any(j > i for _, i, j in drawn)  # both directions
    p = src.pair(0, drawn[0][1], drawn[0][2] - drawn[0][1])
    assert p["displacement_m"] >= d and len(p["gt"]["matches"]) > 0


def test_validation_spreads_pairs_over_displacement_bins(sim_root):
    probe = PairSource(sim_root, ["07"], pairing=PairingConfig("displacement"))
    width = 0.3 * span(probe)  # three bins within the fixture's extent
    src = PairSource(sim_root, ["07"], pairing=PairingConfig("displacement", max_displacement_m=3 * width))
    pairs = train.validation_set(src, 6, seed=1, bin_width=width)
    bins = sorted(int(p["displacement_m"] // width) for p in pairs)
    assert bins == [0, 0, 1, 1, 2, 2]
    rows = [{"displacement_m": d, "kept": 10, "correct": 5, "status": "ok", "success": True,
             "rot_err_deg": 0.1, "trans_err_m": 0.1} for d in (0.5, 1.5, 3.9, 2.0, 4.5, 5.5)]
    assert list(by_displacement(rows)) == ["0-2 m", "2-4 m", "4-6 m"]
    assert by_displacement(rows)["2-4 m"]["pairs"] == 2


def test_sequence_lists_with_ranges():
    assert train.sequence_list("00,02,20-23") == ["00", "02", "20", "21", "22", "23"]
    with pytest.raises(SystemExit, match="range"):
        train.sequence_list("23-20")


def test_two_processes_train_and_checkpoint(sim_root, tmp_path):
    out = tmp_path / "ddp"
    cmd = [sys.executable, os.path.join(HERE, "..", "train.py"), "--processes", "2", "--root", sim_root,
           "--train", "07", "--val", "07", "--out", str(out), "--steps", "2", "--val-pairs", "2",
           "--val-every", "1e9", "--pairing", "displacement", "--max-displacement", "4", "--port", "29533",
           "--loader-workers", "1"]  # each process its pairs from a background worker
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (out / "checkpoint.pt").exists() and (out / "latest.safetensors").exists()
    lines = [json.loads(x) for x in (out / "log.jsonl").read_text().splitlines()]
    final = [x for x in lines if x.get("final")]
    assert len(final) == 1 and final[0]["step"] == 2  # one log, by process 0, after two common steps
    assert "by_displacement" in final[0]["validation"]
    # The weights name the key-point selector they were trained on (the C++ matcher's "auto" reads it).
    from sptrain.export import read_safetensors
    assert read_safetensors(str(out / "latest.safetensors"))[1]["keypoint_selector"] == "smoothness"


def test_fine_tune_from_shipped_weights_with_the_tolerant_and_pose_losses(sim_root, tmp_path):
    """--init from a weight file, --label-radius and --pose-loss-weight: two steps, the loss named in the
    exported file's metadata; a weight file of another network and a negative radius are refused by name."""
    train = os.path.join(HERE, "..", "train.py")
    shipped = os.path.join(REPO, "models", "stickypillars.safetensors")
    out = tmp_path / "ft"
    base = [sys.executable, train, "--root", sim_root, "--train", "07", "--val", "07", "--steps", "2",
            "--val-pairs", "2", "--val-every", "1e9", "--pairing", "displacement", "--max-displacement", "4",
            "--config", os.path.join(REPO, "configs", "matcher_structure.yaml")]
    r = subprocess.run(base + ["--out", str(out), "--init", shipped, "--pointnet-pillars", "--message-mlp",
                               "--label-radius", "0.3", "--pose-loss-weight", "0.3"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "initialised from" in r.stderr
    from sptrain.export import read_safetensors
    meta = read_safetensors(str(out / "latest.safetensors"))[1]
    assert meta["loss"] == "tolerant_nll r=0.3 m + 0.3 pose" and meta["trained_steps"] == "2"
    final = [json.loads(x) for x in (out / "log.jsonl").read_text().splitlines() if "final" in x]
    assert final and final[0]["validation"]["pairs"] == 2
    # The paper's plain network cannot start from weights with both options on.
    r = subprocess.run(base + ["--out", str(tmp_path / "bad"), "--init", shipped], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode != 0 and "not weights of this network" in r.stderr and "message_mlp" in r.stderr
    r = subprocess.run(base + ["--out", str(tmp_path / "bad"), "--label-radius", "-1"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode != 0 and "--label-radius must be >= 0" in r.stderr


def test_make_worlds_holds_out_by_world_and_resumes(tmp_path):
    from conftest import build_dir
    root = tmp_path / "worlds"
    script = os.path.join(HERE, "..", "make_worlds.py")
    kitti = os.path.join(HERE, "..", "..", "..", "shared", "kitti", "poses")
    cmd = [sys.executable, script, "--root", str(root), "--worlds", "2", "--val-worlds", "2", "--frames", "3",
           "--build", build_dir(), "--kitti-poses", kitti]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    worlds = json.loads((root / "worlds.json").read_text())["worlds"]
    assert [w["id"] for w in worlds] == ["100", "101", "500", "501"]
    assert len({w["seed"] for w in worlds}) == 4  # no world shares a seed
    assert "--train 100,101 --val 500,501" in r.stdout
    for w in worlds:
        assert len((root / "poses" / f"{w['id']}.txt").read_text().splitlines()) == 3
    # Every world its own sensor unit and error sizes, drawn within the spread around the `kitti` level's,
    # and simulated with them (the sequence's effective config).
    import yaml
    sys.path.insert(0, os.path.join(HERE, ".."))
    from make_worlds import REALISM_SPREAD
    base = yaml.safe_load(subprocess.run([os.path.join(build_dir(), "apps", "sp_simulate"), "--profile", "urban",
                                          "--realism", "kitti", "--print-config"], capture_output=True, text=True,
                                         check=True).stdout)
    assert len({w["varied"]["sensor"]["unit_seed"] for w in worlds}) == 4
    assert len({w["varied"]["sensor"]["range_noise_sigma"] for w in worlds}) == 4
    urban = worlds[0]
    assert urban["profile"] == "urban" and urban["realism"] == "kitti"
    effective = yaml.safe_load((root / "sequences" / "100" / "simulator.yaml").read_text())
    for section, keys in REALISM_SPREAD.items():
        for key, (lo, hi) in keys.items():
            v, b = urban["varied"][section][key], base[section][key]
            assert lo * b - 1e-9 <= v <= hi * b + 1e-9, (key, v, b)
            assert abs(effective[section][key] - v) < 1e-9, key
    assert effective["realism"] == "kitti" and effective["sensor"]["unit_seed"] == urban["varied"]["sensor"]["unit_seed"]
    if os.path.isdir(kitti):  # the odd worlds follow real trajectories, training and validation disjoint
        real = {w["split"]: w["trajectory"] for w in worlds if w["trajectory"]}
        assert real["train"] in ("00", "01", "02", "03", "04", "05", "06")
        assert real["val"] in ("07", "08", "09", "10")
        first = [float(x) for x in (root / "poses" / "101.txt").read_text().split()[:12]]
        assert np.allclose(first, [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0], atol=1e-6)  # re-based slice
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and "world 100" not in again.stdout  # finished worlds are skipped
    tight = subprocess.run(cmd[:-6] + ["--worlds", "3", "--max-gb", "0.000001", "--build", build_dir()],
                           capture_output=True, text=True, timeout=600)
    assert tight.returncode == 0 and "disk budget reached" in tight.stderr

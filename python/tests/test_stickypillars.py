"""The Python API (python/stickypillars_module.cpp) against the command-line tools on the same scans.

CTest (python_api) sets PYTHONPATH to the built module and SP_SIMULATE_BIN, SP_ODOM_BIN, SP_MATCH_BIN to the
tools, SP_TEST_DIR to a scratch directory in the build tree. The sequence is simulated once a pytest run.
"""
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import stickypillars as sp

FRAMES = 20  # a short drive of about 7 m


def tool(name):
    path = os.environ.get(name)
    if not path or not Path(path).exists():
        pytest.skip(f"${name} is not a built tool (run through ctest -R python_api)")
    return path


def read_bin(path):
    return np.fromfile(path, dtype=np.float32).reshape(-1, 4)


def read_kitti_poses(path):
    rows = np.loadtxt(path, ndmin=2)
    out = np.tile(np.eye(4), (len(rows), 1, 1))
    out[:, :3, :] = rows.reshape(-1, 3, 4)
    return out


def read_tr(calib):
    for line in Path(calib).read_text().splitlines():
        if line.startswith("Tr:"):
            T = np.eye(4)
            T[:3, :] = np.array(line.split()[1:], dtype=float).reshape(3, 4)
            return T
    raise AssertionError(f"{calib}: no Tr line")


@pytest.fixture(scope="session")
def sequence():
    """A simulated KITTI-layout root (calib, ground truth) and a second root holding the same scans without
    calib.txt, where sp_odom writes LiDAR-frame poses: those compare with the API's directly."""
    base = Path(os.environ.get("SP_TEST_DIR", "build/test_python_api"))
    sim = base / "sim"
    seq = sim / "sequences" / "00"
    if len(list((seq / "velodyne").glob("*.bin"))) != FRAMES:  # simulated once; again when incomplete
        shutil.rmtree(sim, ignore_errors=True)
        subprocess.run([tool("SP_SIMULATE_BIN"), "--output", str(sim), "--seq", "00", "--frames", str(FRAMES),
                        "--quiet"], check=True)
    lidar_root = base / "lidar_root"
    vel = lidar_root / "sequences" / "00" / "velodyne"
    if not vel.exists():
        vel.parent.mkdir(parents=True, exist_ok=True)
        vel.symlink_to((seq / "velodyne").resolve(), target_is_directory=True)
    scans = [read_bin(p) for p in sorted((seq / "velodyne").glob("*.bin"))]
    assert len(scans) == FRAMES
    # The exact trajectory: truth/ where poses/ is a reference with errors (the default `kitti` level).
    exact = sim / "truth" / "00.txt"
    return {"base": base, "sim": sim, "lidar_root": lidar_root, "scans": scans, "Tr": read_tr(seq / "calib.txt"),
            "gt_camera": read_kitti_poses(exact if exact.exists() else sim / "poses" / "00.txt")}


def sp_odom_poses(sequence, skip):
    out = sequence["base"] / f"odom_skip{skip}"
    subprocess.run([tool("SP_ODOM_BIN"), "--kitti-root", str(sequence["lidar_root"]), "--seq", "00", "--skip",
                    str(skip), "--output", str(out), "--quiet"], check=True, stdout=subprocess.DEVNULL)
    # The file's precision (format_kitti_pose, common/pose.cpp: %.9e, 10 significant digits) must be far
    # finer than the 1e-6 compared: a rounding of at most 5e-10 of the largest value.
    first_line = (out / "00.txt").read_text().splitlines()[1].split()
    digits = min(len(v.split("e")[0].lstrip("-").replace(".", "")) for v in first_line)
    poses = read_kitti_poses(out / "00.txt")
    assert digits >= 10 and np.abs(poses).max() * 0.5 * 10.0 ** (1 - digits) < 1e-7, (digits, first_line)
    return poses


@pytest.mark.parametrize("skip", [1, 3])
def test_odometry_poses_equal_sp_odom(sequence, skip):
    expected = sp_odom_poses(sequence, skip)
    odo = sp.Odometry(frame_skip=skip)
    returned = [odo.register_frame(scan) for scan in sequence["scans"][::skip]]
    poses = odo.poses
    assert poses.shape == (len(expected), 4, 4) and poses.dtype == np.float64
    assert odo.frames == len(expected)
    np.testing.assert_array_equal(np.stack(returned), poses)
    np.testing.assert_allclose(poses[0], np.eye(4), atol=1e-12)
    diff = np.abs(poses - expected).max()
    print(f"skip {skip}: {len(poses)} poses, largest difference to sp_odom {diff:.3e}")
    assert diff < 1e-6
    # The poses are the motion: close to the simulator's ground truth (LiDAR frame: Tr^-1 P Tr).
    Tr = sequence["Tr"]
    gt = np.linalg.inv(Tr) @ sequence["gt_camera"][::skip] @ Tr
    assert np.abs(poses[-1][:3, 3] - gt[-1][:3, 3]).max() < 0.1
    assert np.linalg.norm(gt[-1][:3, 3]) > 1.0  # the sensor moved


def test_map(sequence):
    odo = sp.Odometry(map_leaf=0.5)
    for scan in sequence["scans"][:3]:
        odo.register_frame(scan[:, :3])  # (N, 3): x y z only
    m = odo.map()
    assert m.dtype == np.float32 and m.ndim == 2 and m.shape[1] == 4
    assert m.shape[0] > 1000, m.shape
    assert np.isfinite(m).all()
    # Mapped points are scan points: within the scanner's range of the poses.
    assert np.linalg.norm(m[:, :3] - odo.poses[-1][:3, 3], axis=1).max() < 130
    # One point a 0.5 m voxel: no two in the same voxel.
    assert len(np.unique(np.floor(m[:, :3] / 0.5).astype(np.int64), axis=0)) == len(m)


def test_match_agrees_with_sp_match_and_ground_truth(sequence, tmp_path):
    ia, ib = 0, 10
    seq = sequence["sim"] / "sequences" / "00" / "velodyne"
    json_path = tmp_path / "match.json"
    subprocess.run([tool("SP_MATCH_BIN"), str(seq / f"{ia:06d}.bin"), str(seq / f"{ib:06d}.bin"), "--json",
                    str(json_path)], check=True, stdout=subprocess.DEVNULL)
    cli = json.loads(json_path.read_text())
    r = sp.match(sequence["scans"][ia], sequence["scans"][ib])
    assert r["status"] == cli["status"] == "ok"
    assert r["matches"] == cli["matches"] and r["inliers"] == cli["inliers"]
    T = r["T_a_b"]
    assert T.shape == (4, 4) and T.dtype == np.float64
    np.testing.assert_allclose(T, np.array(cli["T_a_b"]), rtol=0, atol=1e-9)
    Tr = sequence["Tr"]
    gt_lidar = np.linalg.inv(Tr) @ sequence["gt_camera"] @ Tr
    gt = np.linalg.inv(gt_lidar[ia]) @ gt_lidar[ib]
    err = np.linalg.inv(gt) @ T
    angle = np.degrees(np.arccos(np.clip((np.trace(err[:3, :3]) - 1) / 2, -1, 1)))
    print(f"match {ia}-{ib}: {r['matches']} matches, {r['inliers']} inliers, error {np.linalg.norm(err[:3, 3]):.4f} m "
          f"{angle:.4f} deg over {np.linalg.norm(gt[:3, 3]):.2f} m")
    assert np.linalg.norm(gt[:3, 3]) > 1.0
    assert np.linalg.norm(err[:3, 3]) < 0.1 and angle < 0.5
    # Both read the scans with KITTI's elevation artefact undone; with it off they agree as well.
    subprocess.run([tool("SP_MATCH_BIN"), str(seq / f"{ia:06d}.bin"), str(seq / f"{ib:06d}.bin"), "--json",
                    str(json_path), "--elevation-correction", "0"], check=True, stdout=subprocess.DEVNULL)
    raw = sp.match(sequence["scans"][ia], sequence["scans"][ib], elevation_correction=0)
    np.testing.assert_allclose(raw["T_a_b"], np.array(json.loads(json_path.read_text())["T_a_b"]), rtol=0, atol=1e-9)
    assert not np.allclose(raw["T_a_b"], T, rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="elevation_correction"):
        sp.match(sequence["scans"][ia], sequence["scans"][ib], elevation_correction=5)


def test_float64_and_lists_are_converted(sequence):
    scan = sequence["scans"][0]
    T = sp.Odometry(frame_skip=1).register_frame(scan.astype(np.float64))
    np.testing.assert_allclose(T, np.eye(4), atol=1e-12)
    r64 = sp.match(scan.astype(np.float64), sequence["scans"][1].astype(np.float64))
    r32 = sp.match(scan, sequence["scans"][1])
    np.testing.assert_array_equal(r64["T_a_b"], r32["T_a_b"])


def test_threads_compute_beside_each_other(sequence):
    """The GIL is released while matching: two threads' matches run at once and give the sequential result."""
    from concurrent.futures import ThreadPoolExecutor
    scans = sequence["scans"]
    pairs = [(0, 2), (3, 5)]
    sequential = [sp.match(scans[i], scans[j])["T_a_b"] for i, j in pairs]
    with ThreadPoolExecutor(2) as pool:
        parallel = list(pool.map(lambda p: sp.match(scans[p[0]], scans[p[1]])["T_a_b"], pairs))
    for s, p in zip(sequential, parallel):
        np.testing.assert_array_equal(s, p)


@pytest.mark.parametrize("points, message", [
    (np.zeros((10, 2), np.float32), "got shape (10, 2)"),
    (np.zeros((10,), np.float32), "got shape (10,)"),
    (np.zeros((2, 10, 4), np.float32), "got shape (2, 10, 4)"),
    (np.array([["a", "b", "c", "d"]]), "dtype <U1"),
    (np.zeros((3, 4), np.complex64), "dtype complex64"),
    (np.array([[1, 2, 3, np.nan]], np.float32), "row 0 column 3 is NaN"),
    (np.array([[0, 0, 0, 0], [1, np.inf, 3, 0]], np.float64), "row 1 column 1 is infinite"),
    (np.array([[0, 0, 0, 0], [0, 0, -1e300, 0]]), "row 1 column 2 is -1e\\+300, outside float32's range"),
    ("not an array", "got dtype <U12"),
])
def test_bad_arrays_raise_value_error(points, message):
    odo = sp.Odometry(config=None, weights=None)
    with pytest.raises(ValueError, match="points: .*" + message.replace("(", r"\(").replace(")", r"\)")):
        odo.register_frame(points)
    assert odo.frames == 0  # nothing was registered
    with pytest.raises(ValueError, match="^b: "):
        sp.match(np.zeros((5, 4), np.float32), points)


def test_bad_arguments_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="frame_skip"):
        sp.Odometry(frame_skip=0)
    with pytest.raises(ValueError, match="map_leaf"):
        sp.Odometry(map_leaf=0)
    with pytest.raises(ValueError, match="no_such.yaml"):
        sp.Odometry(config=tmp_path / "no_such.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("frontend: moon\n")
    with pytest.raises(ValueError, match="moon"):
        sp.Odometry(config=str(bad))
    with pytest.raises(ValueError, match="no_such.safetensors"):
        sp.match(np.zeros((5, 4), np.float32), np.zeros((5, 4), np.float32), weights=tmp_path / "no_such.safetensors")


def test_sp_weights_names_the_default_weights(sequence, tmp_path, monkeypatch):
    """$SP_WEIGHTS stands for the shipped weights (an install moved from its prefix); a missing one is named."""
    shipped = Path(__file__).resolve().parents[2] / "models" / "stickypillars.safetensors"
    a, b = sequence["scans"][0], sequence["scans"][2]
    expected = sp.match(a, b)["T_a_b"]
    copy = tmp_path / "copy.safetensors"
    shutil.copyfile(shipped, copy)
    monkeypatch.setenv("SP_WEIGHTS", str(copy))
    np.testing.assert_array_equal(sp.match(a, b)["T_a_b"], expected)
    monkeypatch.setenv("SP_WEIGHTS", str(tmp_path / "missing.safetensors"))
    with pytest.raises(ValueError, match="missing.safetensors"):
        sp.match(a, b)
    with pytest.raises(ValueError, match="missing.safetensors"):
        sp.Odometry()
    sp.Odometry(weights=copy)  # an explicit file still wins

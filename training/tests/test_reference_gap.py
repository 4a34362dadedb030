"""scripts/reference_gap.py's estimators on trajectories whose answer is known: the frame rotation and
scale between two references of one drive, and the step noise of an autoregression. No files, no binaries."""
import importlib.util
import math
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")


@pytest.fixture(scope="module")
def rg():
    sys.path.insert(0, SCRIPTS)  # reference_gap imports kitti_poses from beside it
    spec = importlib.util.spec_from_file_location("reference_gap", os.path.join(SCRIPTS, "reference_gap.py"))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def drive(n=1200):
    """Camera-frame poses of a car 1 m a frame forward (z), turning slowly left and right."""
    T = np.tile(np.eye(4), (n, 1, 1))
    heading = 0.0
    for i in range(1, n):
        heading += 0.01 * math.sin(i / 60.0)
        T[i, :3, :3] = rot_y(heading)
        T[i, :3, 3] = T[i - 1, :3, 3] + T[i, :3, :3] @ np.array([0.0, 0.0, 1.0])
    return T


def test_frame_rotation_and_scale_are_recovered(rg):
    official = drive()
    D = np.eye(4)
    D[:3, :3] = rot_y(math.radians(0.3))
    # The LiDAR-consistent trajectory seen from a reference rotated by D and 0.4 % longer.
    lidar = np.array([np.linalg.inv(D) @ T @ D for T in official])
    lidar[:, :3, 3] *= 0.996
    R, scale, pairs = rg.frame_and_scale(official, lidar)
    assert pairs > 100
    assert scale == pytest.approx(0.996, abs=1e-4)
    # lidar's motions are D^-1 (official's) D: the fitted map is D^-1, a heading of -0.3 deg.
    assert rg.log_rotation_deg(R)[1] == pytest.approx(-0.3, abs=0.01)
    assert abs(rg.log_rotation_deg(R)[0]) < 0.01 and abs(rg.log_rotation_deg(R)[2]) < 0.01


def test_step_noise_of_an_autoregression(rg):
    """Absolute position noise of a known first-order autoregression: the estimator gives back its
    correlation and, as the wander over a window several correlation times long, nearly its std."""
    rng = np.random.default_rng(5)
    truth = drive(20000)
    rho, sigma = 0.9, 0.02
    x = np.zeros(3)
    noisy = truth.copy()
    for i in range(len(truth)):
        r = rho if i else 0.0
        x = r * x + math.sqrt(1 - r * r) * sigma * rng.standard_normal(3)
        N = np.eye(4)
        N[:3, 3] = x
        noisy[i] = truth[i] @ N
    rows = {r["component"]: r for r in rg.step_noise(noisy, truth, window=100)}
    for name in ("x (right)", "y (down)", "z (forward)"):
        assert rows[name]["step_std"] == pytest.approx(sigma * math.sqrt(2 * (1 - rho)), rel=0.05)
        # An autoregression's steps are anticorrelated, -(1 - rho) / 2 at lag 1.
        assert rows[name]["step_correlation"] == pytest.approx(-(1 - rho) / 2, abs=0.03)
        assert rows[name]["wander"] == pytest.approx(sigma, rel=0.15)  # the window takes a little
        assert rows[name]["rho"] == pytest.approx(rho, abs=0.03)
    assert rows["heading (about y)"]["step_std"] < 1e-6

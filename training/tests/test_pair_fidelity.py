"""scripts/pair_fidelity.py's pure helpers on numbers known by hand: the pair selection (sp_register_bench's),
the report bins, the error formula and the frame change. No scans, no binaries."""
import importlib.util
import math
import os

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "pair_fidelity.py")


@pytest.fixture(scope="module")
def pf():
    spec = importlib.util.spec_from_file_location("pair_fidelity", SCRIPT)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def rz(deg, t=(0, 0, 0)):
    a = math.radians(deg)
    T = np.eye(4)
    T[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    T[:3, 3] = t
    return T


def test_selection_is_the_benchs_even_subsample(pf):
    # Six positions 1 m apart on a line; bins of 2 m up to 4 m, 2 pairs a bin.
    # Bin 0-2 holds the 5 pairs 1 m apart, in (s, t) order; indices (2i+1)*5 // 4 = 1, 3.
    # Bin 2-4: (0,2) (0,3) (1,3) (1,4) (2,4) (2,5) (3,5); indices (2i+1)*7 // 4 = 1, 5.
    pos = [(x, 0, 0) for x in range(6)]
    got = [(s, t, round(d, 6)) for s, t, d in pf.select_pairs(pos, 2.0, 4.0, 2)]
    assert got == [(1, 2, 1.0), (3, 4, 1.0), (0, 3, 3.0), (2, 5, 3.0)]
    # All pairs when the bins hold fewer; the farthest ones (>= max) never.
    assert len(pf.select_pairs(pos, 2.0, 4.0, 1000)) == 12
    assert all(d < 4.0 for _, _, d in pf.select_pairs(pos, 2.0, 4.0, 1000))


def test_report_bins(pf):
    edges = [0, 2, 4, 8, 12, 18]
    assert pf.bin_index(0.0, edges) == 0
    assert pf.bin_index(3.99, edges) == 1
    assert pf.bin_index(4.0, edges) == 2
    assert pf.bin_index(17.9, edges) == 4
    assert pf.bin_index(18.0, edges) is None
    assert pf.bin_label(edges, 4) == "12-18 m"


def test_errors_and_right(pf):
    ref = rz(10, (1, 0, 0))
    est = rz(13, (1, 0.03, 0.04))
    te, re = pf.pair_errors(est, ref)
    assert te == pytest.approx(0.05)
    assert re == pytest.approx(3.0)
    # The same angle as sp_register_bench's chordal form 2 asin(|R - R_ref|_F / sqrt 8).
    chordal = math.degrees(2 * math.asin(np.linalg.norm(est[:3, :3] - ref[:3, :3]) / math.sqrt(8)))
    assert re == pytest.approx(chordal)
    assert pf.is_right(True, 1.99, 4.99)
    assert not pf.is_right(True, 2.0, 1.0)
    assert not pf.is_right(True, 0.1, 5.0)
    assert not pf.is_right(False, 0.0, 0.0)
    rows = [dict(right=True, trans_err_m=0.02, rot_err_deg=0.1), dict(right=True, trans_err_m=0.04, rot_err_deg=0.3),
            dict(right=False, trans_err_m=9.0, rot_err_deg=20.0)]
    right, total, tcm, rdeg = pf.summarize(rows)
    assert (right, total) == (2, 3)
    assert tcm == pytest.approx(3.0) and rdeg == pytest.approx(0.2)
    assert pf.summarize(rows[2:]) == (0, 1, None, None)


def test_camera_poses_to_lidar_relative(pf, tmp_path):
    # Relative pose in the LiDAR frame is Tr^-1 * P_i^-1 * P_j * Tr.
    Tr = rz(90, (0.1, -0.2, 0.3))
    Tr[:3, :3] = Tr[:3, :3] @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    Pi, Pj = rz(5, (1, 2, 3)), rz(-7, (4, 0, 1))
    L = pf.lidar_poses([Pi, Pj], Tr)
    want = np.linalg.inv(Tr) @ np.linalg.inv(Pi) @ Pj @ Tr
    assert np.allclose(pf.relative(L[0], L[1]), want)
    calib = tmp_path / "calib.txt"
    calib.write_text("P0: " + " ".join(["0"] * 12) + "\nTr: " + " ".join(repr(x) for x in Tr[:3, :4].reshape(-1)) + "\n")
    assert np.allclose(pf.read_calib_tr(str(calib)), Tr)
    with pytest.raises(SystemExit, match="no such calibration file"):
        pf.read_calib_tr(str(tmp_path / "missing.txt"))


def test_error_split_and_length_bias(pf):
    ref = rz(10, (3, 0, 0))
    est = rz(12, (3.03, 0, 0))
    tilt = np.eye(4)
    a = math.radians(0.5)
    tilt[1:3, 1:3] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]  # 0.5 deg of roll
    yaw, t = pf.yaw_and_tilt_error_deg(est @ tilt, ref)
    assert yaw == pytest.approx(2.0, abs=1e-3) and t == pytest.approx(0.5)
    # (3.03 - 3) + (0.98 - 1) over 3 + 1: +0.25 %
    assert pf.length_bias_percent([est, rz(0, (0.98, 0, 0))], [ref, rz(0, (1, 0, 0))]) == pytest.approx(0.25)


def test_signed_pitch(pf):
    a = math.radians(0.2)
    P = np.eye(4)
    P[[0, 0, 2, 2], [0, 2, 0, 2]] = [math.cos(a), math.sin(a), -math.sin(a), math.cos(a)]  # about y
    ref = rz(30, (5, 1, 0))
    assert pf.signed_pitch_deg(ref @ P, ref) == pytest.approx(0.2)
    assert pf.signed_pitch_deg(ref, ref @ P) == pytest.approx(-0.2)
    assert pf.signed_pitch_deg(ref @ rz(1.0), ref) == pytest.approx(0.0, abs=1e-12)

"""Validation figures of the issue: match precision / recall, kept matches, registration from the
assignment alone (the C++ matcher's pose.estimator, no ICP), success at (2 m, 5 deg)."""
import math

import numpy as np
import torch

from .model import mutual_matches


def rotation_error_deg(T_est, T_gt):
    dR = T_est[:3, :3].T @ T_gt[:3, :3]
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(dR) - 1) / 2))))


def yaw_and_tilt_error_deg(T_est, T_gt):
    """The rotation error split: its yaw (about z) and its tilt (the angle between the two z axes: roll and
    pitch together), degrees."""
    dR = T_gt[:3, :3].T @ T_est[:3, :3]
    yaw = math.degrees(math.atan2(dR[1, 0] - dR[0, 1], dR[0, 0] + dR[1, 1]))
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, dR[2, 2]))))
    return abs(yaw), tilt


def correct_matches(kp_a, kp_b, idx, T, distance=0.5):
    """A kept match (row of idx: i in A, j in B) is correct when its key-points lie within `distance` of
    each other under the true motion T (maps B into A)."""
    idx = np.asarray(idx).reshape(-1, 2)
    b_in_a = kp_b[idx[:, 1]].astype(np.float64) @ T[:3, :3].T + T[:3, 3]
    return np.linalg.norm(kp_a[idx[:, 0]].astype(np.float64) - b_in_a, axis=1) < distance


def pose_fields(status, T_est, T_gt):
    """Status, rotation / translation errors (NaN when refused) and success at (2 m, 5 deg)."""
    out = {"status": status, "rot_err_deg": float("nan"), "trans_err_m": float("nan")}
    if status == "ok":
        out["rot_err_deg"] = rotation_error_deg(T_est, T_gt)
        out["trans_err_m"] = float(np.linalg.norm(T_est[:3, 3] - T_gt[:3, 3]))
    out["success"] = bool(status == "ok" and out["trans_err_m"] < 2 and out["rot_err_deg"] < 5)
    return out


def pair_metrics(c, log_p, pair, min_confidence=0.1, correct_distance=0.5, config=""):
    """log_p: (n+1, m+1) torch tensor of one pair; pair: from data.PairSource.pair."""
    idx = mutual_matches(log_p, min_confidence)[0].numpy()
    T = pair["T_a_b"]
    correct = correct_matches(pair["kp_a"], pair["kp_b"], idx, T, correct_distance)
    gt = {tuple(m) for m in np.asarray(pair["gt"]["matches"]).reshape(-1, 2).tolist()}
    found = sum(1 for m in idx.tolist() if tuple(m) in gt)
    out = {"kept": len(idx), "correct": int(correct.sum()), "gt_matches": len(gt), "gt_found": found}
    # The matcher's own pose (pose.estimator of the config: consensus by default) from the same log P.
    pose = c.pose_from_log_p(pair["kp_a"], pair["kp_b"], log_p.detach().cpu().numpy().astype(np.float32),
                             min_confidence, config)
    out.update(pose_fields(pose["status"], pose.get("T_a_b"), T))
    if "displacement_m" in pair:
        out["displacement_m"] = pair["displacement_m"]
    return out


def bin_label(displacement_m, width):
    lo = int(displacement_m // width) * width
    return f"{lo:g}-{lo + width:g} m"


def by_displacement(rows, width=2.0):
    """summarise() per displacement bin (0-2, 2-4, ... m), in increasing order: the way the matcher
    fails is by distance between the scans, so validation reports it the same way as the benchmark."""
    bins = {}
    for r in sorted((r for r in rows if "displacement_m" in r), key=lambda r: r["displacement_m"]):
        bins.setdefault(bin_label(r["displacement_m"], width), []).append(r)
    return {label: summarise(group) for label, group in bins.items()}


def summarise(rows):
    """Pooled precision (kept matches correct / kept), means over the poses returned; recall (gt found /
    gt) and the mean time when the rows have them."""
    kept = sum(r["kept"] for r in rows)
    ok = [r for r in rows if r["status"] == "ok"]
    out = {
        "pairs": len(rows),
        "precision": sum(r["correct"] for r in rows) / kept if kept else 0.0,
        "kept_per_pair": kept / max(1, len(rows)),
        "success": sum(r["success"] for r in rows) / max(1, len(rows)),
        "refused": sum(r["status"] != "ok" for r in rows),
        "rot_err_deg": float(np.mean([r["rot_err_deg"] for r in ok])) if ok else float("nan"),
        "trans_err_m": float(np.mean([r["trans_err_m"] for r in ok])) if ok else float("nan"),
    }
    if rows and "gt_matches" in rows[0]:
        out["recall"] = sum(r["gt_found"] for r in rows) / max(1, sum(r["gt_matches"] for r in rows))
    if rows and "ms" in rows[0]:
        out["ms_per_pair"] = float(np.mean([r["ms"] for r in rows]))
    return out

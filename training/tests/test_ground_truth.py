"""Ground-truth labelling (matcher/analysis/ground_truth.hpp) on a hand-made pair, and the C++ features."""
import numpy as np
import pytest

from sptrain.data import PairSource, rotation


def test_hand_made_pair(c):
    # A: four key-points. B holds, in B's frame (A = T B): an exact counterpart of a0, one of a1 5 cm off,
    # a point 0.3 m from a2 (ignored band), and one far from everything (unmatched); a3 has none (unmatched).
    T = np.eye(4)
    T[:3, :3] = rotation(0.3, 0.0, 0.0)
    T[:3, 3] = [2.0, -1.0, 0.1]
    a = np.array([[0, 0, 0], [5, 0, 0], [0, 5, 0], [10, 10, 0]], np.float32)
    in_a = np.array([[0, 0, 0], [5.05, 0, 0], [0.3, 5, 0], [-20, 0, 0]])
    b = ((in_a - T[:3, 3]) @ T[:3, :3]).astype(np.float32)  # T^-1 applied
    g = c.label(a, b, T, 0.1, 0.5)
    assert g["matches"].tolist() == [[0, 0], [1, 1]]
    assert g["unmatched_a"] == [3] and g["ignored_a"] == 1
    assert g["unmatched_b"] == [3] and g["ignored_b"] == 1
    with pytest.raises(ValueError, match="unmatched_distance"):
        c.label(a, b, T, 0.5, 0.1)


def test_mutual_nearest_neighbours_only(c):
    # Two of A's points share B's only close point: the nearer one gets it, the other is ignored.
    a = np.array([[0, 0, 0], [0.08, 0, 0]], np.float32)
    b = np.array([[0.05, 0, 0]], np.float32)
    g = c.label(a, b, np.eye(4), 0.1, 0.5)
    assert g["matches"].tolist() == [[1, 0]] and g["ignored_a"] == 1 and g["unmatched_a"] == []


def test_features_and_labels_on_simulated_pairs(c, sim_root):
    src = PairSource(sim_root, ["07"], 1, 5)
    p = src.pair(0, 0, 1)
    assert p["kp_a"].shape == (500, 3) and p["pillars_a"].shape == (500, 128 * 11)
    g = p["gt"]
    n_match = len(g["matches"])
    assert n_match + len(g["unmatched_a"]) + g["ignored_a"] == 500
    assert n_match >= 100  # delta 1: enough repeatable key-points to learn from
    # Every labelled match is within 0.1 m under the true motion.
    T = p["T_a_b"]
    m = np.asarray(g["matches"])
    d = np.linalg.norm(p["kp_a"][m[:, 0]] - (p["kp_b"][m[:, 1]] @ T[:3, :3].T + T[:3, 3]), axis=1)
    assert d.max() < 0.1
    # An augmented pair: the labels follow the rotated frames (as many matches, within noise).
    import random
    from sptrain.data import AugmentConfig
    q = src.pair(0, 0, 1, random.Random(5), AugmentConfig(dropout=0.0, jitter=0.0))
    assert abs(len(q["gt"]["matches"]) - n_match) <= 0.1 * n_match
    assert not np.allclose(q["kp_a"], p["kp_a"])  # rotated

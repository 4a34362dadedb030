"""One default for every parameter that the C++ core and the Python trainer both name: the Python literals
must equal the C++ defaults that `_spcore.defaults()` reports (a value changed on one side only fails)."""
import dataclasses
import inspect
import os
import sys

from sptrain.data import PairSource
from sptrain.metrics import pair_metrics
from sptrain.model import ModelDims

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import train  # noqa: E402


def signature_defaults(fn):
    return {k: p.default for k, p in inspect.signature(fn).parameters.items() if p.default is not inspect._empty}


def test_model_dims_agree(c):
    cpp = c.defaults()["model"]
    py = dataclasses.asdict(ModelDims())
    assert set(py) == set(cpp), f"fields differ: {set(py) ^ set(cpp)}"
    for key, value in py.items():
        assert value == cpp[key], f"ModelDims.{key}: Python {value!r}, C++ {cpp[key]!r}"


def test_labels_and_pair_defaults_agree(c):
    cpp = c.defaults()
    src = signature_defaults(PairSource.__init__)
    assert src["match_distance"] == cpp["match_distance"]
    assert src["unmatched_distance"] == cpp["unmatched_distance"]
    assert src["keypoints"] == cpp["keypoints"]
    assert src["points_per_pillar"] == cpp["model"]["points_per_pillar"]


def test_validation_uses_the_matchers_threshold(c, monkeypatch):
    cpp = c.defaults()
    assert signature_defaults(pair_metrics)["min_confidence"] == cpp["min_confidence"]
    assert signature_defaults(train.validate)["iterations"] == cpp["sinkhorn_iterations"]
    monkeypatch.setattr(sys, "argv", ["train.py"])
    assert train.parse().val_min_confidence == cpp["min_confidence"]


def test_elevation_correction_raises_each_point_by_the_angle(c):
    import numpy as np
    assert c.KITTI_ELEVATION_CORRECTION_DEG == 0.205  # sp_odom's pipeline.elevation_correction_deg
    pts = np.array([[10.0, 0.0, 0.0, 0.5], [0.0, -20.0, -1.73, 0.1], [0.0, 0.0, 2.0, 0.0]], dtype=np.float32)
    out = c.correct_elevation(pts)
    elev = lambda p: np.degrees(np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1])))
    assert np.allclose(elev(out[:2]) - elev(pts[:2]), 0.205, atol=1e-4)
    assert np.allclose(np.linalg.norm(out[:, :3], axis=1), np.linalg.norm(pts[:, :3], axis=1), atol=1e-5)  # ranges kept
    assert np.array_equal(out[2], pts[2])  # on the z axis: unchanged
    assert np.array_equal(out[:, 3], pts[:, 3])  # intensity kept
    assert np.array_equal(c.correct_elevation(pts, 0.0), pts)

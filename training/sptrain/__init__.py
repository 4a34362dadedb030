"""Training StickyPillars: the PyTorch twin of the C++ network, data, loss, export.

The C++ core (key-points, pillars, ground truth, the inference forward pass) comes from the `_spcore`
extension built by CMake into <build>/training; `core()` imports it with a clear message when it is missing.
"""
import importlib
import os
import sys


def core():
    """The `_spcore` extension (C++ pipeline). Looks in $SP_BUILD_DIR/training, then ./build/training."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(os.environ.get("SP_BUILD_DIR", ""), "training"),
                  os.path.join(here, "..", "..", "build", "training")]
    for c in candidates:
        if os.path.isdir(c) and c not in sys.path:
            sys.path.insert(0, c)
    try:
        return importlib.import_module("_spcore")
    except ImportError as e:
        raise SystemExit(
            "the C++ training module _spcore is not built: run scripts/setup.sh --with-python, then build "
            "(cmake --build build --target _spcore); set SP_BUILD_DIR to a build folder other than ./build "
            f"({e})")


def ground_truth_sequence(root, seq, prog):
    """The KITTI-layout sequence ROOT/sequences/SEQ (`_spcore.Sequence`) with its ground truth; exits naming
    what is missing (the folder, the scans, poses/SEQ.txt) instead of a traceback."""
    c = core()
    try:
        s = c.Sequence(root, seq)
    except c.Error as e:
        raise SystemExit(f"{prog}: {e}")
    if not s.has_ground_truth():
        raise SystemExit(f"{prog}: {root}/poses/{seq}.txt: no ground truth")
    return s


def frame_pairs(texts, frames, prog):
    """'I-J' texts as (i, j) frame pairs of a sequence of `frames` scans; exits naming a malformed one or
    one out of range."""
    pairs = []
    for t in texts:
        try:
            i, j = (int(x) for x in t.split("-"))
        except ValueError:
            raise SystemExit(f'{prog}: pair "{t}" is not I-J')
        if not (0 <= i < frames and 0 <= j < frames):
            raise SystemExit(f'{prog}: pair "{t}": frames 0-{frames - 1} only')
        pairs.append((i, j))
    return pairs

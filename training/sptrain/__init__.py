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

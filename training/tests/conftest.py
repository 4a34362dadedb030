"""Shared fixtures: the C++ module, a small simulated sequence (sp_simulate), the real KITTI fixtures."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "training"))

from sptrain import core  # noqa: E402


def build_dir():
    return os.environ.get("SP_BUILD_DIR") or os.path.join(REPO, "build")


@pytest.fixture(scope="session")
def c():
    return core()


@pytest.fixture(scope="session")
def sim_root(tmp_path_factory):
    """12 frames of the simulated urban test sequence 07 (the same world as `sp_simulate --dataset`)."""
    root = tmp_path_factory.mktemp("sim")
    exe = os.path.join(build_dir(), "apps", "sp_simulate")
    if not os.path.exists(exe):
        pytest.fail(f"{exe} is missing: build the project first")
    subprocess.run([exe, "--output", str(root), "--dataset", "--only", "07", "--frames", "12", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    return str(root)


@pytest.fixture(scope="session")
def shared_kitti():
    root = os.path.join(REPO, "..", "shared", "kitti")
    if not os.path.exists(os.path.join(root, "sequences", "00", "velodyne", "000000.bin")):
        pytest.skip("../shared/kitti is absent")
    return root

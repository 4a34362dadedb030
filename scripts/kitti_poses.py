"""KITTI pose files for the scripts: 12 numbers a line, the 3 x 4 [R | t] row-major. Plain Python (no
packages), so that the scripts without numpy can use it too."""
import os
import sys


def read_pose_rows(path, prog):
    """Each non-empty line's 12 numbers; exits naming the file (and line) on a missing file, a line of
    another length or a word that is not a number."""
    if not os.path.exists(path):
        sys.exit(f"{prog}: {path}: no such pose file")
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            v = line.split()
            if not v:
                continue
            if len(v) != 12:
                sys.exit(f"{prog}: {path}:{n}: expected 12 numbers, got {len(v)}")
            try:
                rows.append([float(x) for x in v])
            except ValueError:
                sys.exit(f"{prog}: {path}:{n}: not a number")
    return rows

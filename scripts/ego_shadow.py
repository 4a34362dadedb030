#!/usr/bin/python3
"""The car's own shadow in a set of scans: per ring, the azimuth windows (1 deg bins) where not one of the
scans has a return. Fixed occluders on the car (hood, trunk, masts, camera housings) hide the same beams in
every scan, while the scene's holes move; over a dozen scans of different streets only the car is left.
Compare real scans with simulated ones to check the sensor's ego model (sensor.ego_*, docs/realism.md).

  /usr/bin/python3 scripts/ego_shadow.py SCAN.bin [SCAN.bin ...] [--rings 40-63] [--min-width 2]

Prints one line per ring: the ring (0 = top), its nominal elevation (KITTI's HDL-64E layout) and the empty
windows in degrees of azimuth from the front towards the left.
"""
import argparse
import math
import os
import sys

import numpy as np


def rings_by_azimuth(points):
    """Ring index of each point: a ring starts where the azimuth steps back by more than 10 deg after at
    least 8 points (data/rings.cpp's rule)."""
    az = np.mod(np.arctan2(points[:, 1], points[:, 0]), 2 * np.pi)
    ring = np.zeros(len(points), dtype=int)
    k, n, prev = 0, 0, 0.0
    back = math.radians(10.0)
    for i, a in enumerate(az):
        if i > 0 and a < prev - back and n >= 8:
            k, n = k + 1, 0
        prev, n = a, n + 1
        ring[i] = k
    return ring, az


def nominal_elevation(ring):
    """KITTI's HDL-64E: 32 upper lasers from +2.0 to -8.33 deg, 32 lower ones from -8.87 to -24.87 deg."""
    top, bottom = (2.0, -8.33) if ring < 32 else (-8.87, -24.87)
    return top + (ring % 32) / 31.0 * (bottom - top)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scans", nargs="+")
    ap.add_argument("--rings", default="40-63", help="first-last ring to print")
    ap.add_argument("--min-width", type=int, default=2, help="windows narrower than this (deg) are left out")
    a = ap.parse_args()
    first, last = (int(x) for x in a.rings.split("-"))
    seen = np.zeros((64, 360), dtype=bool)
    for path in a.scans:
        if not os.path.exists(path):
            sys.exit(f"ego_shadow.py: {path}: no such scan")
        raw = np.fromfile(path, dtype=np.float32)
        if raw.size % 4:
            sys.exit(f"ego_shadow.py: {path}: {raw.size * 4} bytes is not a whole number of 16-byte points")
        pts = raw.reshape(-1, 4)
        ring, az = rings_by_azimuth(pts)
        keep = ring < 64
        seen[ring[keep], np.degrees(az[keep]).astype(int) % 360] = True
    for k in range(first, last + 1):
        windows, start = [], None
        for d in range(361):
            empty = d < 360 and not seen[k, d]
            if empty and start is None:
                start = d
            elif not empty and start is not None:
                if d - start >= a.min_width:
                    windows.append(f"{start}-{d - 1}")
                start = None
        print(f"ring {k:2d} ({nominal_elevation(k):6.2f} deg): {' '.join(windows) if windows else '-'}")


if __name__ == "__main__":
    main()

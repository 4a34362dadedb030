#!/usr/bin/env python3
"""Where the key-points' true counterparts are lost: in x-y or in height, under the true motion.

For each pair I-J of a sequence with ground truth, the matcher's key-points of both scans (the C++
selector through `_spcore.describe`, --config as for sp_match) are compared under the true pose: every
key-point of J within --near of one of I's (3-D) is a near counterpart, and its offset to the nearest is
split into x-y and z. A structure key-point stands at a fixed height above its scan's ground model, so
z offsets are the ground models' disagreement; x-y offsets are the structure centres'. Reported a pair:
mutual nearest neighbours within --match (the counterparts of sp_register_bench --by-displacement), the
near count, and the shares of the near ones within --match in x-y, in z and in 3-D, with the offsets'
quartiles. A 3-D share well below the x-y share means the heights are what is lost.

usage: /usr/bin/python3 scripts/counterpart_offsets.py ROOT SEQ [I-J ...] [--draw N --min-m 12 --max-m 14]
       [--config C] [--json OUT]
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, 'training'))
from sptrain import core, frame_pairs, ground_truth_sequence  # noqa: E402


def pair_offsets(A, B, T, near, match):
    """A, B: key-points (n x 3, m x 3); T: 4 x 4 pose of B in A's frame."""
    Bt = B @ T[:3, :3].T + T[:3, 3]
    d = np.sqrt(((Bt[:, None, :] - A[None, :, :]) ** 2).sum(-1))
    nearest_a = d.argmin(1)
    nearest_b = d.argmin(0)
    dist = d[np.arange(len(B)), nearest_a]
    mutual = int(((nearest_b[nearest_a] == np.arange(len(B))) & (dist < match)).sum())
    close = dist < near
    off = (Bt - A[nearest_a])[close]
    xy = np.hypot(off[:, 0], off[:, 1])
    z = np.abs(off[:, 2])
    q = lambda v: [round(float(x), 3) for x in np.percentile(v, [25, 50, 75])] if len(v) else []
    return {
        'mutual': mutual, 'near': int(close.sum()),
        'share_xy': round(float(np.mean(xy < match)), 3) if len(xy) else 0.0,
        'share_z': round(float(np.mean(z < match)), 3) if len(z) else 0.0,
        'share_3d': round(float(np.mean(np.hypot(xy, z) < match)), 3) if len(z) else 0.0,
        'xy_quartiles_m': q(xy), 'z_quartiles_m': q(z),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('root')
    ap.add_argument('seq')
    ap.add_argument('pairs', nargs='*', help='I-J frame pairs')
    ap.add_argument('--draw', type=int, default=0, help='draw this many pairs --min-m to --max-m apart')
    ap.add_argument('--min-m', type=float, default=12.0)
    ap.add_argument('--max-m', type=float, default=14.0)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--config', default='', help='matcher YAML (configs/matcher.yaml\'s keys); default: the '
                    'C++ defaults with the structure selector')
    ap.add_argument('--near', type=float, default=0.3, help='m, 3-D: a near counterpart')
    ap.add_argument('--match', type=float, default=0.1, help='m: a counterpart')
    ap.add_argument('--json', help='write the rows here')
    a = ap.parse_args()
    c = core()
    seq = ground_truth_sequence(a.root, a.seq, 'counterpart_offsets.py')
    config = a.config
    if not config:
        fd, config = tempfile.mkstemp(suffix='.yaml', prefix='counterpart_offsets_')
        with os.fdopen(fd, 'w') as f:
            f.write('keypoints: {selector: structure}\n')
    elif not os.path.isfile(config):
        sys.exit(f'counterpart_offsets.py: --config {config}: no such file')
    pairs = frame_pairs(a.pairs, len(seq), 'counterpart_offsets.py')
    if a.draw > 0:
        pos = np.array([seq.gt_lidar(k)[:3, 3] for k in range(len(seq))])
        rng = np.random.default_rng(a.seed)
        for _ in range(100 * a.draw):
            if len(pairs) >= len(a.pairs) + a.draw:
                break
            i = int(rng.integers(len(seq)))
            d = np.linalg.norm(pos - pos[i], axis=1)
            js = np.where((d >= a.min_m) & (d < a.max_m))[0]
            if len(js):
                pairs.append((i, int(rng.choice(js))))
    if not pairs:
        sys.exit('counterpart_offsets.py: no pairs (give I-J or --draw N with a displacement range the '
                 'sequence has)')
    rows = []
    for i, j in pairs:
        A = np.array(c.describe(seq.cloud(i), config=config)['keypoints'])
        B = np.array(c.describe(seq.cloud(j), config=config)['keypoints'])
        T = np.linalg.inv(seq.gt_lidar(i)) @ seq.gt_lidar(j)
        r = {'pair': f'{i}-{j}', 'displacement_m': round(float(np.linalg.norm(T[:3, 3])), 2)}
        r.update(pair_offsets(A, B, T, a.near, a.match))
        rows.append(r)
        print(f"{r['pair']:>9} {r['displacement_m']:6.2f} m  counterparts {r['mutual']:3d}  near {r['near']:3d}  "
              f"within {a.match} m: x-y {r['share_xy']:.2f} z {r['share_z']:.2f} 3-D {r['share_3d']:.2f}  "
              f"x-y {r['xy_quartiles_m']} z {r['z_quartiles_m']}", flush=True)
    mean = lambda k: float(np.mean([r[k] for r in rows]))
    print(f"mean over {len(rows)} pairs: counterparts {mean('mutual'):.1f}, near {mean('near'):.1f}, shares "
          f"x-y {mean('share_xy'):.2f} z {mean('share_z'):.2f} 3-D {mean('share_3d'):.2f}")
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(rows, f, indent=1)


if __name__ == '__main__':
    main()

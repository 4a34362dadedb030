#!/usr/bin/env bash
# sp_pseudo_gt end to end on a short simulated sequence (30 frames, 8.5 m): the default odometry chain
# (sp_odom's pipeline, A-LOAM front-end) follows the true poses within 0.05 m at the end and each step; the
# GICP chain with the pair refinement (the earlier default) within 0.05 m a step but drifts more (measured
# 0.015 against 0.21 m at the end); an unknown chain fails with a message.
# Usage: test_pseudo_gt_cli.sh BUILD_DIR
set -euo pipefail
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/apps/sp_simulate" --output "$work/root" --seq 00 --frames 30 --profile urban --seed 31 --quiet > /dev/null
check() {  # poses file, largest end error: compares with the simulator's (camera frame, first pose identity)
  python3 - "$work/root/poses/00.txt" "$1" "$2" <<'PY'
import sys
def load(path):
    rows = [list(map(float, l.split())) for l in open(path) if l.strip()]
    return [[r[0:4], r[4:8], r[8:12], [0, 0, 0, 1]] for r in rows]
def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
def inv(a):
    R = [[a[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * a[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0, 0, 0, 1]]
def norm(T):
    return sum(T[i][3] ** 2 for i in range(3)) ** 0.5
gt, est = load(sys.argv[1]), load(sys.argv[2])
assert len(gt) == len(est), (len(gt), len(est))
worst = max(norm(mul(inv(mul(inv(gt[k - 1]), gt[k])), mul(inv(est[k - 1]), est[k]))) for k in range(1, len(gt)))
end = norm(mul(inv(mul(inv(gt[0]), gt[-1])), mul(inv(est[0]), est[-1])))
length = norm(mul(inv(gt[0]), gt[-1]))
print("%s: worst step %.4f m, end %.4f m over %.1f m" % (sys.argv[2], worst, end, length))
sys.exit(0 if worst < 0.05 and end < float(sys.argv[3]) and length > 5 else 1)
PY
}
"$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --output "$work/odometry" --quiet | grep -q "chain odometry (loam); pairs not refined"
check "$work/odometry/poses/00.txt" 0.05
"$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --output "$work/gicp" --chain gicp --refine --quiet | grep -q "chain gicp; [0-9]* pairs refined"
check "$work/gicp/poses/00.txt" 0.5
if "$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --chain icp 2> "$work/err.txt"; then exit 1; fi
grep -q -- "--chain" "$work/err.txt"

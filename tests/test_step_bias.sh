#!/usr/bin/env bash
# scripts/step_bias.py on synthetic trajectories: a steady pitch of 0.01 deg a step is found on its axis with
# no spread, an unbiased copy gives zero, a trajectory 1 % short has a step length of -1 %, and bad input
# fails naming the file and line.
# Usage: test_step_bias.sh SOURCE_DIR
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 - "$work" <<'PY'
import math, sys
d = sys.argv[1]
def line(R, t):
    return " ".join("%.12f" % v for v in (R[0] + [t[0]] + R[1] + [t[1]] + R[2] + [t[2]])) + "\n"
def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]
with open(d + "/gt.txt", "w") as g, open(d + "/est.txt", "w") as e, open(d + "/short.txt", "w") as s:
    for k in range(50):  # straight ahead (camera z), 1 m a step; the estimate pitches 0.01 deg a step
        g.write(line(rot_x(0), [0, 0, k]))
        e.write(line(rot_x(math.radians(0.01 * k)), [0, 0, k]))
        s.write(line(rot_x(0), [0, 0, 0.99 * k]))  # 1 % short
PY
out=$(python3 "$src/scripts/step_bias.py" "$work/gt.txt" "$work/est.txt")
echo "$out" | grep -q "about x y z: mean +0.01000 +0.00000 +0.00000  std 0.00000 0.00000 0.00000" || { echo "$out"; exit 1; }
echo "$out" | grep -q "step length: +0.000 %" || { echo "$out"; exit 1; }
out=$(python3 "$src/scripts/step_bias.py" "$work/gt.txt" "$work/short.txt")
echo "$out" | grep -q "step length: -1.000 % (-0.490 m over 49.000 m)" || { echo "$out"; exit 1; }
out=$(python3 "$src/scripts/step_bias.py" "$work/gt.txt" "$work/gt.txt")
echo "$out" | grep -q "about x y z: mean +0.00000 +0.00000 +0.00000" || { echo "$out"; exit 1; }
echo "1 2 3" > "$work/bad.txt"
if python3 "$src/scripts/step_bias.py" "$work/gt.txt" "$work/bad.txt" 2> "$work/err.txt"; then exit 1; fi
grep -q "bad.txt:1: expected 12 numbers" "$work/err.txt"

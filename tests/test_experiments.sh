#!/usr/bin/env bash
# The experiment runner end to end on a tiny simulated sequence: runs, tables, plots, and a resumed rerun
# that recomputes nothing. Usage: test_experiments.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/apps/sp_simulate" --output "$work/root" --seq 10 --frames 40 --profile country --quiet >/dev/null
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends loam,nonsense \
  --build "$build" --output "$work/exp" --jobs 2 > "$work/first.txt"
grep -q "front-end nonsense unavailable" "$work/first.txt"
grep -q "loam seq 10 delta 1: done" "$work/first.txt"
grep -q "loam seq 10 delta 3: done" "$work/first.txt"
test -s "$work/exp/tables.md" && grep -q "## Table 3: frame skipping" "$work/exp/tables.md"
test -s "$work/exp/plots/10_d3.svg"
test "$(wc -l < "$work/exp/runs/loam/d3/10_frames.txt")" -eq 14   # frames 0, 3, ..., 39
python3 - "$work/exp/summary.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
assert len(runs) == 2, runs
assert all(r["frontend"] == "loam" for r in runs)
PY
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends loam \
  --build "$build" --output "$work/exp" > "$work/second.txt"
test "$(grep -c ': cached' "$work/second.txt")" -eq 2
echo "experiment runner: ok"

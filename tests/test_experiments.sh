#!/usr/bin/env bash
# The experiment runner end to end on a tiny simulated sequence: runs, tables, plots, the results document
# (provenance, Tables 1-3, figures; KISS-ICP and the real drive when ../shared is there, a clear "not
# measured" when not), bad input, and a resumed rerun that recomputes nothing.
# Usage: test_experiments.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shared=$(cd "$src/.." && pwd)/shared
"$build/apps/sp_simulate" --output "$work/root" --seq 10 --frames 40 --profile country --quiet >/dev/null
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends aloam,nonsense \
  --build "$build" --output "$work/exp" --jobs 2 --doc "$work/doc/results.md" --reg-pairs 2 \
  --reg-methods icp_p2plane,loam > "$work/first.txt"
grep -q "front-end nonsense unavailable" "$work/first.txt"
grep -q "aloam seq 10 delta 1: done" "$work/first.txt"
grep -q "aloam seq 10 delta 3: done" "$work/first.txt"
grep -q "rate aloam seq 10: done" "$work/first.txt"   # the rate round, on all 40 frames of the sequence
test -s "$work/exp/tables.md" && grep -q "## Table 3: frame skipping" "$work/exp/tables.md"
test -s "$work/exp/plots/10_d3.svg"
test "$(wc -l < "$work/exp/runs/aloam/d3/10_frames.txt")" -eq 14   # frames 0, 3, ..., 39
python3 - "$work/exp/summary.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
assert {r["frontend"] for r in runs} <= {"aloam", "kiss"}, runs
assert len([r for r in runs if r["frontend"] == "aloam"]) == 2, runs
# The default (kitti) level writes a reference with errors and the exact trajectory: both evaluated.
assert all(r["t_rel_exact"] >= 0 for r in runs), runs  # 40 frames: no 100 m segment, both 0
PY
grep -q "## Table 3: frame skipping (against the exact trajectory)" "$work/exp/tables.md"

# The results document: provenance header, the three tables with every system, figures beside it.
doc=$work/doc/results.md
for key in "| command |" "| commit |" "| weights | \`models/stickypillars.safetensors\` (sha256" "| date |" "| machine |" \
           "| dataset | simulated" "## Table 1: registration" "### Table 2: odometry at delta 1" \
           "### Table 3: frame skipping" "### Pipeline rate at delta 1" "| paper mean 00-10 (real KITTI) |" \
           "ours: ICP point-to-plane" "## Figures"; do
  grep -qF -- "$key" "$doc" || { echo "results doc lacks '$key'"; exit 1; }
done
grep -q "^| Seq. | A-LOAM | KISS-ICP |" "$doc" || grep -q "^| Seq. | A-LOAM |$" "$doc"
test -s "$work/doc/figures/10_d1.svg"
test -s "$work/doc/figures/10_d3_tl_aloam.svg"
if command -v rsvg-convert >/dev/null; then test -s "$work/doc/figures/trajectory_10.png"; fi
if [ -x "$shared/peers/build.sh" ] || [ -f "$shared/peers/build.sh" ]; then
  grep -q "kiss seq 10 delta 1: done" "$work/first.txt"
  grep -q "^| 10 | [0-9.]* / [0-9.]* | [0-9.]* / [0-9.]* |" "$doc"           # KISS-ICP measured beside A-LOAM
  grep -q "A-LOAM / KISS-ICP" "$doc"
  grep -q "agreement with KISS-ICP" "$doc" && grep -q "| KISS-ICP | 1 | 22 | 21 |" "$doc"
  # The picture is embedded, or (a large SVG without rsvg-convert for its PNG) named with the reason.
  grep -q "figures/match_kitti00" "$doc" || grep -q "its PNG copy needs rsvg-convert" "$doc"
fi

# Bad input: a clear error and a non-zero exit.
if python3 "$src/scripts/run_experiments.py" --deltas 1,x --build "$build" --output "$work/bad" 2> "$work/bad.txt"; then
  echo "bad --deltas accepted"; exit 1
fi
grep -q "comma-separated integers" "$work/bad.txt"

# Resumed, without ../shared: nothing recomputed, the peer and the real drive reported as not measured.
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends aloam \
  --build "$build" --output "$work/exp" --shared "$work/no-shared" --no-registration --doc "$work/doc2.md" \
  > "$work/second.txt"
test "$(grep -c ': cached' "$work/second.txt")" -eq 2
grep -q "rate aloam seq 10: done" "$work/second.txt"  # the rate is measured anew, never cached
grep -q "KISS-ICP not measured: $work/no-shared/peers absent" "$work/second.txt"
grep -q "not measured: $work/no-shared/peers absent" "$work/doc2.md"
grep -q "not measured: $work/no-shared/kitti_raw absent" "$work/doc2.md"
grep -q "not measured: --no-registration" "$work/doc2.md"

# A sequence made anew (another seed: other scans, reference and exact trajectory) changes the stamps too.
rm -rf "$work/root"
"$build/apps/sp_simulate" --output "$work/root" --seq 10 --frames 40 --profile country --seed 2 --quiet >/dev/null
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends aloam \
  --build "$build" --output "$work/exp" --shared "$work/no-shared" --no-registration --no-doc > "$work/anew.txt"
test "$(grep -c ': cached' "$work/anew.txt")" -eq 0
grep -q "aloam seq 10 delta 1: done" "$work/anew.txt"

# Other weights (or a rebuilt program) change the runs' stamps: nothing stale is reported as cached.
cp "$src/models/stickypillars.safetensors" "$work/other.safetensors"
printf 'x' >> "$work/other.safetensors"
python3 "$src/scripts/run_experiments.py" --kitti-root "$work/root" --seqs 10 --deltas 1,3 --frontends aloam \
  --build "$build" --output "$work/exp" --shared "$work/no-shared" --no-registration --no-doc \
  --weights "$work/other.safetensors" > "$work/third.txt"
test "$(grep -c ': cached' "$work/third.txt")" -eq 0
grep -q "aloam seq 10 delta 3: done" "$work/third.txt"
echo "experiment runner: ok"

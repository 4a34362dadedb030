#!/usr/bin/env bash
# sp_pseudo_gt end to end on a short simulated sequence (30 frames, 8.5 m): the default odometry chain
# (sp_odom's pipeline, A-LOAM front-end) follows the true poses within 0.05 m at the end and each step; the
# GICP chain with the pair refinement (the earlier default) within 0.05 m a step but drifts more (measured
# 0.015 against 0.21 m at the end); an unknown chain fails with a message; --elevation-correction reaches
# the effective config of sp_pseudo_gt and sp_register_bench. Errors by scripts/step_error.py.
# Usage: test_pseudo_gt_cli.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/apps/sp_simulate" --output "$work/root" --seq 00 --frames 30 --profile urban --seed 31 \
  --realism basic --quiet > /dev/null  # basic: poses/ is the exact trajectory
gt="$work/root/poses/00.txt"
n=$(wc -l < "$gt")
awk 'END { exit !(sqrt($4 * $4 + $8 * $8 + $12 * $12) > 5) }' "$gt"  # the route covers more than 5 m
seq 0 $((n - 1)) > "$work/frames.txt"
printf "0\n%d\n" $((n - 1)) > "$work/end_frames.txt"
error_m() {  # RESULT FRAMES: the largest step error (m) against the true poses
  python3 "$src/scripts/step_error.py" "$1" "$2" "$gt" | awk '{ print $2 }'
}
check() {  # poses file, largest end error (m): every step within 0.05 m, frames 0 -> last within the bound
  [ "$(wc -l < "$1")" = "$n" ]
  sed -n "1p;${n}p" "$1" > "$work/ends.txt"
  local worst end
  worst=$(error_m "$1" "$work/frames.txt")
  end=$(error_m "$work/ends.txt" "$work/end_frames.txt")
  echo "$1: worst step $worst m, end $end m"
  awk -v w="$worst" -v e="$end" -v bound="$2" 'BEGIN { exit !(w < 0.05 && e < bound) }'
}
"$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --output "$work/odometry" --quiet | grep -q "chain odometry (loam); pairs not refined"
check "$work/odometry/poses/00.txt" 0.05
"$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --output "$work/gicp" --chain gicp --refine --quiet | grep -q "chain gicp; [0-9]* pairs refined"
check "$work/gicp/poses/00.txt" 0.5
if "$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --chain icp 2> "$work/err.txt"; then exit 1; fi
grep -q -- "--chain" "$work/err.txt"
# KITTI's elevation artefact is undone by default (the simulated sensor has it); --elevation-correction sets
# the value the effective config records, and one beyond +-2 deg is refused naming the flag.
grep -q "^elevation_correction_deg: 0.205" "$work/gicp/config.yaml"
"$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --output "$work/raw" --chain gicp --last 5 --elevation-correction 0 \
  --quiet > /dev/null
grep -q "^elevation_correction_deg: 0$" "$work/raw/config.yaml"
if "$build/apps/sp_pseudo_gt" "$work/root" --seq 00 --elevation-correction 5 2> "$work/err.txt"; then exit 1; fi
grep -q -- "--elevation-correction" "$work/err.txt"
# The registration benchmark reads the scans the same way: its effective config records the flag's value.
"$build/apps/sp_register_bench" --by-displacement --kitti-root "$work/root" --seqs 00 --methods gicp \
  --max-displacement 2 --pairs-per-bin 1 --elevation-correction 0 --output "$work/bench" --quiet > /dev/null
grep -q "^    elevation_correction_deg: 0$" "$work/bench/config.yaml"

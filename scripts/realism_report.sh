#!/usr/bin/env bash
# Realism report: statistics of simulated scans (one per profile) beside a real KITTI scan.
# Usage: scripts/realism_report.sh [BUILD_DIR]   (the real column needs ../shared/kitti)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
OUT="$BUILD_DIR/realism"
REAL=../shared/kitti/sequences/00/velodyne/000000.bin
files=() names=()
if [[ -f "$REAL" ]]; then files+=("$REAL"); names+=(--name "real KITTI 00/000000"); fi
for profile in urban residential highway country; do
  "$BUILD_DIR/apps/sp_simulate" --output "$OUT/$profile" --seq 00 --frames 60 --profile "$profile" --quiet >/dev/null
  files+=("$OUT/$profile/sequences/00/velodyne/000059.bin"); names+=(--name "sim $profile")
done
"$BUILD_DIR/apps/sp_scan_stats" "${files[@]}" "${names[@]}"

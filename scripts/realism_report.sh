#!/usr/bin/env bash
# Realism report: statistics of simulated scans (one per profile) beside real KITTI scans: the odometry
# benchmark's 00/000000 and one scan of each raw drive in ../shared/kitti_raw (81, 82), where present.
# Usage: scripts/realism_report.sh [BUILD_DIR] [-- extra sp_simulate flags, e.g. --realism kitti]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build
if [[ $# -gt 0 && $1 != -- ]]; then BUILD_DIR=$1; shift; fi
[[ ${1:-} == -- ]] && shift
OUT="$BUILD_DIR/realism"
files=() names=()
for real in "../shared/kitti/sequences/00/velodyne/000000.bin|real KITTI 00/0" \
            "../shared/kitti_raw/sequences/81/velodyne/000010.bin|real raw 81/10" \
            "../shared/kitti_raw/sequences/82/velodyne/000020.bin|real raw 82/20"; do
  if [[ -f ${real%%|*} ]]; then files+=("${real%%|*}"); names+=(--name "${real##*|}"); fi
done
for profile in urban residential highway country; do
  "$BUILD_DIR/apps/sp_simulate" --output "$OUT/$profile" --seq 00 --frames 60 --profile "$profile" --quiet "$@" >/dev/null
  files+=("$OUT/$profile/sequences/00/velodyne/000059.bin"); names+=(--name "sim $profile")
done
"$BUILD_DIR/apps/sp_scan_stats" "${files[@]}" "${names[@]}"

#!/usr/bin/env bash
# The main job on the embedded default: install what is missing, build, simulate a KITTI-format test
# sequence (07, urban) when it is not there yet, and report what was written and how long it took.
# Usage: scripts/quickstart.sh        (env: SP_BUILD_DIR=build, SP_FRAMES=300)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh
BUILD_DIR=${SP_BUILD_DIR:-build}
FRAMES=${SP_FRAMES:-300}
ROOT="$BUILD_DIR/sim_kitti"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target sp_simulate sp_scan_stats
built=$(date +%s)
echo "== build: $((built - start)) s"

if [[ ! -f "$ROOT/poses/07.txt" ]] || [[ $(wc -l < "$ROOT/poses/07.txt") -lt $FRAMES ]]; then
  "$BUILD_DIR/apps/sp_simulate" --output "$ROOT" --seq 07 --frames "$FRAMES" --profile urban
else
  echo "== $ROOT/sequences/07 exists ($(wc -l < "$ROOT/poses/07.txt") frames), not regenerated"
fi
echo "== written under $ROOT:"
du -sh "$ROOT/sequences/07/velodyne" "$ROOT/poses/07.txt" "$ROOT/sequences/07/calib.txt" "$ROOT/sequences/07/times.txt"
echo "== scan statistics (first simulated scan$( [[ -f ../shared/kitti/sequences/00/velodyne/000000.bin ]] && echo ' beside a real KITTI scan')):"
real=()
[[ -f ../shared/kitti/sequences/00/velodyne/000000.bin ]] && real=(../shared/kitti/sequences/00/velodyne/000000.bin --name "real KITTI 00")
"$BUILD_DIR/apps/sp_scan_stats" "${real[@]}" "$ROOT/sequences/07/velodyne/000000.bin" --name "sim 07" | head -8
echo "== total: $(( $(date +%s) - start )) s"

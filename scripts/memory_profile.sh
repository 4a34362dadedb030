#!/usr/bin/env bash
# Peak memory of sp_odom along a long simulated sequence: memory must stay flat on a long run.
#   scripts/memory_profile.sh [FRAMES] [FRONTEND] [EVERY]
# Simulates sequence 00 (urban) with FRAMES frames (default 4000) under $SP_MEMPROF_ROOT (default
# build/memprof) when it is missing, runs sp_odom --frontend FRONTEND (default loam) on it and samples
# /proc/PID/status once a second; prints VmRSS and the peak VmHWM at every EVERY-th frame (default 1000).
# Samples also go to ROOT/memory_FRONTEND.tsv (seconds, frames written, VmRSS KiB, VmHWM KiB).
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${1:-4000}
FRONTEND=${2:-loam}
EVERY=${3:-1000}
BUILD_DIR=${SP_BUILD_DIR:-build}
ROOT=${SP_MEMPROF_ROOT:-$BUILD_DIR/memprof}
for bin in sp_simulate sp_odom; do
  [[ -x "$BUILD_DIR/apps/$bin" ]] || { echo "memory_profile: build $BUILD_DIR/apps/$bin first" >&2; exit 2; }
done
if [[ $(ls "$ROOT/sequences/00/velodyne" 2>/dev/null | wc -l) -ne $FRAMES ]]; then
  rm -rf "$ROOT/sequences/00" "$ROOT/poses/00.txt"
  "$BUILD_DIR/apps/sp_simulate" --output "$ROOT" --seq 00 --frames "$FRAMES" --quiet
fi
out="$ROOT/odom_$FRONTEND"
rm -rf "$out"
"$BUILD_DIR/apps/sp_odom" --kitti-root "$ROOT" --seq 00 --frontend "$FRONTEND" --output "$out" --quiet \
  >"$ROOT/odom_$FRONTEND.log" 2>&1 &
pid=$!
tsv="$ROOT/memory_$FRONTEND.tsv"
printf 'seconds\tframes\tvm_rss_kib\tvm_hwm_kib\n' >"$tsv"
start=$(date +%s)
next=$EVERY
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  hwm=$(awk '/^VmHWM:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [[ -n "$rss" ]] || break
  frames=0
  [[ -f "$out/00_frames.txt" ]] && frames=$(wc -l <"$out/00_frames.txt")
  printf '%s\t%s\t%s\t%s\n' $(($(date +%s) - start)) "$frames" "$rss" "$hwm" >>"$tsv"
  while [[ $frames -ge $next ]]; do
    printf 'frames %5d: VmRSS %4d MiB, peak (VmHWM) %4d MiB\n' "$next" $((rss / 1024)) $((hwm / 1024))
    next=$((next + EVERY))
  done
  sleep 1
done
wait "$pid" || { echo "memory_profile: sp_odom failed (see $ROOT/odom_$FRONTEND.log)" >&2; exit 1; }
# The last frames end between two samples: the run's own peak (getrusage) closes the table.
grep -E "^frames:|peak RSS" "$ROOT/odom_$FRONTEND.log"
echo "samples: $tsv"

#!/usr/bin/env bash
# Rate of sp_odom (A-LOAM + StickyPillars and A-LOAM) against KISS-ICP, measured back to back on the same
# frames in one run: on a shared machine only ratios from the same run are comparable.
# usage: scripts/rate_ratio.sh ROOT SEQ [--skip D] [--first F] [--last L] [--build DIR] [--kiss BIN] [--out DIR]
#        [--repeat N]
#   ROOT: a KITTI-layout root (sequences/SEQ/velodyne); KISS-ICP: ../shared/peers/build.sh (default
#   /tmp/sp-peers/kiss_kitti). Prints each rate (pipeline only, reading excluded, as KISS-ICP's
#   RegisterFrame time) and the ratios ours / KISS-ICP; targets: StickyPillars >= 0.7, A-LOAM >= 0.8.
#   --repeat N: N interleaved rounds of the three (a shared machine's speed drifts between runs), each
#   round's ratios, and their medians.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { sed -n 2,10p "$0"; exit 2; }
root=$1 seq=$2; shift 2
skip=1 first=0 last=-1 build="$here/build" kiss=/tmp/sp-peers/kiss_kitti out="" repeat=1
while [ $# -gt 0 ]; do
  case $1 in
    --skip) skip=$2; shift 2 ;; --first) first=$2; shift 2 ;; --last) last=$2; shift 2 ;;
    --build) build=$2; shift 2 ;; --kiss) kiss=$2; shift 2 ;; --out) out=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    *) echo "rate_ratio.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$build/apps/sp_odom" ] || { echo "rate_ratio.sh: $build/apps/sp_odom missing (build first)" >&2; exit 1; }
[ -x "$kiss" ] || { echo "rate_ratio.sh: $kiss missing: bash ../shared/peers/build.sh /tmp/sp-peers" >&2; exit 1; }
out=${out:-$(mktemp -d /tmp/rate_ratio.XXXXXX)}
mkdir -p "$out"
range=(--first "$first")
[ "$last" -ge 0 ] && range+=(--last "$last")

case $repeat in '' | *[!0-9]* | 0) echo "rate_ratio.sh: --repeat '$repeat' is not a positive count" >&2; exit 2 ;; esac
hz_of_summary() { python3 -c 'import json,sys; print("%.2f" % json.load(open(sys.argv[1]))["pipeline_hz"])' "$1"; }
rounds=()  # "sp_hz loam_hz kiss_hz" a round
for ((r = 1; r <= repeat; ++r)); do
  for fe in stickypillars loam; do
    "$build/apps/sp_odom" --kitti-root "$root" --seq "$seq" --skip "$skip" "${range[@]}" --frontend "$fe" \
      --output "$out/$fe" --quiet > "$out/$fe.log" 2>&1 || { tail -n 5 "$out/$fe.log"; exit 1; }
  done
  "$kiss" --root "$root" --seq "$seq" --skip "$skip" "${range[@]}" --out "$out/kiss.txt" \
    --frames "$out/kiss_frames.txt" > "$out/kiss.log" 2>&1 || { tail -n 5 "$out/kiss.log"; exit 1; }
  kiss_ms=$(awk '/^mean_ms_per_frame/ {print $2}' "$out/kiss.log")
  rounds+=("$(hz_of_summary "$out/stickypillars/${seq}_summary.json") $(hz_of_summary "$out/loam/${seq}_summary.json") $(python3 -c "print(1000.0 / float('$kiss_ms'))")")
done
python3 - "${rounds[@]}" <<'PY'
import statistics, sys
rounds = [tuple(map(float, r.split())) for r in sys.argv[1:]]
for k, (sp, loam, kiss) in enumerate(rounds, 1):
    if len(rounds) > 1:
        print(f"round {k}")
    print(f"KISS-ICP                 {kiss:6.1f} Hz")
    print(f"A-LOAM + StickyPillars   {sp:6.1f} Hz  ratio {sp / kiss:.2f} (target >= 0.70)")
    print(f"A-LOAM                   {loam:6.1f} Hz  ratio {loam / kiss:.2f} (target >= 0.80)")
if len(rounds) > 1:
    sp = statistics.median(r[0] / r[2] for r in rounds)
    loam = statistics.median(r[1] / r[2] for r in rounds)
    print(f"median of {len(rounds)} rounds: A-LOAM + StickyPillars ratio {sp:.2f} (target >= 0.70), "
          f"A-LOAM ratio {loam:.2f} (target >= 0.80)")
PY
echo "outputs: $out"

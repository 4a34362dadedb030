#!/usr/bin/env bash
# Runs sp_odom (both front-ends) and KISS-ICP at several frame deltas on one sequence and prints one row per
# run: t_rel / r_rel (sp_eval, devkit), the largest step error against the reference (> 1 m: lost) and the
# front-end fallbacks.
# usage: scripts/heldout_table.sh ROOT SEQ OUT [--deltas "1 3 5 10"] [--last L] [--build DIR] [--kiss BIN]
#        [--frontends "stickypillars loam"] [--no-kiss] [--config FILE]
#   Without ROOT/poses/SEQ.txt (a real drive with no ground truth) KISS-ICP at delta 1 is the reference
#   and no t_rel is given.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 3 ] || { sed -n 2,9p "$0"; exit 2; }
root=$1 seq=$2 out=$3; shift 3
deltas="1 3 5 10" last=-1 build="$here/build" kiss=/tmp/sp-peers/kiss_kitti frontends="stickypillars loam" with_kiss=1 config=()
while [ $# -gt 0 ]; do
  case $1 in
    --deltas) deltas=$2; shift 2 ;; --last) last=$2; shift 2 ;; --build) build=$2; shift 2 ;;
    --kiss) kiss=$2; shift 2 ;; --frontends) frontends=$2; shift 2 ;; --no-kiss) with_kiss=0; shift ;;
    --config) config=(--config "$2"); shift 2 ;;
    *) echo "heldout_table.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
range=()
[ "$last" -ge 0 ] && range=(--last "$last")
gt="$root/poses/$seq.txt"
ref="$gt" ref_frames=""
if [ ! -f "$gt" ]; then
  "$kiss" --root "$root" --seq "$seq" "${range[@]}" --out "$out/kiss_ref.txt" --frames "$out/kiss_ref_frames.txt" \
    > "$out/kiss_ref.log" 2>&1
  ref="$out/kiss_ref.txt" ref_frames="$out/kiss_ref_frames.txt"
fi
row() {  # name delta poses frames [summary]
  local name=$1 d=$2 poses=$3 frames=$4 summary=${5:-} trel="-" rrel="-" fb="-"
  if [ -f "$gt" ]; then
    "$build/apps/sp_eval" --gt "$gt" --result "$poses" --frames "$frames" --json "$poses.eval.json" > /dev/null
    read -r trel rrel < <(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%.2f %.2f" % (j["t_rel"], j["r_rel"]))' "$poses.eval.json")
  fi
  [ -n "$summary" ] && fb=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%d/%d" % (j["fallbacks"], j["frames"]))' "$summary")
  local step
  step=$(python3 "$here/scripts/step_error.py" "$poses" "$frames" "$ref" $ref_frames)
  printf "%-14s delta %-3s t_rel %6s %%  r_rel %6s  %s  fallbacks %s\n" "$name" "$d" "$trel" "$rrel" "$step" "$fb"
}
for d in $deltas; do
  for fe in $frontends; do
    dir="$out/$fe/d$d"
    mkdir -p "$dir"
    "$build/apps/sp_odom" --kitti-root "$root" --seq "$seq" --skip "$d" "${range[@]}" --frontend "$fe" "${config[@]}" \
      --output "$dir" --quiet > "$dir.log" 2>&1
    row "$fe" "$d" "$dir/$seq.txt" "$dir/${seq}_frames.txt" "$dir/${seq}_summary.json"
  done
  if [ "$with_kiss" = 1 ]; then
    "$kiss" --root "$root" --seq "$seq" --skip "$d" "${range[@]}" --out "$out/kiss_d$d.txt" \
      --frames "$out/kiss_d${d}_frames.txt" > "$out/kiss_d$d.log" 2>&1
    row kiss-icp "$d" "$out/kiss_d$d.txt" "$out/kiss_d${d}_frames.txt"
  fi
done

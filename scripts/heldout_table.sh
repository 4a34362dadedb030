#!/usr/bin/env bash
# Runs sp_odom (both front-ends) and KISS-ICP at several frame deltas on one sequence and prints one row per
# run: t_rel / r_rel (sp_eval, devkit), the largest step error against the reference (> 1 m: lost) and the
# front-end fallbacks. At a delta D > 1 a run's row also gives the delta-1 run's t_rel on the same segment
# starts (the devkit starts a segment every 10 evaluated frames, so delta D has D times fewer segments, all
# starting at frames 0, 10 D, 20 D, ...; on a short sequence that sample alone moves t_rel) and the ratio.
# usage: scripts/heldout_table.sh ROOT SEQ OUT [--deltas "1 3 5 10"] [--last L] [--build DIR] [--kiss BIN]
#        [--frontends "stickypillars loam"] [--no-kiss] [--config FILE]
#   Without ROOT/poses/SEQ.txt (a real drive with no ground truth) KISS-ICP at delta 1 is the reference
#   and no t_rel is given. With ROOT/truth/SEQ.txt (a simulated `kitti`-level world, whose poses/ is a
#   reference with errors) each row also gives t_rel against that exact trajectory, and the largest step
#   error is measured against it.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 3 ] || { sed -n 2,10p "$0"; exit 2; }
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
gt="$root/poses/$seq.txt" truth="$root/truth/$seq.txt"
ref="$gt" ref_frames=""
[ -f "$truth" ] && ref="$truth"
if [ ! -f "$gt" ]; then
  "$kiss" --root "$root" --seq "$seq" "${range[@]}" --out "$out/kiss_ref.txt" --frames "$out/kiss_ref_frames.txt" \
    > "$out/kiss_ref.log" 2>&1
  ref="$out/kiss_ref.txt" ref_frames="$out/kiss_ref_frames.txt"
fi
t_rel_of() {  # eval.json -> "t_rel r_rel"
  python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%.2f %.2f" % (j["t_rel"], j["r_rel"]))' "$1"
}
row() {  # name delta poses frames [summary] [delta-1 poses] [delta-1 frames]
  local name=$1 d=$2 poses=$3 frames=$4 summary=${5:-} d1_poses=${6:-} d1_frames=${7:-} trel="-" rrel="-" fb="-" same="" exact=""
  if [ -f "$gt" ]; then
    "$build/apps/sp_eval" --gt "$gt" --result "$poses" --frames "$frames" --json "$poses.eval.json" > /dev/null
    read -r trel rrel < <(t_rel_of "$poses.eval.json")
    if [ "$d" -gt 1 ] && [ -f "$d1_poses" ]; then
      "$build/apps/sp_eval" --gt "$gt" --result "$d1_poses" --frames "$d1_frames" --step $((10 * d)) \
        --json "$poses.delta1_same_starts.json" > /dev/null
      same=$(python3 -c 'import json,sys; a,b=(json.load(open(f))["t_rel"] for f in sys.argv[1:])
print("delta1_same_starts %.2f %% ratio %s" % (b, "%.2f" % (a / b) if b > 0 else "-"))' "$poses.eval.json" "$poses.delta1_same_starts.json")
    fi
  fi
  if [ -f "$truth" ]; then
    "$build/apps/sp_eval" --gt "$truth" --result "$poses" --frames "$frames" --json "$poses.exact.json" > /dev/null
    exact="exact $(t_rel_of "$poses.exact.json" | sed 's/ / \/ /')"
  fi
  [ -n "$summary" ] && fb=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%d/%d" % (j["fallbacks"], j["frames"]))' "$summary")
  local step
  step=$(python3 "$here/scripts/step_error.py" "$poses" "$frames" "$ref" $ref_frames)
  printf "%-14s delta %-3s t_rel %6s %%  r_rel %6s  %s  fallbacks %s  %s%s\n" "$name" "$d" "$trel" "$rrel" "$step" "$fb" "$same" "${exact:+  $exact}"
}
d1=""  # the delta-1 runs of this invocation, once made (never an earlier one's)
for d in $deltas; do
  for fe in $frontends; do
    dir="$out/$fe/d$d"
    mkdir -p "$dir"
    "$build/apps/sp_odom" --kitti-root "$root" --seq "$seq" --skip "$d" "${range[@]}" --frontend "$fe" "${config[@]}" \
      --output "$dir" --quiet > "$dir.log" 2>&1
    row "$fe" "$d" "$dir/$seq.txt" "$dir/${seq}_frames.txt" "$dir/${seq}_summary.json" \
      ${d1:+"$out/$fe/d1/$seq.txt" "$out/$fe/d1/${seq}_frames.txt"}
  done
  if [ "$with_kiss" = 1 ]; then
    "$kiss" --root "$root" --seq "$seq" --skip "$d" "${range[@]}" --out "$out/kiss_d$d.txt" \
      --frames "$out/kiss_d${d}_frames.txt" > "$out/kiss_d$d.log" 2>&1
    row kiss-icp "$d" "$out/kiss_d$d.txt" "$out/kiss_d${d}_frames.txt" "" ${d1:+"$out/kiss_d1.txt" "$out/kiss_d1_frames.txt"}
  fi
  if [ "$d" = 1 ]; then d1=yes; fi
done

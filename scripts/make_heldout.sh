#!/usr/bin/env bash
# The held-out (development) worlds 21-30: the seeds, profiles and stretches of the real KITTI trajectories
# of docs/pipeline_robustness.md#held-out-sequences-and-commands, at one realism level, all under one root.
# Never trained on; the odometry's settings were chosen on them (development results, docs/test_set.md).
# usage: scripts/make_heldout.sh OUT [--realism kitti|basic|clean] [--worlds "21 22 ..."] [--build DIR]
#        [--poses-dir ../shared/kitti/poses]
# A world already under OUT (its sequences/NN/simulator.yaml) is kept.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 1 ] || { sed -n 2,7p "$0"; exit 2; }
out=$1; shift
realism=kitti worlds="21 22 23 24 25 26 27 28 29 30" build="$here/build" poses="$here/../shared/kitti/poses"
while [ $# -gt 0 ]; do
  case $1 in
    --realism) realism=$2; shift 2 ;; --worlds) worlds=$2; shift 2 ;; --build) build=$2; shift 2 ;;
    --poses-dir) poses=$2; shift 2 ;;
    *) echo "make_heldout.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
# id profile seed trajectory first last (last -1: the whole trajectory)
specs="21 residential 4242 05 0 599
22 urban 9191 08 0 299
23 residential 5151 08 500 899
24 highway 2718 01 0 399
25 country 6060 09 0 399
26 urban 3131 08 0 299
27 country 8080 10 0 399
28 residential 7373 06 0 399
29 highway 9494 04 0 -1
30 urban 1212 02 0 399"
mkdir -p "$out/cuts"
for w in $worlds; do
  line=$(grep "^$w " <<< "$specs") || { echo "make_heldout.sh: --worlds: '$w' is not a held-out world (21-30)" >&2; exit 2; }
  read -r id profile seed traj first last <<< "$line"
  [ -f "$out/sequences/$id/simulator.yaml" ] && continue
  src="$poses/$traj.txt"
  [ -f "$src" ] || { echo "make_heldout.sh: $src: no such pose file (--poses-dir)" >&2; exit 2; }
  frames=()
  if [ "$first" -gt 0 ]; then  # a stretch from its middle: cut (as the documented commands do)
    python3 "$here/scripts/cut_poses.py" "$src" "$first" "$last" "$out/cuts/$id.txt" > /dev/null
    src="$out/cuts/$id.txt"
  elif [ "$last" -ge 0 ]; then
    frames=(--frames $((last + 1)))
  fi
  "$build/apps/sp_simulate" --output "$out" --seq "$id" "${frames[@]}" --profile "$profile" --seed "$seed" \
    --poses "$src" --realism "$realism" --quiet
done

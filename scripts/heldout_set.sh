#!/usr/bin/env bash
# The held-out (development) worlds at one realism level, every system at several frame deltas: the worlds
# made by scripts/make_heldout.sh under ROOT, then per world scripts/heldout_table.sh twice, once for
# StickyPillars, A-LOAM's step under the same gate and map, and KISS-ICP (OUT/runs_NN.txt), once for the
# A-LOAM baseline (configs/aloam_baseline.yaml, OUT/runs_baseline_NN.txt). A file already there is not
# made again, so a second call resumes (remove a file to run its systems again). scripts/heldout_summary.py OUT prints the table.
# usage: scripts/heldout_set.sh ROOT OUT [--worlds "21 22 ..."] [--deltas "1 5 10"] [--realism kitti]
#        [--build DIR] [--kiss BIN]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { sed -n 2,8p "$0"; exit 2; }
root=$1 out=$2; shift 2
worlds="21 22 23 24 25 26 27 28 29 30" deltas="1 5 10" realism=kitti build="$here/build" kiss=()
while [ $# -gt 0 ]; do
  case $1 in
    --worlds) worlds=$2; shift 2 ;; --deltas) deltas=$2; shift 2 ;; --realism) realism=$2; shift 2 ;;
    --build) build=$2; shift 2 ;; --kiss) kiss=(--kiss "$2"); shift 2 ;;
    *) echo "heldout_set.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bash "$here/scripts/make_heldout.sh" "$root" --worlds "$worlds" --realism "$realism" --build "$build"
mkdir -p "$out"
table() {  # NAME WORLD [heldout_table.sh options]: OUT/NAME_WORLD.txt, written whole once its runs end
  local name=$1 w=$2; shift 2
  [ -s "$out/${name}_$w.txt" ] && return
  bash "$here/scripts/heldout_table.sh" "$root" "$w" "$out/$name/$w" --deltas "$deltas" --build "$build" "$@" \
    > "$out/${name}_$w.txt.tmp"
  mv "$out/${name}_$w.txt.tmp" "$out/${name}_$w.txt"
}
for w in $worlds; do
  table runs "$w" "${kiss[@]}"
  table runs_baseline "$w" --frontends loam --config "$here/configs/aloam_baseline.yaml" --no-kiss
done

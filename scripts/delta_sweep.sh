#!/usr/bin/env bash
# Every front-end and KISS-ICP at frame deltas 1-10, 15 and 20 on the development worlds and the real drives
# (scripts/heldout_table.sh on each), one table file a sequence under OUT: the runs behind
# docs/motion_gate.md. scripts/delta_table.py turns two such directories (a baseline and a change) into the
# markdown table.
# usage: scripts/delta_sweep.sh OUT [--build DIR] [--frontends "stickypillars loam cv"] [--deltas "..."] [--no-kiss]
#        [--sequences "build/heldout:21 build/heldout:22 build/unseen2:29 ../shared/kitti_raw:81 ../shared/kitti_raw:82"]
#        [--config FILE]   (sp_odom's --config for every run: an ablation's settings)
#   The simulated worlds are made with the commands of docs/pipeline_robustness.md#held-out-sequences-and-commands;
#   a sequence whose root is missing is skipped with a note.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 1 ] || { sed -n 2,9p "$0"; exit 2; }
out=$1; shift
build="$here/build" frontends="stickypillars loam cv" deltas="1 2 3 4 5 6 7 8 9 10 15 20" kiss=() config=()
sequences="build/heldout:21 build/heldout:22 build/unseen2:29 ../shared/kitti_raw:81 ../shared/kitti_raw:82"
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;; --frontends) frontends=$2; shift 2 ;; --deltas) deltas=$2; shift 2 ;;
    --sequences) sequences=$2; shift 2 ;; --no-kiss) kiss=(--no-kiss); shift ;;
    --config) config=(--config "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"); shift 2 ;;
    *) echo "delta_sweep.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
cd "$here"
for s in $sequences; do
  root=${s%%:*} seq=${s##*:}
  if [ ! -d "$root/sequences/$seq" ]; then echo "delta_sweep.sh: $root/sequences/$seq missing, skipped" >&2; continue; fi
  scripts/heldout_table.sh "$root" "$seq" "$out/$seq" --deltas "$deltas" --frontends "$frontends" --build "$build" \
    "${kiss[@]}" "${config[@]}" > "$out/$seq.table"
  echo "$out/$seq.table"
done

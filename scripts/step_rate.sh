#!/usr/bin/env bash
# The time a frame at larger frame deltas against delta 1 (issue [product] item 5: delta 5 <= 2.5 x,
# delta 10 <= 4 x), A-LOAM + StickyPillars beside KISS-ICP on the same frames, interleaved in one run.
# usage: scripts/step_rate.sh ROOT SEQ [--deltas "1 5 10"] [--last L] [--repeat N] [--build DIR]
#        [--base DIR] [--kiss BIN] [--out DIR]
#   Per delta: the mean ms a frame (sp_odom's stages.total; KISS-ICP's RegisterFrame mean) and t_rel [%]
#   (sp_eval against ROOT/poses/SEQ.txt when present), then each delta's time over delta 1's, the medians of
#   N interleaved rounds (a shared machine's speed drifts between runs). --base DIR: a second build (e.g. an
#   older commit's) run beside, its rows marked "base". KISS-ICP: ../shared/peers/build.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { sed -n 2,9p "$0"; exit 2; }
root=$1 seq=$2; shift 2
deltas="1 5 10" last=-1 repeat=1 build="$here/build" base="" kiss=/tmp/sp-peers/kiss_kitti out=""
while [ $# -gt 0 ]; do
  case $1 in
    --deltas) deltas=$2; shift 2 ;; --last) last=$2; shift 2 ;; --repeat) repeat=$2; shift 2 ;;
    --build) build=$2; shift 2 ;; --base) base=$2; shift 2 ;; --kiss) kiss=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "step_rate.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
case $repeat in '' | *[!0-9]* | 0) echo "step_rate.sh: --repeat '$repeat' is not a positive count" >&2; exit 2 ;; esac
[ -d "$root/sequences/$seq/velodyne" ] || { echo "step_rate.sh: $root/sequences/$seq/velodyne missing" >&2; exit 1; }
for b in "$build" ${base:+"$base"}; do
  [ -x "$b/apps/sp_odom" ] || { echo "step_rate.sh: $b/apps/sp_odom missing (build first)" >&2; exit 1; }
done
[ -x "$kiss" ] || { echo "step_rate.sh: $kiss missing: bash ../shared/peers/build.sh /tmp/sp-peers" >&2; exit 1; }
out=${out:-$(mktemp -d /tmp/step_rate.XXXXXX)}
mkdir -p "$out"
range=()
[ "$last" -ge 0 ] && range+=(--last "$last")
gt="$root/poses/$seq.txt"
results="$out/results.tsv"  # round system delta ms t_rel, one line a run, written as each finishes
printf 'round\tsystem\tdelta\tms\tt_rel\n' > "$results"

t_rel_of() {  # poses frames -> t_rel or "-"
  if [ -f "$gt" ] && "$build/apps/sp_eval" --gt "$gt" --result "$1" --frames "$2" --json "$1.eval.json" > /dev/null 2>&1; then
    python3 -c 'import json,sys; print("%.4f" % json.load(open(sys.argv[1]))["t_rel"])' "$1.eval.json"
  else
    echo "-"
  fi
}
run_ours() {  # round name build delta
  local dir="$out/r$1/$2/d$4"
  mkdir -p "$dir"
  "$3/apps/sp_odom" --kitti-root "$root" --seq "$seq" --skip "$4" "${range[@]}" --output "$dir" --quiet \
    > "$dir/log" 2>&1 || { tail -n 5 "$dir/log" >&2; exit 1; }
  local ms
  ms=$(python3 -c 'import json,sys; print("%.1f" % json.load(open(sys.argv[1]))["stages"]["total"]["mean_ms"])' \
    "$dir/${seq}_summary.json")
  printf '%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$4" "$ms" "$(t_rel_of "$dir/$seq.txt" "$dir/${seq}_frames.txt")" >> "$results"
}
run_kiss() {  # round delta
  local dir="$out/r$1/kiss/d$2"
  mkdir -p "$dir"
  "$kiss" --root "$root" --seq "$seq" --skip "$2" "${range[@]}" --out "$dir/$seq.txt" --frames "$dir/frames.txt" \
    > "$dir/log" 2>&1 || { tail -n 5 "$dir/log" >&2; exit 1; }
  printf '%s\tKISS-ICP\t%s\t%s\t%s\n' "$1" "$2" "$(awk '/^mean_ms_per_frame/ {print $2}' "$dir/log")" \
    "$(t_rel_of "$dir/$seq.txt" "$dir/frames.txt")" >> "$results"
}
for ((r = 1; r <= repeat; ++r)); do
  for d in $deltas; do
    run_ours "$r" ours "$build" "$d"
    [ -n "$base" ] && run_ours "$r" base "$base" "$d"
    run_kiss "$r" "$d"
  done
done
python3 - "$results" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
systems = list(dict.fromkeys(r["system"] for r in rows))
deltas = list(dict.fromkeys(int(r["delta"]) for r in rows))
def median(system, delta, key):
    v = [r[key] for r in rows if r["system"] == system and int(r["delta"]) == delta]
    num = [float(x) for x in v if x not in ("-", "")]
    return statistics.median(num) if num else None
print("system      delta   ms/frame   x delta 1   t_rel %")
for s in systems:
    one = median(s, deltas[0], "ms")
    for d in deltas:
        ms, t = median(s, d, "ms"), median(s, d, "t_rel")
        ratio = f"{ms / one:9.2f}" if ms and one else "        -"
        print(f"{s:10s} {d:6d} {ms:10.1f} {ratio}   {t if t is not None else '-'}")
PY
echo "per run: $results"

#!/usr/bin/env bash
# scripts/offset_sweep.py end to end on a small simulated sequence: runs from several first frames, the table
# with its ratio, a rerun that runs nothing, another front-end or an ablation's config that runs again, and
# bad input refused.
# Usage: test_offset_sweep.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/apps/sp_simulate" --output "$work/root" --seq 10 --frames 160 --profile country --quiet >/dev/null
sweep() { python3 "$src/scripts/offset_sweep.py" "$work/root" 10 --deltas 3 --offsets 2 --no-kiss --out "$work/out" \
  --eval-build "$build" "$@"; }
# The same program under two labels: the same poses from each first frame, so the ratio is 1.
sweep --build a="$build" --build b="$build" > "$work/table.md" 2> "$work/log.txt"
test "$(wc -l < "$work/out/rows.jsonl")" -eq 4                       # first frames 0 and 2, two labels
grep -q "^a delta 3 first 2: t_rel" "$work/log.txt"
cell="[0-9.]* +- [0-9.]* ([0-9.]*-[0-9.]*)"
grep -q "^| 3 | 0,2 | $cell | $cell | 1.00 x (2) |$" "$work/table.md" \
  || { cat "$work/table.md"; echo "offset_sweep: unexpected table"; exit 1; }
python3 - "$work/out/rows.jsonl" <<'PY'
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1])]
assert sorted((r["system"], r["first"]) for r in rows) == [("a", 0), ("a", 2), ("b", 0), ("b", 2)], rows
assert all(0 < r["t_rel"] < 1 and r["max_step_m"] < 1 for r in rows), rows   # held, and measured on 100 m+
assert rows[0]["made_by"].startswith("stickypillars:"), rows[0]
PY
# A rerun runs nothing; another front-end under the same label runs again.
sweep --build a="$build" --build b="$build" > /dev/null 2> "$work/again.txt"
if grep -q "first" "$work/again.txt"; then echo "offset_sweep: a finished row ran again"; exit 1; fi
sweep --build a="$build" --frontend loam > /dev/null 2> "$work/loam.txt"
test "$(grep -c "^a delta 3 first" "$work/loam.txt")" -eq 2
# An ablation's config: other runs.
sweep --build a="$build" --config a="$src/configs/ablations/no_constant_acceleration.yaml" \
  > /dev/null 2> "$work/abl.txt"
test "$(grep -c "^a delta 3 first" "$work/abl.txt")" -eq 2
# Bad input: a clear error and a non-zero exit.
expect_error() {  # message, then the arguments
  local message=$1; shift
  if python3 "$src/scripts/offset_sweep.py" --eval-build "$build" "$@" > /dev/null 2> "$work/err.txt"; then
    echo "accepted: $*"; exit 1
  fi
  grep -qF -- "$message" "$work/err.txt" || { cat "$work/err.txt"; echo "no '$message' for: $*"; exit 1; }
}
expect_error "--deltas '3,x'" "$work/root" 10 --deltas 3,x --no-kiss
expect_error "--build 'nolabel'" "$work/root" 10 --build nolabel --no-kiss
expect_error "--build 'a=$work/none'" "$work/root" 10 --build a="$work/none" --no-kiss
expect_error "a reference is needed" "$work/root" 11 --no-kiss
expect_error "--config 'z=" "$work/root" 10 --build a="$build" --config z="$src/configs/aloam.yaml" --no-kiss
echo "offset sweep: ok"

#!/usr/bin/env bash
# The main job on the embedded default: install what is missing, build, simulate a KITTI-format test
# sequence (07, urban) when it is not there yet, run StickyPillars odometry (shipped weights) and the
# A-LOAM baseline at frame deltas 1 and 5 (and the peer KISS-ICP when ../shared/peers is there), evaluate
# with the KITTI devkit metric, and write the table and the trajectory plot.
# Usage: scripts/quickstart.sh        (env: SP_BUILD_DIR=build, SP_OUTPUT=results/quickstart)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh
BUILD_DIR=${SP_BUILD_DIR:-build}
OUT=${SP_OUTPUT:-results/quickstart}
ROOT="$BUILD_DIR/sim_kitti"
SEQ=07
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target sp_simulate sp_scan_stats sp_odom sp_eval sp_plot_trajectories
echo "== build: $(( $(date +%s) - start )) s"

# The same sequence as `sp_simulate --dataset` writes (and sp_odom / run_experiments.py reuse), at the
# default realism level (`kitti`: the measured errors of KITTI's sensor and reference, docs/realism.md).
LEVEL=$("$BUILD_DIR/apps/sp_simulate" --print-config | awk '/^realism:/ {print $2}')
if [[ ! -f "$ROOT/poses/$SEQ.txt" ]] || ! grep -q "^realism: $LEVEL" "$ROOT/sequences/$SEQ/simulator.yaml" 2>/dev/null; then
  "$BUILD_DIR/apps/sp_simulate" --output "$ROOT" --dataset --only $SEQ
else
  echo "== $ROOT/sequences/$SEQ exists ($(wc -l < "$ROOT/poses/$SEQ.txt") frames, realism $LEVEL), not regenerated"
fi
# poses/ is the reference as KITTI's devkit reads it (with the reference's own errors at `kitti`); truth/
# is the exact trajectory, each system's own error.
TRUTH="$ROOT/truth/$SEQ.txt"; [[ -f $TRUTH ]] || TRUTH="$ROOT/poses/$SEQ.txt"
exact() {  # DIR: t_rel against the exact trajectory
  "$BUILD_DIR/apps/sp_eval" --gt "$TRUTH" --result "$1/$SEQ.txt" --frames "$1/${SEQ}_frames.txt" --json "$1/${SEQ}_eval_exact.json" >/dev/null
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['t_rel'])" "$1/${SEQ}_eval_exact.json"
}
echo "== scan statistics$( [[ -f ../shared/kitti/sequences/00/velodyne/000000.bin ]] && echo ' beside a real KITTI scan'):"
real=()
[[ -f ../shared/kitti/sequences/00/velodyne/000000.bin ]] && real=(../shared/kitti/sequences/00/velodyne/000000.bin --name "real KITTI 00")
"$BUILD_DIR/apps/sp_scan_stats" "${real[@]}" "$ROOT/sequences/$SEQ/velodyne/000000.bin" --name "sim $SEQ" | head -6

mkdir -p "$OUT"
table="| front-end | delta | frames | t_rel [%] | r_rel [deg/100 m] | t_rel against the exact trajectory [%] | segments | fallbacks | pipeline rate |\n|---|---|---|---|---|---|---|---|---|\n"
plot_args=()
# A-LOAM as the baseline: its step without the motion gate, A-LOAM's mapping at every delta.
for frontend in stickypillars loam; do
  label=$([[ $frontend == loam ]] && echo "A-LOAM" || echo "A-LOAM + StickyPillars")
  config=$([[ $frontend == loam ]] && echo "configs/aloam_baseline.yaml" || echo "configs/stickypillars.yaml")
  for delta in 1 5; do
    dir="$OUT/${frontend}_d$delta"
    echo "== sp_odom --seq $SEQ --skip $delta --config $config"
    # Each run keeps its map (map.pcd, the frame of the poses), which sp_eval draws under the paths (plots/map.png).
    "$BUILD_DIR/apps/sp_odom" --kitti-root "$ROOT" --seq $SEQ --skip $delta --config "$config" --output "$dir" --quiet \
      --save-map "$dir/map.pcd" > "$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
    "$BUILD_DIR/apps/sp_eval" --gt "$ROOT/poses/$SEQ.txt" --result "$dir/$SEQ.txt" --frames "$dir/${SEQ}_frames.txt" \
      --json "$dir/${SEQ}_eval.json" --plots "$dir/plots" --map "$dir/map.pcd" > "$dir/${SEQ}_eval.txt"
    read -r t r n f fb hz < <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); s=json.load(open(sys.argv[2])); print(j['t_rel'], j['r_rel'], j['segments'], j['frames'], s['fallbacks'], s['pipeline_hz'])" "$dir/${SEQ}_eval.json" "$dir/${SEQ}_summary.json")
    table+=$(printf '| %s | %d | %d | %.2f | %.2f | %.2f | %d | %d | %.1f Hz |' "$label" "$delta" "$f" "$t" "$r" "$(exact "$dir")" "$n" "$fb" "$hz")"\n"
    plot_args+=(--result "$dir/$SEQ.txt" --label "$label delta $delta")
  done
done
# The peer users pick today, measured beside ours on the same scans when ../shared/peers is there.
PEERS=../shared/peers
if [[ -f $PEERS/build.sh ]]; then
  bash $PEERS/build.sh "$BUILD_DIR/peers" >/dev/null || { echo "== KISS-ICP build failed: left out"; PEERS=; }
else
  echo "== $PEERS absent: KISS-ICP left out of the table"; PEERS=
fi
if [[ -n $PEERS ]]; then
  for delta in 1 5; do
    dir="$OUT/kiss_icp_d$delta"; mkdir -p "$dir"
    echo "== KISS-ICP --seq $SEQ --skip $delta"
    "$BUILD_DIR/peers/kiss_kitti" --root "$ROOT" --seq $SEQ --skip $delta --out "$dir/$SEQ.txt" \
      --frames "$dir/${SEQ}_frames.txt" > "$dir.log" 2>&1 || { echo "== KISS-ICP failed (see $dir.log): left out"; continue; }
    "$BUILD_DIR/apps/sp_eval" --gt "$ROOT/poses/$SEQ.txt" --result "$dir/$SEQ.txt" --frames "$dir/${SEQ}_frames.txt" \
      --json "$dir/${SEQ}_eval.json" > "$dir/${SEQ}_eval.txt"
    ms=$(awk '/^mean_ms_per_frame/ {print $2}' "$dir.log")
    read -r t r n f < <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['t_rel'], j['r_rel'], j['segments'], j['frames'])" "$dir/${SEQ}_eval.json")
    table+=$(printf '| %s | %d | %d | %.2f | %.2f | %.2f | %d | - | %.1f Hz |' "KISS-ICP (peer)" "$delta" "$f" "$t" "$r" "$(exact "$dir")" "$n" "$(python3 -c "print(1000 / $ms)")")"\n"
    plot_args+=(--result "$dir/$SEQ.txt" --label "KISS-ICP delta $delta")
  done
fi
"$BUILD_DIR/apps/sp_plot_trajectories" --gt "$ROOT/poses/$SEQ.txt" "${plot_args[@]}" --output "$OUT/trajectory_$SEQ.svg" \
  --title "Sequence $SEQ (simulated) at delta 1 and 5" >/dev/null
printf "%b" "$table" | tee "$OUT/table.md"
echo "== written: $OUT/table.md, $OUT/trajectory_$SEQ.svg, $OUT/<system>_d{1,5}/ (poses, frames, config, summary, eval JSON, map.pcd, plots with map.png)"
echo "== total: $(( $(date +%s) - start )) s"

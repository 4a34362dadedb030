#!/usr/bin/env bash
# Runs the libFuzzer targets (tests/fuzz/): scripts/fuzz.sh TARGET|all SECONDS [MAX_RUNS]
#   TARGET: velodyne_bin calib times poses weights config (or all). Each runs for SECONDS (or until
#   MAX_RUNS executions) from its committed seeds in tests/fuzz/corpus/TARGET; what it learns goes to a
#   working corpus under the build directory, crash / leak / timeout inputs to $BUILD_DIR/artifacts/TARGET/.
#   Builds $SP_FUZZ_BUILD_DIR (default build-fuzz) with clang when needed; SP_FUZZ_JOBS compile jobs (1).
# Exit status: non-zero when a target found something.
set -euo pipefail
cd "$(dirname "$0")/.."
ALL=(velodyne_bin calib times poses weights config)
[[ $# -ge 2 ]] || { echo "usage: scripts/fuzz.sh TARGET|all SECONDS [MAX_RUNS]  (targets: ${ALL[*]})" >&2; exit 2; }
if [[ "$1" == all ]]; then TARGETS=("${ALL[@]}"); else TARGETS=("$1"); fi
SECONDS_EACH=$2
RUNS=${3:--1}
BUILD_DIR=${SP_FUZZ_BUILD_DIR:-build-fuzz}
for t in "${TARGETS[@]}"; do
  [[ " ${ALL[*]} " == *" $t "* ]] || { echo "fuzz.sh: unknown target '$t' (targets: ${ALL[*]})" >&2; exit 2; }
done
command -v clang++ >/dev/null || { echo "fuzz.sh: needs clang (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }

if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DSP_BUILD_FUZZERS=ON -DSP_BUILD_TESTS=OFF -DSP_BUILD_BENCHMARKS=OFF -DSP_BUILD_PYTHON=OFF >/dev/null
fi
cmake --build "$BUILD_DIR" -j"${SP_FUZZ_JOBS:-1}" --target "${TARGETS[@]/#/fuzz_}"

status=0
for t in "${TARGETS[@]}"; do
  corpus="$BUILD_DIR/corpus/$t" artifacts="$BUILD_DIR/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  log="$BUILD_DIR/fuzz_$t.log"
  # Limits: inputs up to 64 KiB, 10 s an input (a hang is a finding), 2 GiB RSS (so is a huge allocation).
  if "$BUILD_DIR/tests/fuzz/fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" -max_total_time="$SECONDS_EACH" \
       -runs="$RUNS" -max_len=65536 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
       -artifact_prefix="$artifacts/" -print_final_stats=1 >"$log" 2>&1; then
    result=ok
  else
    result="FOUND SOMETHING (see $log, inputs in $artifacts/)"
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz $t: $runs executions in ${SECONDS_EACH}s at most: $result"
done
exit $status

#!/usr/bin/env bash
# The installable library (docs/embedding.md): cmake --install into a temporary prefix, then what a user
# does with it. examples/ is configured with find_package(StickyPillarsOdometry) and built against the
# prefix, and again with pkg-config's flags alone; both run on simulated scans and must give sp_odom's poses
# on the same scans; the Python module imports from the prefix.
#   test_install.sh BUILD_DIR SOURCE_DIR SP_SIMULATE SP_ODOM
set -euo pipefail
build=$1 src=$2 simulate=$3 odom=$4
tmp=$(mktemp -d "${TMPDIR:-/tmp}/sp_install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test_install: $*" >&2; exit 1; }
prefix=$tmp/prefix

# 1. The install: headers at their repository paths, the six libraries, the package, the weights.
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install failed"; }
libdir=$(dirname "$(find "$prefix" -name libsp_pipeline.a)")
for f in include/stickypillars/pipeline/odometry_pipeline.hpp include/stickypillars/common/point_cloud.hpp \
         include/stickypillars/apps/odom_config.hpp share/stickypillars/stickypillars.safetensors; do
  [[ -f $prefix/$f ]] || fail "$f is not installed"
done
for m in common data matcher odometry mapping pipeline; do [[ -f $libdir/libsp_$m.a ]] || fail "libsp_$m.a is not installed"; done
for f in cmake/StickyPillarsOdometry/StickyPillarsOdometryConfig.cmake \
         cmake/StickyPillarsOdometry/StickyPillarsOdometryConfigVersion.cmake pkgconfig/stickypillars-odometry.pc; do
  [[ -f $libdir/$f ]] || fail "$(basename "$libdir")/$f is not installed"
done
# The odometry path embeds without the simulator (Embree), the evaluation, the registration and the cloud
# files (PCL).
if find "$prefix" \( -name 'libsp_simulator*' -o -name 'libsp_registration*' -o -name 'libsp_evaluation*' \
                     -o -name 'libsp_cloud_file*' -o -name cloud_file.hpp -o -path '*/stickypillars/simulator' \
                     -o -path '*/matcher/analysis' \) | grep -q .; then
  fail "the simulator, evaluation, registration, matcher analysis or PCL's cloud files are installed"
fi
cmp -s "$src/models/stickypillars.safetensors" "$prefix/share/stickypillars/stickypillars.safetensors" ||
  fail "the installed weights differ from models/stickypillars.safetensors"

# 2. Scans: four simulated frames, and a root without calib.txt where sp_odom writes LiDAR-frame poses (the
# example's frame).
"$simulate" --output "$tmp/sim" --seq 00 --frames 4 --quiet > /dev/null
mkdir -p "$tmp/lidar/sequences/00"
ln -s "$tmp/sim/sequences/00/velodyne" "$tmp/lidar/sequences/00/velodyne"
"$odom" --kitti-root "$tmp/lidar" --seq 00 --output "$tmp/odom" --quiet > /dev/null
scans=("$tmp"/sim/sequences/00/velodyne/*.bin)
[[ ${#scans[@]} -eq 4 ]] || fail "expected 4 simulated scans, found ${#scans[@]}"

# Poses $1 against sp_odom's: as many lines, 12 finite numbers each (%.12e: nan and inf fail the pattern),
# none more than 1e-6 apart; the sensor moved (the last pose's translation > 1 m).
compare() {
  awk -v what="$2" 'NR == FNR { for (i = 1; i <= 12; ++i) ref[FNR, i] = $i; n = FNR; next }
    { if (NF != 12) { print what ": line " FNR " has " NF " numbers"; exit 1 }
      for (i = 1; i <= 12; ++i) {
        if ($i !~ /^-?[0-9][.][0-9]+e[-+][0-9]+$/) { print what ": not a finite number: " $i; exit 1 }
        d = $i - ref[FNR, i]; if (d < 0) d = -d; if (d > max) max = d }
      m = FNR; moved = sqrt($4 * $4 + $8 * $8 + $12 * $12) }
    END { if (m != n) { print what ": " m " poses, sp_odom wrote " n; exit 1 }
          if (max > 1e-6) { print what ": differs from sp_odom by " max; exit 1 }
          if (moved < 1) { print what ": the last pose moved only " moved " m"; exit 1 }
          printf "%s: %d poses, largest difference to sp_odom %.3g, moved %.2f m\n", what, m, max, moved }' \
    "$tmp/odom/00.txt" "$1"
}

# 3. find_package: the example built against the prefix alone.
cmake -S "$src/examples" -B "$tmp/example" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/configure.log" 2>&1 ||
  { cat "$tmp/configure.log"; fail "examples/ does not configure against the prefix"; }
cmake --build "$tmp/example" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "examples/ does not build"; }
grep -q -- "-I$src\b\|-isystem $src\b" "$tmp/example/CMakeFiles/embed_odometry.dir/flags.make" &&
  fail "the example compiled with the source tree's headers"
"$tmp/example/embed_odometry" "${scans[@]}" > "$tmp/example_poses.txt"
compare "$tmp/example_poses.txt" "find_package example"

# 4. pkg-config: the include directory and the libraries, enough to build the example by hand.
export PKG_CONFIG_PATH=$libdir/pkgconfig
flags=$(pkg-config --cflags --libs stickypillars-odometry) || fail "pkg-config does not know stickypillars-odometry"
echo "pkg-config: $flags"
incdir=$(pkg-config --cflags-only-I stickypillars-odometry | tr ' ' '\n' | sed -n 's/^-I//p' | head -1)
[[ $(realpath "$incdir") == $(realpath "$prefix/include/stickypillars") ]] || fail "pkg-config's include dir is $incdir"
[[ $flags == *-lsp_pipeline* && $flags == *-lsp_common* && $flags == *"-L"* ]] || fail "pkg-config's libs lack the libraries"
weights=$(pkg-config --variable=weights stickypillars-odometry)
[[ -f $weights ]] || fail "pkg-config's weights variable is $weights"
# shellcheck disable=SC2086  # the flags are words
"${CXX:-c++}" -O2 -DSP_EXAMPLE_WEIGHTS="\"$weights\"" "$src/examples/embed_odometry.cpp" -o "$tmp/embed_pc" $flags ||
  fail "the example does not build with pkg-config's flags"
"$tmp/embed_pc" "${scans[@]}" > "$tmp/pc_poses.txt"
compare "$tmp/pc_poses.txt" "pkg-config example"

# 5. Python: the module installed for /usr/bin/python3 imports from the prefix (when the build has it).
if compgen -G "$build/python/stickypillars*.so" > /dev/null; then
  pydir=$(dirname "$(find "$prefix" -name 'stickypillars*.so')")
  [[ -d $pydir ]] || fail "the Python module is built but not installed"
  PYTHONPATH=$pydir /usr/bin/python3 -c "
import sys, numpy as np, stickypillars
assert stickypillars.__file__.startswith('$prefix'), stickypillars.__file__
scan = np.fromfile('${scans[0]}', dtype=np.float32).reshape(-1, 4)
assert np.allclose(stickypillars.Odometry().register_frame(scan), np.eye(4))
print('python: stickypillars from', stickypillars.__file__)
" || fail "the installed Python module does not import or run"
fi
echo "test_install: ok"

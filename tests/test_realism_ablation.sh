#!/usr/bin/env bash
# realism_check.py's ablation levels: kitti-no-EFFECT is the kitti level with exactly that effect's sensor
# keys at their basic values (read back from the simulator's effective config), and an unknown effect is
# an error naming it.
# Usage: test_realism_ablation.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$build" "$src" "$work" <<'PY'
import subprocess, sys, types
import yaml
build, src, work = sys.argv[1:]
sys.path.insert(0, src + "/scripts")
import realism_check as rc
a = types.SimpleNamespace(build=build)
def sensor(flags):
    out = subprocess.run([build + "/apps/sp_simulate", "--print-config"] + flags, capture_output=True, text=True, check=True)
    return yaml.safe_load(out.stdout)["sensor"]
kitti, basic = sensor(["--realism", "kitti"]), sensor(["--realism", "basic"])
for effect, keys in rc.ABLATIONS.items():
    assert all(kitti[k] != basic[k] for k in keys), (effect, "the kitti level must set every key of the effect")
    got = sensor(rc.level_flags(a, "kitti-no-" + effect, work))
    for k in kitti:
        want = basic[k] if k in keys else kitti[k]
        assert got[k] == want, (effect, k, got[k], want)
assert rc.level_flags(a, "kitti", work) == ["--realism", "kitti"]
PY
if /usr/bin/python3 -c "
import sys, types; sys.path.insert(0, '$src/scripts'); import realism_check as rc
rc.level_flags(types.SimpleNamespace(build='$build'), 'kitti-no-rain', '$work')" 2> "$work/err.txt"; then
  echo "an unknown effect was accepted"; exit 1
fi
grep -q "no effect 'rain'" "$work/err.txt"

#!/usr/bin/env bash
# Installs exactly the Debian 12 packages the project needs that are missing.
# Idempotent and quiet when everything is present. Usage: scripts/setup.sh [--with-python] [--with-fuzz] [--with-docs]
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config python3
  libeigen3-dev libceres-dev libpcl-dev libnanoflann-dev libembree-dev libtbb-dev
  libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libpng-dev
)
# The training stack runs under Debian's /usr/bin/python3.
PYTHON_PACKAGES=(python3-torch python3-numpy python3-pytest python3-yaml pybind11-dev python3-dev)

# The libFuzzer targets (scripts/fuzz.sh) need clang and its runtime libraries.
FUZZ_PACKAGES=(clang libclang-rt-14-dev)

# PNG copies of the SVG figures in docs/ (scripts/run_experiments.py) need rsvg-convert.
DOCS_PACKAGES=(librsvg2-bin)

want=("${PACKAGES[@]}")
[[ "${SP_WITH_PYTHON:-0}" == "1" ]] && want+=("${PYTHON_PACKAGES[@]}")
for arg in "$@"; do
  case "$arg" in
    --with-python) want+=("${PYTHON_PACKAGES[@]}") ;;
    --with-fuzz) want+=("${FUZZ_PACKAGES[@]}") ;;
    --with-docs) want+=("${DOCS_PACKAGES[@]}") ;;
    *) echo "setup: unknown option '$arg' (--with-python, --with-fuzz, --with-docs)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "setup: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"

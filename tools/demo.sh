#!/usr/bin/env bash
# radreg demo: set up, simulate the paper's scenario (scenarios/paper.toml),
# replay it over vcan through regd, record what regd publishes, and print the
# Table 1 comparison (IGMSR, MSR, LS, RLS, KF, IGMSR-T scored from the bus)
# and the paths of the figures.
#
#   tools/demo.sh                  # everything, outputs in out/demo/
#   tools/demo.sh --no-setup       # skip bootstrap and build (already done)
#   tools/demo.sh --speed 30       # slower replay (default 60 x real time)
#   tools/demo.sh --help
#
# Setup: tools/bootstrap.sh (apt packages and .venv; RADREG_NO_APT=1 skips
# apt), a build in build/ (configured RelWithDebInfo as tools/test.sh does,
# if it is not configured yet; only regd and libradreg.so are built), and
# tools/vcan/run-on-vcan --prepare (the VM's kernel, on a host without CAN).
# Other options (--duration S, --seed N, --out DIR, --build DIR) go to
# tools/e2e/demo.py. Takes a few minutes on a 2-core machine.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

setup=1
build=build
args=()
while [ $# -gt 0 ]; do
    case $1 in
        -h|--help)
            awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "$0"
            exit 0 ;;
        --no-setup) setup=0; shift ;;
        --build) build=$2; shift 2 ;;
        --build=*) build=${1#--build=}; shift ;;
        *) args+=("$1"); shift ;;
    esac
done

step() { printf '\n==== %s\n' "$*"; }
t0=$(date +%s)
if [ $setup = 1 ]; then
    step "setup: packages and Python environment (tools/bootstrap.sh)"
    "$top/tools/bootstrap.sh"
    step "build: regd and libradreg.so in $build/"
    jobs=$(nproc 2>/dev/null || echo 2)
    [ "$jobs" -gt 2 ] && jobs=2
    if [ ! -f "$build/CMakeCache.txt" ]; then
        mkdir -p "$build"
        cmake -S "$top" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            -DRADREG_PYTHON="$top/.venv/bin/python" >"$build/configure.log" 2>&1 \
            || { cat "$build/configure.log"; exit 1; }
    fi
    cmake --build "$build" -j "$jobs" --target regd radreg_shared
    step "vcan: kernel and initramfs for the VM (tools/vcan/run-on-vcan --prepare)"
    "$top/tools/vcan/run-on-vcan" --prepare
fi
step "run: simulate, replay over vcan through regd, record, score"
"$top/.venv/bin/python" "$top/tools/e2e/demo.py" --build "$build" "${args[@]+"${args[@]}"}"
printf '\ndemo: %ss in all\n' "$(( $(date +%s) - t0 ))"

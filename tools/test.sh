#!/usr/bin/env bash
# Set up a fresh machine and run every test of radreg:
#   tools/test.sh            # everything (what CI runs, via .ci/run)
#   RADREG_TEST_QUICK=1 tools/test.sh   # main build and Python tests only
#
# Stages (each prints its name and time):
#   setup      apt packages + .venv (tools/bootstrap.sh)
#   main       gcc, double: Check tests, build checks, vcan tests in a VM, packaging
#   python     pytest tests/python against build/src/libradreg.so
#   doc        the API reference (doxygen): fails on an undocumented public symbol
#   float      gcc, rr_real = float: the Check tests again
#   asan       gcc + AddressSanitizer + UBSan: the Check tests again
#   e2e        regd over a real vcan (VM): scenarios, bad input, overload, link
#              faults, restarts, kill -9; once with build/, once with build-asan/
#   clang      clang, double, regd without libsystemd: -Werror build and the Check tests
#   m32        -m32: libraries build; an installed-style consumer runs
#   target     the CMake presets m4f (Cortex-M4F, float) and m7 (Cortex-M7, double) in
#              QEMU: core and codec suites, host/target agreement, firmware replay of
#              paper.toml against regd (build/), cross consumer, bench, stacks
#   sizes      the memory figures quoted in README.md, from W = 128 builds
#   fuzz       clang libFuzzer: frame decoder and candump parser, short runs
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
export CK_FORK=no
jobs=$(nproc 2>/dev/null || echo 2)
py="$top/.venv/bin/python"
t_all=$(date +%s)

stage() {
    printf '\n==== %s\n' "$*"
    t_stage=$(date +%s)
}
done_stage() {
    printf '==== done in %ss\n' "$(( $(date +%s) - t_stage ))"
}
configure_build() { # dir, cmake args...
    local dir=$1; shift
    mkdir -p "$dir"
    cmake -S "$top" -B "$dir" -G Ninja -DRADREG_PYTHON="$py" "$@" >"$dir/configure.log" 2>&1 \
        || { cat "$dir/configure.log"; return 1; }
    cmake --build "$dir" -j "$jobs"
}

stage setup
"$top/tools/bootstrap.sh"
# The vcan VM's kernel and initramfs (cached in .cache/vcan): fails loudly here
# if a package is missing, rather than in the middle of a test.
"$top/tools/vcan/run-on-vcan" --prepare
done_stage

stage "main (gcc, double)"
configure_build build -DCMAKE_BUILD_TYPE=RelWithDebInfo
ctest --test-dir build --output-on-failure -j "$jobs"
done_stage

stage "python (pytest tests/python)"
RADREG_LIB="$top/build/src/libradreg.so" "$py" -m pytest -q -p no:cacheprovider tests/python
done_stage

stage "doc (API reference from the public headers: an undocumented symbol fails it)"
cmake --build build --target doc
test -s build/doc/html/index.html
done_stage

if [ "${RADREG_TEST_QUICK:-0}" = 1 ]; then
    echo "RADREG_TEST_QUICK=1: skipping the variant builds"
    exit 0
fi

# The variants rerun the unit tests; the VM-based tests ran once above.
novm='vcan'

stage "float (gcc, rr_real = float)"
configure_build build-float -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRADREG_REAL_FLOAT=ON
ctest --test-dir build-float --output-on-failure -j "$jobs" -E "$novm"
done_stage

stage "asan (gcc, AddressSanitizer + UBSan)"
configure_build build-asan -DCMAKE_BUILD_TYPE=Debug -DRADREG_SANITIZE=ON
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -E "$novm|install_consumer"
done_stage

stage "e2e (regd over vcan: tests/e2e against build/ and build-asan/, one VM)"
"$top/tools/e2e/run" build build-asan
done_stage

stage "clang (double, regd without libsystemd)"
# Also the build without libsystemd: regd's sd_notify calls compile to nothing
# (tests/regd/test_systemd.py skips the notify tests for it).
CC=clang configure_build build-clang -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRADREG_SYSTEMD=OFF
ctest --test-dir build-clang --output-on-failure -j "$jobs" -E "$novm"
done_stage

stage "m32 (gcc -m32)"
configure_build build-m32 -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS=-m32 \
    -DRADREG_BUILD_TESTS=OFF -DRADREG_BUILD_SHARED=OFF -DRADREG_BUILD_DAEMON=OFF -DRADREG_BUILD_BENCH=OFF
cmake --install build-m32 --prefix build-m32/prefix >/dev/null
gcc -m32 -std=c99 -Wall -Wextra -Werror -pedantic -Ibuild-m32/prefix/include \
    -o build-m32/consumer tests/consumer/main.c build-m32/prefix/lib/libradreg.a -lm
build-m32/consumer
file build-m32/consumer | grep -q "32-bit" || { echo "m32: consumer is not a 32-bit program"; exit 1; }
done_stage

stage "target (presets m4f and m7: on-target suites and firmware replay in QEMU)"
# The firmware replay compares with regd --replay of the main build (build/).
for preset in m4f m7; do
    # a build-m4f of the former compile-only stage is not a preset build: start afresh
    if [ -f "build-$preset/CMakeCache.txt" ] && ! grep -q '^RADREG_CAN_REAL_FLOAT' "build-$preset/CMakeCache.txt"; then
        rm -rf "build-$preset"
    fi
    mkdir -p "build-$preset"
    cmake --preset "$preset" -DRADREG_PYTHON="$py" -DRADREG_HOST_REGD="$top/build/tools/regd/regd" \
        >"build-$preset/configure.log" 2>&1 || { cat "build-$preset/configure.log"; exit 1; }
    cmake --build --preset "$preset" -j "$jobs"
    ctest --preset "$preset" -j "$jobs"
done
# README.md quotes the M4F image's RAM (.data + .bss): it must be this build's.
got=$(ctest --preset m4f -R '^firmware_ram$' -V | sed -n 's/.*firmware RAM: .* = \([0-9]*\) bytes.*/\1/p')
readme=$(grep -o 'primary estimator take [0-9]* bytes' README.md | tr -dc 0-9)
[ -n "$got" ] && [ "$got" = "$readme" ] || { echo "README says the M4F firmware takes $readme bytes, the build says $got"; exit 1; }
echo "firmware RAM = $got bytes (M4F preset): matches README.md"
done_stage

stage "sizes (README's memory table, W = 128 builds)"
for prec in double float; do
    flag=OFF; [ $prec = float ] && flag=ON
    configure_build build-w128-$prec -DRADREG_IGMSR_MAX_WINDOW=128 -DRADREG_MSR_MAX_WINDOW=128 \
        -DRADREG_REAL_FLOAT=$flag -DRADREG_BUILD_TESTS=OFF -DRADREG_BUILD_SHARED=OFF \
        -DRADREG_BUILD_DAEMON=OFF >/dev/null
    col=2; [ $prec = float ] && col=3
    for st in rr_igmsr rr_pairing; do
        got=$(build-w128-$prec/bench/rr_sizes | awk -v s=$st '$1 == s {print $2}')
        readme=$(grep -E "^\| \`$st\`" README.md | awk -F'|' -v c=$((col + 1)) '{print $c}' | tr -dc 0-9)
        [ "$got" = "$readme" ] || { echo "README says sizeof($st) = $readme ($prec), the build says $got"; exit 1; }
        echo "sizeof($st) = $got bytes ($prec, W = 128): matches README.md"
    done
done
done_stage

stage "fuzz (clang libFuzzer, short runs)"
CC=clang configure_build build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRADREG_FUZZ=ON \
    -DRADREG_FUZZ_SECONDS="${RADREG_FUZZ_SECONDS:-20}"
ctest --test-dir build-fuzz --output-on-failure -R '^fuzz_'
done_stage

printf '\nall tests passed in %ss\n' "$(( $(date +%s) - t_all ))"

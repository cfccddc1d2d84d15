#!/usr/bin/env bash
# Benchmarks of the core: builds Release libraries in double and float
# (build-bench, build-bench-float), runs bench/bench_core.py (C timings and
# the NumPy reference on identical work, JSON lines on stdout) and writes
# docs/benchmarks.md.   tools/bench.sh [--runs N]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
"$top/tools/bootstrap.sh"
for v in double float; do
    dir=build-bench; flag=OFF
    [ $v = float ] && { dir=build-bench-float; flag=ON; }
    cmake -S . -B $dir -G Ninja -DCMAKE_BUILD_TYPE=Release -DRADREG_REAL_FLOAT=$flag \
        -DRADREG_BUILD_TESTS=OFF -DRADREG_BUILD_DAEMON=OFF >/dev/null
    cmake --build $dir --target bench_core >/dev/null
done
exec "$top/.venv/bin/python" bench/bench_core.py build-bench build-bench-float \
    --markdown docs/benchmarks.md "$@"

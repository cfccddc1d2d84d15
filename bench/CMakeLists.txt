# Benchmarks (not tests): run them with tools/bench.sh, which builds both
# precisions in Release mode and compares against the NumPy reference.
add_executable(bench_core bench_core.c)
target_link_libraries(bench_core PRIVATE radreg)
radreg_strict(bench_core)

add_executable(rr_sizes rr_sizes.c)
target_link_libraries(rr_sizes PRIVATE radreg)
radreg_strict(rr_sizes)

# On-target tests: the core's and the codec's Check test cases, compiled for
# the board of the toolchain file (RADREG_BOARD) against tests/target/check.h
# (a bare-metal stand-in for Check) and run by ctest inside QEMU
# (CMAKE_CROSSCOMPILING_EMULATOR, cmake/qemu-mps2).
#   cmake --preset m4f && cmake --build --preset m4f && ctest --preset m4f

if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    set(_radreg_python_default ${PROJECT_SOURCE_DIR}/.venv/bin/python)
else()
    set(_radreg_python_default "")
endif()
set(RADREG_PYTHON "${_radreg_python_default}" CACHE FILEPATH
    "Host Python with cantools (writes the codec's test vectors on the host)")

add_library(radreg_check_shim STATIC check.c)
# check.h here is found before any real <check.h>
target_include_directories(radreg_check_shim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
radreg_strict(radreg_check_shim)

# radreg_target_test(<name> SOURCES <files...> LIBS <targets...>)
function(radreg_target_test name)
    cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${A_SOURCES})
    target_link_libraries(${name} PRIVATE ${A_LIBS} radreg_check_shim m)
    radreg_board_link(${name})
    radreg_strict(${name})
    # -Wno-format: the tests' diagnostics print uint32_t with %u / %X, which is
    # unsigned long on arm-none-eabi (only the failure text depends on it).
    # _DEFAULT_SOURCE: newlib shows POSIX strtok_r under -std=c99 only so.
    target_compile_options(${name} PRIVATE -Wno-double-promotion -Wno-float-conversion -Wno-format)
    target_compile_definitions(${name} PRIVATE _DEFAULT_SOURCE)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS target TIMEOUT 900)
endfunction()

set(_core ${PROJECT_SOURCE_DIR}/tests/core)
set(_can ${PROJECT_SOURCE_DIR}/tests/can)
foreach(t geometry sample estimators pairing)
    radreg_target_test(target_${t} SOURCES ${_core}/test_${t}.c LIBS radreg)
endforeach()
radreg_target_test(target_can_codec SOURCES ${_can}/test_codec.c LIBS radreg_can)
radreg_target_test(target_can_assembler SOURCES ${_can}/test_assembler.c LIBS radreg_can)
radreg_target_test(target_can_candump SOURCES ${_can}/test_candump.c LIBS radreg_canio)
target_compile_definitions(target_can_candump PRIVATE RADREG_CAN_TEST_DATA="${_can}/data")

# The cantools vectors are written on the host (Python) and read by the
# target through semihosting.
set(_vectors ${CMAKE_CURRENT_BINARY_DIR}/vectors.txt)
radreg_target_test(target_can_vectors SOURCES ${_can}/test_vectors.c LIBS radreg_can)
target_compile_definitions(target_can_vectors PRIVATE RADREG_CAN_VECTORS_PATH="${_vectors}")
if(RADREG_PYTHON)
    add_test(NAME target_can_gen_vectors
        COMMAND ${RADREG_PYTHON} ${_can}/gen_vectors.py ${_vectors})
else()
    add_test(NAME target_can_gen_vectors COMMAND ${CMAKE_COMMAND}
        "-DMSG=No host Python with cantools: run tools/bootstrap.sh or pass -DRADREG_PYTHON=..."
        -P ${_can}/fail.cmake)
endif()
set_tests_properties(target_can_gen_vectors PROPERTIES FIXTURES_SETUP target_vectors LABELS target)
set_tests_properties(target_can_vectors PROPERTIES FIXTURES_REQUIRED target_vectors)

# Host and target agree: bit for bit where the computation uses no libm
# transcendental function, within a stated tolerance where newlib and glibc
# may differ (agreement.c says which is which).
radreg_target_test(target_agreement_run SOURCES agreement.c LIBS radreg radreg_can)
set_tests_properties(target_agreement_run PROPERTIES TIMEOUT 300)
if(NOT DEFINED RADREG_HOST_CC)
    set(RADREG_HOST_CC cc)
endif()
add_test(NAME target_host_agreement
    COMMAND ${CMAKE_COMMAND} -DHOST_CC=${RADREG_HOST_CC} -DSRC=${PROJECT_SOURCE_DIR}
            -DBUILD_INCLUDE=${PROJECT_BINARY_DIR}/include -DWORK=${CMAKE_CURRENT_BINARY_DIR}/agreement
            "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DTARGET_ELF=$<TARGET_FILE:target_agreement_run>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/agreement.cmake)
set_tests_properties(target_host_agreement PROPERTIES LABELS target TIMEOUT 300)

# The float codec links no soft-float double (__aeabi_d*: add, mul, div,
# compare, conversions); the example firmware's image is checked in
# firmware/example (the core's only double code is the by-name configuration
# setters, rr_*_config_set(key, double), which a firmware need not link).
if(RADREG_CAN_REAL_FLOAT)
    add_test(NAME target_codec_no_soft_double
        COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DFILES=$<TARGET_FILE:radreg_can>"
                -P ${CMAKE_CURRENT_SOURCE_DIR}/no_soft_double.cmake)
    set_tests_properties(target_codec_no_soft_double PROPERTIES LABELS target)
endif()

# The target benchmark (bench/bench_target.c), counted in instructions by
# QEMU's -icount: ctest --preset m4f -L bench -V
add_executable(bench_target ${PROJECT_SOURCE_DIR}/bench/bench_target.c)
target_link_libraries(bench_target PRIVATE radreg radreg_can m)
radreg_board_link(bench_target)
radreg_strict(bench_target)
target_compile_options(bench_target PRIVATE -Wno-double-promotion -Wno-float-conversion -Wno-format)
add_test(NAME bench_target COMMAND ${CMAKE_CROSSCOMPILING_EMULATOR} --icount $<TARGET_FILE:bench_target>)
set_tests_properties(bench_target PROPERTIES LABELS bench TIMEOUT 900)

# The installed package from a cross consumer's side (find_package(radreg) +
# this toolchain file), as core_install_consumer does on the host.
add_test(NAME target_install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
            -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer
            "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cross_consumer.cmake)
set_tests_properties(target_install_consumer PROPERTIES LABELS target TIMEOUT 600)

# Worst-case stack of every public function of the core and the codec on
# this target (GCC -fcallgraph-info=su of the same sources and flags,
# tools/dev/callgraph.py): no recursion, no VLA, and the figures of
# docs/benchmarks.md (ctest --preset m4f -R target_stack -V).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_library(radreg_callgraph_target OBJECT ${RADREG_CORE_SOURCES}
    ${PROJECT_SOURCE_DIR}/drivers/can/codec.c ${PROJECT_SOURCE_DIR}/drivers/can/assembler.c
    ${PROJECT_SOURCE_DIR}/drivers/can/candump.c)
target_include_directories(radreg_callgraph_target PRIVATE
    ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
target_compile_options(radreg_callgraph_target PRIVATE -ffp-contract=off -fcallgraph-info=su)
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/meanshift.c TARGET_DIRECTORY radreg_callgraph_target
    PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
# (the interpreter by path: an imported executable would get the emulator)
add_test(NAME target_stack
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/dev/callgraph.py
            ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/radreg_callgraph_target.dir --max-stack 4096)
set_tests_properties(target_stack PROPERTIES LABELS target)

# The emulator passes the exit status through (0 and 3), and a failing
# assertion fails its test: the suites above can fail.
radreg_target_test(target_exit_status SOURCES exit_status.c LIBS m)
set_tests_properties(target_exit_status PROPERTIES PASS_REGULAR_EXPRESSION "expf\\(1.5\\) = 4.481689")
add_test(NAME target_exit_status_3 COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DELF=$<TARGET_FILE:target_exit_status>
    -DARGS=3 -DEXPECT=3 "-DREGEX=exiting with 3" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_status.cmake)
add_test(NAME target_exit_status_fault COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
    -DELF=$<TARGET_FILE:target_exit_status> -DARGS=fault -DEXPECT=99 "-DREGEX=reading unmapped memory"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_status.cmake)
set_tests_properties(target_exit_status_fault PROPERTIES LABELS target)
add_executable(target_check_fails failing_check.c)
target_link_libraries(target_check_fails PRIVATE radreg_check_shim)
radreg_board_link(target_check_fails)
radreg_strict(target_check_fails)
add_test(NAME target_check_fails COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DELF=$<TARGET_FILE:target_check_fails>
    -DEXPECT=1 "-DREGEX=FAIL core:one_is_two:0.*Checks: 2, Failures: 1"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_status.cmake)
set_tests_properties(target_exit_status_3 target_check_fails PROPERTIES LABELS target)

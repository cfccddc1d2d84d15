# tests/fuzz: libFuzzer targets for the CAN frame decoder, the candump line
# parser and the pairing engine (random plots, times over the whole int64
# range). Built only with -DRADREG_FUZZ=ON and clang:
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DRADREG_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_can_frame fuzz_candump fuzz_pairing
#   ctest --test-dir build-fuzz -R '^fuzz_'
# Each ctest run is short (RADREG_FUZZ_SECONDS, default 20 s); for a long run
# call the binary directly, e.g.
#   build-fuzz/tests/fuzz/fuzz_candump -max_total_time=3600 /tmp/corpus tests/fuzz/corpus/candump
# The seed corpora in corpus/ are written by make_seeds.py and (fuzz_pairing)
# make_pairing_seeds.py; fuzz_regd_config's and fuzz_regd_state's by
# make_regd_seeds.py (regd's example configuration, hostile variants, state
# files written by regd).
if(NOT RADREG_FUZZ)
    return()
endif()
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RADREG_FUZZ=ON needs clang (libFuzzer): -DCMAKE_C_COMPILER=clang")
endif()

set(RADREG_FUZZ_SECONDS 20 CACHE STRING "Seconds per fuzz target in the ctest run")
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                -fno-omit-frame-pointer -g)
set(_can ${PROJECT_SOURCE_DIR}/drivers/can)

# The library sources are compiled into each target so that they carry the
# coverage instrumentation libFuzzer needs (the radreg_can archive does not).
function(radreg_fuzz_target name)
    add_executable(${name} ${name}.c ${ARGN})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include
        ${PROJECT_BINARY_DIR}/include)
    target_compile_options(${name} PRIVATE ${_fuzz_flags})
    target_link_options(${name} PRIVATE ${_fuzz_flags})
    radreg_strict(${name})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
    file(MAKE_DIRECTORY ${work})
    # The first corpus directory is the writable one (in the build tree); the
    # committed seeds are read only.
    add_test(NAME ${name}
        COMMAND ${name} -max_total_time=${RADREG_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                -print_final_stats=1 -dict=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict
                -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}-
                ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    # the run's own length plus room for start-up and the final merge, so
    # that a longer RADREG_FUZZ_SECONDS does not end in a ctest timeout
    math(EXPR _timeout "${RADREG_FUZZ_SECONDS} + 100")
    set_tests_properties(${name} PROPERTIES TIMEOUT ${_timeout})
endfunction()

radreg_fuzz_target(fuzz_can_frame ${_can}/codec.c ${_can}/assembler.c)
radreg_fuzz_target(fuzz_candump ${_can}/codec.c ${_can}/candump.c)
# The core with UBSan: any signed overflow in time arithmetic aborts.
radreg_fuzz_target(fuzz_pairing ${RADREG_CORE_SOURCES})
target_link_libraries(fuzz_pairing PRIVATE m)

# regd's configuration loader (INI) and state-file loader (CRC recomputed),
# with the core (instrumented) and libinih (not: its code is not ours).
if(RADREG_BUILD_DAEMON)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(FUZZ_INIH REQUIRED IMPORTED_TARGET inih)
    set(_regd ${PROJECT_SOURCE_DIR}/tools/regd)
    radreg_fuzz_target(fuzz_regd_config ${RADREG_CORE_SOURCES} ${_regd}/config.c
        ${_regd}/config_ini.c ${_regd}/config_values.c ${_regd}/config_params.c
        ${_regd}/config_hash.c ${_regd}/log.c ${_can}/codec.c)
    target_include_directories(fuzz_regd_config PRIVATE ${_regd})
    target_link_libraries(fuzz_regd_config PRIVATE PkgConfig::FUZZ_INIH m)
    radreg_fuzz_target(fuzz_regd_state ${RADREG_CORE_SOURCES} ${_regd}/state.c
        ${_regd}/log.c ${_regd}/stats.c)
    target_include_directories(fuzz_regd_state PRIVATE ${_regd})
    target_link_libraries(fuzz_regd_state PRIVATE m)
endif()

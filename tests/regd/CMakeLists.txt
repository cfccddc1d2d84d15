# tests/regd: the registration daemon.
#   regd_timers  Check: timers bounded at any time (int64 limit, a day ahead, clock back)
#   regd_config  Check: the config loader (good files; bad files, exact messages)
#   regd_state   Check: the state file (round trip; truncated, corrupted, wrong
#                version / ABI / build, changed configuration -> cold start)
#   regd_include_graph  include_graph.py: no include cycle in tools/regd; the
#                state file format and the bank do not include the pipeline
#   regd_replay  pytest (test_regd.py): radsim scenarios replayed through regd:
#                convergence to truth.csv, corrected plots, bias and heartbeat
#                frames decoded with cantools, counters on corrupted logs,
#                SIGTERM + warm start, SIGHUP reloads, options and exit codes
#   regd_systemd  pytest (test_systemd.py): sd_notify READY/RELOADING/WATCHDOG/
#                STATUS on a datagram socket, journal priority prefixes, the
#                INI's estimates file reopened on SIGHUP, the unit generated
#                for the install prefix
#   regd_metrics  pytest (test_metrics.py): the Prometheus metrics file parsed
#                with prometheus_client, checked against --stats, the status
#                line and the estimates; atomic rewrites while running
#   regd_manpage  pytest (test_manpage.py): regd.8 has the options, exit
#                statuses and signals of --help and main.c; groff clean
#   regd_files   pytest (test_regd_files.py): state save through O_EXCL|O_NOFOLLOW,
#                regular files only, EACCES kept, lock, long/colliding paths,
#                estimates write errors (RLIMIT_FSIZE)
#   regd_hostile pytest (test_regd_hostile.py): generated hostile configurations
#                and logs: a one-line error with its exit code, or every frame
#                accounted for
#   regd_live_vcan  live_vcan.py: regd live on vcan0/vcan1 through
#                tools/vcan/run-on-vcan (a QEMU VM here, ~20 s): canplayer in,
#                candump out, link down/up, SIGTERM, warm restart (skipped, 77,
#                only where neither the host nor a VM can make vcan)
#   regd_missing_vcan  live_missing_vcan.py: the input interface does not
#                exist at start: regd waits (Degraded, READY=1 all the same),
#                picks it up when `ip link add` makes it, frames flow
# The in-process side of the regd-vs-in-process tests uses this build's
# libradreg (a float build's regd is compared with the float library).
set(_regd_lib_env "")
# (not a sanitized library: Python, which loads it, runs without the
# sanitizer runtime; the in-process side then uses the checkout's build/)
if(TARGET radreg_shared AND NOT RADREG_SANITIZE)
    set(_regd_lib_env "RADREG_LIB=$<TARGET_FILE:radreg_shared>")
endif()
if(NOT TARGET regd_lib)
    return() # RADREG_BUILD_DAEMON is off
endif()

radreg_check_test(regd_config SOURCES test_config.c LIBS regd_lib)
target_compile_definitions(regd_config PRIVATE REGD_SOURCE_DIR="${PROJECT_SOURCE_DIR}/tools/regd")
radreg_check_test(regd_state SOURCES test_state.c LIBS regd_lib)
radreg_check_test(regd_timers SOURCES test_timers.c LIBS regd_lib)

# The same Python convention as tests/can: RADREG_PYTHON (default .venv/bin/python,
# made by tools/bootstrap.sh) with radsim, cantools and pytest installed.
if(NOT DEFINED RADREG_PYTHON)
    if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
        set(_regd_python_default ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    else()
        set(_regd_python_default "")
    endif()
    set(RADREG_PYTHON "${_regd_python_default}" CACHE FILEPATH
        "Python with radsim, cantools and pytest (default: .venv/bin/python)")
endif()

if(RADREG_PYTHON)
    add_test(NAME regd_include_graph
        COMMAND ${RADREG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/include_graph.py
                ${PROJECT_SOURCE_DIR}/tools/regd)
    add_test(NAME regd_replay
        COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_regd.py)
    set_tests_properties(regd_replay PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        TIMEOUT 300)
    add_test(NAME regd_systemd
        COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_systemd.py)
    set_tests_properties(regd_systemd PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        TIMEOUT 300)
    add_test(NAME regd_metrics
        COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_metrics.py)
    set_tests_properties(regd_metrics PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        TIMEOUT 300)
    add_test(NAME regd_manpage
        COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_manpage.py)
    set_tests_properties(regd_manpage PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        TIMEOUT 120)
    # issue 9: files (state save, regular files only, lock, long and colliding
    # paths, estimates write errors) and hostile configurations and logs
    foreach(_t files hostile)
        add_test(NAME regd_${_t}
            COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider
                    ${CMAKE_CURRENT_SOURCE_DIR}/test_regd_${_t}.py)
        set_tests_properties(regd_${_t} PROPERTIES
            ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
            TIMEOUT 300)
    endforeach()
    add_test(NAME regd_live_vcan
        COMMAND ${RADREG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/live_vcan.py)
    set_tests_properties(regd_live_vcan PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        SKIP_RETURN_CODE 77
        TIMEOUT 300
        RUN_SERIAL TRUE)
    add_test(NAME regd_missing_vcan
        COMMAND ${RADREG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/live_missing_vcan.py)
    set_tests_properties(regd_missing_vcan PROPERTIES
        ENVIRONMENT "REGD=$<TARGET_FILE:regd>;RADREG_SOURCE_DIR=${PROJECT_SOURCE_DIR};${_regd_lib_env}"
        SKIP_RETURN_CODE 77
        TIMEOUT 300
        RUN_SERIAL TRUE)
else()
    add_test(NAME regd_replay COMMAND sh -c
        "echo 'regd_replay: no Python: RADREG_PYTHON is empty (run tools/bootstrap.sh and reconfigure, or pass -DRADREG_PYTHON=/path/to/python with radsim, cantools and pytest)' >&2; exit 1")
endif()

# SocketCAN driver tests.
#   socketcan_unit : conversion, error classification, argument checks (no CAN needed)
#   socketcan_host : the same binary as socketcan_vcan, on the host's own vcan0/vcan1
#                    (skipped, exit 77, where the host kernel has no CAN, as here)
#   socketcan_vcan : test_socketcan_vcan inside tools/vcan/run-on-vcan (a QEMU VM when
#                    the host has no vcan): one VM boot for the whole suite
radreg_check_test(socketcan_unit SOURCES test_socketcan_unit.c LIBS radreg::socketcan)

radreg_check_test(socketcan_host SOURCES test_socketcan_vcan.c LIBS radreg::socketcan)
set_tests_properties(socketcan_host PROPERTIES SKIP_RETURN_CODE 77)

# Skipped (77) only when run-on-vcan says neither the host nor a VM can work
# (e.g. qemu-system-x86 not installed); inside, a missing vcan is a failure.
set(_run_on_vcan ${PROJECT_SOURCE_DIR}/tools/vcan/run-on-vcan)
add_test(NAME socketcan_vcan
    COMMAND sh -c "\"$0\" --print-mode --ifaces vcan0:fd,vcan1 >/dev/null || exit 77; exec \"$0\" --ifaces vcan0:fd,vcan1 --timeout 600 -- \"$1\""
        ${_run_on_vcan} $<TARGET_FILE:socketcan_host>)
set_tests_properties(socketcan_vcan PROPERTIES
    ENVIRONMENT "CK_FORK=no;RADREG_SC_REQUIRE=1"
    SKIP_RETURN_CODE 77
    TIMEOUT 900
    RUN_SERIAL TRUE)

# run-on-vcan itself (a few VM boots; Python standard library only).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
    add_test(NAME run_on_vcan
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_run_on_vcan.py -v)
    set_tests_properties(run_on_vcan PROPERTIES
        SKIP_RETURN_CODE 77
        TIMEOUT 900
        RUN_SERIAL TRUE
        ENVIRONMENT "RADREG_REPO=${PROJECT_SOURCE_DIR}")
endif()

# The example firmware (main.c) and its checks:
#   firmware_replay_paper    its Bias frames on scenarios/paper.toml equal regd --replay's
#   firmware_ram             .data + .bss of the linked image (README.md's RAM figure)
#   firmware_no_soft_double  float builds: the image links no soft-float double
add_executable(rr_firmware main.c)
target_link_libraries(rr_firmware PRIVATE radreg radreg_can radreg_canio m)
radreg_board_link(rr_firmware)
radreg_strict(rr_firmware)
target_link_options(rr_firmware PRIVATE -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/rr_firmware.map)

set(RADREG_HOST_REGD "" CACHE FILEPATH
    "regd built for the host (e.g. build/tools/regd/regd): the reference of firmware_replay_paper")
if(NOT RADREG_PYTHON)
    set(_py_msg "no host Python (RADREG_PYTHON)")
endif()
add_test(NAME firmware_replay_paper
    COMMAND ${CMAKE_COMMAND} -DPYTHON=${RADREG_PYTHON} -DREGD=${RADREG_HOST_REGD}
            -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/replay
            "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DFIRMWARE=$<TARGET_FILE:rr_firmware>
            -DSAME_PRECISION=$<IF:$<BOOL:${RADREG_CAN_REAL_FLOAT}>,0,1>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/replay.cmake)
set_tests_properties(firmware_replay_paper PROPERTIES LABELS "target;firmware" TIMEOUT 900)

# The 64 KiB budget is the M4F preset's (float): two radars, IGMSR primary.
# A double build (m7) prints its figure.
if(RADREG_REAL_FLOAT)
    set(_ram_limit 65536)
else()
    set(_ram_limit 0)
endif()
add_test(NAME firmware_ram
    COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DELF=$<TARGET_FILE:rr_firmware>
            -DLIMIT=${_ram_limit} -P ${CMAKE_CURRENT_SOURCE_DIR}/ram.cmake)
set_tests_properties(firmware_ram PROPERTIES LABELS "target;firmware")

if(RADREG_REAL_FLOAT AND RADREG_CAN_REAL_FLOAT)
    add_test(NAME firmware_no_soft_double
        COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DFILES=$<TARGET_FILE:rr_firmware>
                -P ${PROJECT_SOURCE_DIR}/tests/target/no_soft_double.cmake)
    set_tests_properties(firmware_no_soft_double PROPERTIES LABELS "target;firmware")
endif()

# Runs ELF under EMULATOR and requires exit status EXPECT and output matching REGEX.
#   cmake "-DEMULATOR=<emulator;args>" -DELF=<elf> "-DARGS=<a;b>" -DEXPECT=<n> -DREGEX=<re> -P expect_status.cmake
execute_process(COMMAND ${EMULATOR} ${ELF} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out
    ERROR_VARIABLE err)
message(STATUS "exit status ${rc}; output:\n${out}${err}")
if(NOT rc STREQUAL "${EXPECT}")
    message(FATAL_ERROR "exit status ${rc}, expected ${EXPECT}")
endif()
if(NOT out MATCHES "${REGEX}")
    message(FATAL_ERROR "output does not match '${REGEX}'")
endif()

# RAM of the linked firmware: .data + .bss (static state, the receive ring,
# newlib's own), printed and checked against LIMIT bytes. The stack region
# of the linker script and newlib's heap (semihosting FILE buffers) are not
# in it; docs/benchmarks.md gives the worst-case stack.
#   cmake -DSIZE=arm-none-eabi-size -DELF=<image> -DLIMIT=65536 -P ram.cmake   (0: no limit)
execute_process(COMMAND ${SIZE} -A ${ELF} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${SIZE} -A ${ELF} failed")
endif()
set(total 0)
foreach(sec data bss)
    if(out MATCHES "\n\\.${sec}[ \t]+([0-9]+)")
        set(${sec} ${CMAKE_MATCH_1})
    else()
        set(${sec} 0)
    endif()
    math(EXPR total "${total} + ${${sec}}")
endforeach()
message(STATUS "firmware RAM: .data ${data} + .bss ${bss} = ${total} bytes (limit ${LIMIT})")
if(LIMIT GREATER 0 AND total GREATER LIMIT)
    message(FATAL_ERROR "the firmware's .data + .bss (${total} bytes) exceed ${LIMIT} bytes")
endif()

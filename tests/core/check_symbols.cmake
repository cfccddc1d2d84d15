# Proves on the built archive what the headers promise: libradreg calls no
# allocator, no I/O and no OS function. Every undefined symbol of every
# object must be on the allow-list below (libm, a few <string.h> routines,
# and compiler runtime symbols).
#   cmake -DNM=<nm> -DLIB=<libradreg.a> -P check_symbols.cmake
if(NOT NM OR NOT LIB)
    message(FATAL_ERROR "usage: cmake -DNM=<nm> -DLIB=<archive> -P check_symbols.cmake")
endif()
execute_process(COMMAND ${NM} -u ${LIB} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
execute_process(COMMAND ${NM} --defined-only ${LIB} OUTPUT_VARIABLE defined RESULT_VARIABLE rc2)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${LIB}")
endif()
# References between the archive's own objects are fine.
string(REGEX MATCHALL "[0-9a-fA-F]+ [TtDdBbRrCcWiI] [^\n]+" deflines "${defined}")
set(own "")
foreach(d IN LISTS deflines)
    string(REGEX REPLACE "^[0-9a-fA-F]+ . " "" d "${d}")
    list(APPEND own "${d}")
endforeach()
set(allowed
    # libm
    sin cos sincos atan2 sqrt exp log floor pow fabs erfc
    sinf cosf sincosf atan2f sqrtf expf logf floorf powf fabsf erfcf
    # string.h: no OS involved
    memcpy memset memmove strcmp strncmp strlen
    # compiler runtime: stack protector, PIC thunks, ifunc CPU detection (target_clones),
    # soft-float / 64-bit helpers on small targets
    __stack_chk_fail __stack_chk_guard _GLOBAL_OFFSET_TABLE_ __cpu_indicator_init __cpu_model
    __cpu_features2)
string(REPLACE "\n" ";" lines "${out}")
set(bad "")
set(count 0)
foreach(line IN LISTS lines)
    string(STRIP "${line}" line)
    if(line MATCHES "^U (.+)$")
        set(sym "${CMAKE_MATCH_1}")
        string(REGEX REPLACE "@.*$" "" sym "${sym}")
        math(EXPR count "${count} + 1")
        list(FIND allowed "${sym}" idx)
        list(FIND own "${sym}" idx_own)
        if(idx EQUAL -1 AND idx_own EQUAL -1 AND NOT sym MATCHES "^__x86\\.get_pc_thunk\\." AND NOT sym MATCHES "^__aeabi_"
           AND NOT sym MATCHES "^__(ashl|ashr|lshr|mul|div|udiv|mod|umod|fix|float|extend|trunc)[a-z0-9]+$")
            list(APPEND bad "${sym}")
        endif()
    endif()
endforeach()
if(count EQUAL 0)
    message(FATAL_ERROR "no undefined symbols read from ${LIB}: is this the right archive?")
endif()
if(bad)
    list(REMOVE_DUPLICATES bad)
    message(FATAL_ERROR "libradreg references symbols outside the allow-list: ${bad}")
endif()
message(STATUS "libradreg: ${count} undefined references, all allowed (no allocator, no I/O, no OS calls)")

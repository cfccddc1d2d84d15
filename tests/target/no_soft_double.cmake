# Fails if any of FILES (archives or ELF images) calls or contains soft-float
# double routines (__aeabi_d*, __aeabi_[fil]2d, __aeabi_d2*: libgcc's
# emulation of double arithmetic on a single-precision FPU).
#   cmake -DNM=arm-none-eabi-nm "-DFILES=a;b" -P no_soft_double.cmake
foreach(f ${FILES})
    execute_process(COMMAND ${NM} ${f} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "${NM} ${f} failed")
    endif()
    string(REGEX MATCHALL "__aeabi_(d[a-z0-9]+|[a-z0-9]+2d)" hits "${syms}")
    if(hits)
        list(REMOVE_DUPLICATES hits)
        message(FATAL_ERROR "${f} uses soft-float double: ${hits}")
    endif()
    message(STATUS "${f}: no soft-float double")
endforeach()

# radreg_strict(<target>): the project's warning policy, errors included.
# Applied PRIVATE to every target we build, so consumers are not forced into it.
function(radreg_strict tgt)
    target_compile_options(${tgt} PRIVATE
        -Wall -Wextra -Werror -pedantic -Wconversion -Wshadow
        -Wvla -Wstrict-prototypes -Wmissing-prototypes -Wcast-qual
        -Wundef -Wswitch-enum)
    if(RADREG_REAL_FLOAT)
        # In float mode an accidental double computation is a bug (soft-float on
        # the target, and a silent change of precision everywhere).
        target_compile_options(${tgt} PRIVATE -Wdouble-promotion)
    endif()
endfunction()

# radreg_export(<target>...): mark library targets for installation and export.
function(radreg_export)
    set_property(GLOBAL APPEND PROPERTY RADREG_EXPORTED_TARGETS ${ARGN})
endfunction()

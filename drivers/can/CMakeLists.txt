# drivers/can: the OS-free CAN protocol codec (radreg_can) and the stdio
# candump log reader / writer (radreg_canio). The protocol is radreg.dbc.

# Installed and in-tree names agree: radreg::can and radreg::canio.

# radreg_can: frame codec, plot assembler, candump line codec, error frames. No OS, no libm,
# no stdio: builds for a microcontroller.
add_library(radreg_can STATIC
    codec.c
    assembler.c
    candump.c
    can_error.c
)
add_library(radreg::can ALIAS radreg_can)
target_include_directories(radreg_can PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(radreg_can PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME can)
radreg_strict(radreg_can)
if(RADREG_CAN_REAL_FLOAT)
    # float codec: an accidental double computation would be soft-float on a
    # single-precision FPU.
    target_compile_options(radreg_can PRIVATE -Wdouble-promotion)
endif()
radreg_export(radreg_can)

# radreg_canio: FILE*-based line reader / writer on top of the line codec.
# Needs a C library with <stdio.h> files: glibc, or newlib on a bare-metal
# board (semihosting files, as the example firmware uses).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic" OR RADREG_BOARD)
    add_library(radreg_canio STATIC candump_io.c)
    add_library(radreg::canio ALIAS radreg_canio)
    target_link_libraries(radreg_canio PUBLIC radreg_can)
    set_target_properties(radreg_canio PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME canio)
    radreg_strict(radreg_canio)
    radreg_export(radreg_canio)
endif()

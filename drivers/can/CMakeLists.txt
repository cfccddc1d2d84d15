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
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(radreg_can PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME can)
radreg_strict(radreg_can)
radreg_export(radreg_can)

# radreg_canio: FILE*-based line reader / writer on top of the line codec.
# Left out where there is no hosted C library (bare-metal cross builds).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
    add_library(radreg_canio STATIC candump_io.c)
    add_library(radreg::canio ALIAS radreg_canio)
    target_link_libraries(radreg_canio PUBLIC radreg_can)
    set_target_properties(radreg_canio PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME canio)
    radreg_strict(radreg_canio)
    radreg_export(radreg_canio)
endif()

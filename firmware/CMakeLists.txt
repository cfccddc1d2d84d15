# firmware/: bare-metal board support (board/) and the example firmware
# (example/), built by the Cortex-M presets (CMakePresets.json: m4f, m7).

# Board support as an object library: every target executable links it.
add_library(radreg_board OBJECT ${RADREG_BOARD_SOURCES})
target_include_directories(radreg_board PUBLIC ${RADREG_BOARD_DIR})
radreg_strict(radreg_board)

# radreg_board_link(<executable>): start-up code, and relink when the memory
# map changes (the linker script is no source of the target otherwise).
function(radreg_board_link tgt)
    target_link_libraries(${tgt} PRIVATE radreg_board)
    set_property(TARGET ${tgt} APPEND PROPERTY LINK_DEPENDS ${RADREG_BOARD_DIR}/mps2.ld)
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/example/CMakeLists.txt)
    add_subdirectory(example)
endif()

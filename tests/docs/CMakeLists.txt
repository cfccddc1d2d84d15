# tests/docs: promises docs/integrating.md and the reference make.
#   core_no_global_state  no_global_state.py: no writable data (.data, .bss,
#                COMMON) in any object of the libraries' static archives
#   doc_reference  doxygen_gate.py: the `doc` target's Doxyfile builds the
#                headers clean, and an undocumented symbol fails it
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(_archives $<TARGET_FILE:radreg> $<TARGET_FILE:radreg_can>)
if(TARGET radreg_canio)
    list(APPEND _archives $<TARGET_FILE:radreg_canio>)
endif()
if(TARGET radreg_socketcan)
    list(APPEND _archives $<TARGET_FILE:radreg_socketcan>)
endif()
# The sanitizers' instrumentation adds writable data of its own (their
# per-object tables): the check is made on the uninstrumented builds.
if(NOT RADREG_SANITIZE)
    add_test(NAME core_no_global_state
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/no_global_state.py ${_archives})
endif()
if(RADREG_DOXYGEN)
    add_test(NAME doc_reference
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/doxygen_gate.py
                ${RADREG_DOXYGEN} ${PROJECT_BINARY_DIR}/Doxyfile
                ${PROJECT_SOURCE_DIR}/include/radreg ${PROJECT_BINARY_DIR}/include/radreg/rr_build.h)
    set_tests_properties(doc_reference PROPERTIES TIMEOUT 600)
endif()

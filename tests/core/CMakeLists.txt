# Check tests of the registration core.
foreach(t geometry sample estimators adaptive pairing time_order capacity nonfinite platform params)
    radreg_check_test(test_${t} SOURCES test_${t}.c LIBS radreg)
endforeach()

# The allocation claim, proven on the built archive: no allocator, no I/O,
# no OS call among libradreg's undefined symbols.
# Not with RADREG_SANITIZE: the instrumented archive calls the sanitizer runtime.
if(NOT RADREG_SANITIZE)
    add_test(NAME core_symbols_allow_list
        COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:radreg>
                -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
endif()

# No recursion, no VLA/alloca, and the worst-case stack of every public
# function, from GCC's call-graph output of the same sources.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND CMAKE_C_COMPILER_VERSION VERSION_GREATER_EQUAL 10
   AND NOT RADREG_SANITIZE)
    find_package(Python3 COMPONENTS Interpreter REQUIRED)
    add_library(radreg_callgraph OBJECT ${RADREG_CORE_SOURCES})
    target_include_directories(radreg_callgraph PRIVATE
        ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
    target_compile_options(radreg_callgraph PRIVATE -fcallgraph-info=su)
    add_test(NAME core_no_recursion
        COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/dev/callgraph.py
                ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/radreg_callgraph.dir --max-stack 4096)
    set_tests_properties(core_no_recursion PROPERTIES DEPENDS radreg_callgraph)
endif()

# Packaging: install into a scratch prefix and build a consumer against it,
# with find_package(radreg) and with pkg-config.
add_test(NAME core_install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
            -DSRC=${PROJECT_SOURCE_DIR}/tests/consumer
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCC=${CMAKE_C_COMPILER}
            -P ${PROJECT_SOURCE_DIR}/tests/consumer/run.cmake)

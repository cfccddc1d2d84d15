# tests/can: the CAN codec, assembler and candump codec (Check), their
# agreement with cantools (vectors from tests/can/gen_vectors.py) and the DBC
# checks (pytest, tests/can/test_dbc.py).

# Python with cantools (and pytest). No silent pass without it: the tests that
# need it fail with a message saying so.
if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    set(_radreg_python_default ${PROJECT_SOURCE_DIR}/.venv/bin/python)
else()
    set(_radreg_python_default "")
endif()
set(RADREG_PYTHON "${_radreg_python_default}" CACHE FILEPATH
    "Python with cantools and pytest for the CAN tests (default: .venv/bin/python)")

radreg_check_test(test_can_codec SOURCES test_codec.c LIBS radreg::can)
radreg_check_test(test_can_assembler SOURCES test_assembler.c LIBS radreg::can)
radreg_check_test(test_can_candump SOURCES test_candump.c LIBS radreg::canio)
target_compile_definitions(test_can_candump PRIVATE
    RADREG_CAN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
radreg_check_test(test_can_vectors SOURCES test_vectors.c LIBS radreg::can)
radreg_check_test(test_can_error SOURCES test_can_error.c LIBS radreg::can)

add_executable(can_write_log write_log.c)
target_link_libraries(can_write_log PRIVATE radreg::canio)
radreg_strict(can_write_log)

set(_vectors ${CMAKE_CURRENT_BINARY_DIR}/vectors.txt)
set(_c_log ${CMAKE_CURRENT_BINARY_DIR}/c_frames.log)
set(_c_expect ${CMAKE_CURRENT_BINARY_DIR}/c_frames.expect)

if(RADREG_PYTHON)
    add_test(NAME can_gen_vectors
        COMMAND ${RADREG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen_vectors.py ${_vectors})
    add_test(NAME can_dbc_py
        COMMAND ${RADREG_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_dbc.py)
else()
    string(CONCAT _msg "No Python for the cantools checks: RADREG_PYTHON is empty (its default, "
        "${PROJECT_SOURCE_DIR}/.venv/bin/python, did not exist at configure time). Run "
        "tools/bootstrap.sh and reconfigure, or pass -DRADREG_PYTHON=/path/to/python (with cantools).")
    add_test(NAME can_gen_vectors COMMAND ${CMAKE_COMMAND} "-DMSG=${_msg}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/fail.cmake)
    add_test(NAME can_dbc_py COMMAND ${CMAKE_COMMAND} "-DMSG=${_msg}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/fail.cmake)
endif()
set_tests_properties(can_gen_vectors PROPERTIES FIXTURES_SETUP can_vectors)
set_tests_properties(test_can_vectors PROPERTIES
    FIXTURES_REQUIRED can_vectors
    ENVIRONMENT "CK_FORK=no;RADREG_CAN_VECTORS=${_vectors}")

add_test(NAME can_write_log COMMAND can_write_log ${_c_log} ${_c_expect})
set_tests_properties(can_write_log PROPERTIES FIXTURES_SETUP can_c_log)
set_tests_properties(can_dbc_py PROPERTIES
    FIXTURES_REQUIRED can_c_log
    ENVIRONMENT "RADREG_C_LOG=${_c_log};RADREG_C_EXPECT=${_c_expect}")

# What the header promises, proven on the built archive and sources, with the
# same tools as the core: no allocator / I/O / OS symbol in radreg_can
# (tests/core/check_symbols.cmake) and no recursion, no VLA / alloca and a
# bounded worst-case stack (tools/dev/callgraph.py, GCC call graphs).
# Not with RADREG_SANITIZE: the instrumented archive calls the sanitizer runtime.
if(NOT RADREG_SANITIZE AND EXISTS ${PROJECT_SOURCE_DIR}/tests/core/check_symbols.cmake)
    add_test(NAME can_symbols_allow_list
        COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:radreg_can>
                -P ${PROJECT_SOURCE_DIR}/tests/core/check_symbols.cmake)
endif()
if(NOT RADREG_SANITIZE AND CMAKE_C_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_C_COMPILER_VERSION VERSION_GREATER_EQUAL 10
   AND EXISTS ${PROJECT_SOURCE_DIR}/tools/dev/callgraph.py)
    find_package(Python3 COMPONENTS Interpreter REQUIRED)
    add_library(radreg_can_callgraph OBJECT
        ${PROJECT_SOURCE_DIR}/drivers/can/codec.c
        ${PROJECT_SOURCE_DIR}/drivers/can/assembler.c
        ${PROJECT_SOURCE_DIR}/drivers/can/candump.c)
    target_include_directories(radreg_can_callgraph PRIVATE ${PROJECT_SOURCE_DIR}/include
        ${PROJECT_BINARY_DIR}/include)
    target_compile_options(radreg_can_callgraph PRIVATE -fcallgraph-info=su)
    add_test(NAME can_no_recursion
        COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/dev/callgraph.py
                ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/radreg_can_callgraph.dir --max-stack 1024)
endif()

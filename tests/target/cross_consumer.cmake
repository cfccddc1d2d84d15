# The package works for a cross build: install this cross build into a
# scratch prefix, build tests/consumer with the project's toolchain file and
# find_package(radreg), and run its programs under the board's emulator.
#   cmake -DBUILD=<cross build> -DSRC=<repo> -DTOOLCHAIN=<file> -DWORK=<scratch>
#         -DEMULATOR=<emulator;args> -P cross_consumer.cmake
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix
    RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install ${BUILD} failed")
endif()
file(STRINGS ${WORK}/prefix/lib/cmake/radreg/radregTargets.cmake links REGEX "INTERFACE_LINK_LIBRARIES")
foreach(l ${links})
    if(l MATCHES "/")
        message(FATAL_ERROR "an exported link interface names a path: ${l}")
    endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/tests/consumer -B ${WORK}/build -G Ninja
    -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN} -DCMAKE_PREFIX_PATH=${WORK}/prefix
    -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cross consumer configure failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cross consumer build (find_package + toolchain file) failed")
endif()
foreach(exe consumer consumer_can)
    execute_process(COMMAND ${EMULATOR} ${WORK}/build/${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
    message(STATUS "${exe}: ${out}")
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "${exe} under ${EMULATOR} exited ${rc}")
    endif()
endforeach()

# A minimal integrator's project: finds the installed radreg with
# find_package and links every exported library. Built by
# tests/consumer/run.cmake (host) and tests/target/cross_consumer.cmake
# (Cortex-M, with the project's toolchain file: RADREG_BOARD_SOURCES is then
# the board's start-up code).
cmake_minimum_required(VERSION 3.16)
project(radreg_consumer C)
find_package(radreg 0.1 REQUIRED COMPONENTS radreg can canio)

function(consumer name)
    add_executable(${name} ${ARGN} ${RADREG_BOARD_SOURCES})
endfunction()

consumer(consumer main.c)
target_link_libraries(consumer PRIVATE radreg::radreg)
consumer(consumer_can main_can.c)
target_link_libraries(consumer_can PRIVATE radreg::canio)
if(TARGET radreg::shared)
    consumer(consumer_shared main.c)
    target_link_libraries(consumer_shared PRIVATE radreg::shared)
endif()
if(TARGET radreg::socketcan)
    consumer(consumer_socketcan main_socketcan.c)
    target_link_libraries(consumer_socketcan PRIVATE radreg::socketcan)
endif()

# A minimal integrator's project: finds the installed radreg with
# find_package and links radreg::radreg. Built by tests/consumer/run.cmake.
cmake_minimum_required(VERSION 3.16)
project(radreg_consumer C)
find_package(radreg 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE radreg::radreg)

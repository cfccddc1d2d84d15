# Used by tests/can/CMakeLists.txt: fail a ctest test with a message.
message(FATAL_ERROR "${MSG}")

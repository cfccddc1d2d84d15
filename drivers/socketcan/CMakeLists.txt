# radreg_socketcan: the Linux SocketCAN driver (CAN_RAW, epoll, libsocketcan).
# Contract: include/radreg/socketcan.h.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)

add_library(radreg_socketcan STATIC socketcan.c)
add_library(radreg::socketcan ALIAS radreg_socketcan)
target_include_directories(radreg_socketcan PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# radreg for the shared types (rr_time_us); radreg_can for the error-frame
# classification (rr_can_classify_error); libsocketcan for controller state.
target_link_libraries(radreg_socketcan PUBLIC radreg radreg_can PkgConfig::SOCKETCAN)
set_target_properties(radreg_socketcan PROPERTIES EXPORT_NAME socketcan)
radreg_strict(radreg_socketcan)
radreg_export(radreg_socketcan)

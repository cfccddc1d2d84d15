# regd: the registration daemon (Linux). Everything but main.c is a static
# library, regd_lib, so that tests/regd can test the config loader, the state
# file and the pipeline directly. regd_lib is private to the daemon and its
# tests: not exported, not installed (its headers are not a public API).
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
# sd_notify (Type=notify, watchdog, STATUS=): optional, so that regd still
# builds without systemd (notify.c then does nothing). -DRADREG_SYSTEMD=OFF
# forces the build without it.
option(RADREG_SYSTEMD "regd: notify systemd through libsystemd when found" ON)
if(RADREG_SYSTEMD)
    pkg_check_modules(LIBSYSTEMD IMPORTED_TARGET libsystemd)
endif()

add_library(regd_lib STATIC
    bank.c
    config.c
    config_hash.c
    config_ini.c
    config_params.c
    config_values.c
    control.c
    help.c
    live.c
    log.c
    metrics.c
    notify.c
    persist.c
    pipeline.c
    publish.c
    replay.c
    report.c
    sig.c
    state.c
    stats.c
    timers.c
)
target_include_directories(regd_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(regd_lib PUBLIC radreg radreg_can radreg_socketcan PkgConfig::INIH)
radreg_strict(regd_lib)
if(RADREG_SYSTEMD AND LIBSYSTEMD_FOUND)
    target_link_libraries(regd_lib PUBLIC PkgConfig::LIBSYSTEMD)
    set_property(SOURCE notify.c APPEND PROPERTY COMPILE_DEFINITIONS REGD_HAVE_SYSTEMD=1)
    message(STATUS "regd: sd_notify through libsystemd ${LIBSYSTEMD_VERSION}")
else()
    message(STATUS "regd: without libsystemd (no sd_notify)")
endif()

add_executable(regd main.c)
target_link_libraries(regd PRIVATE regd_lib)
radreg_strict(regd)

# The unit and the default INI name the installed paths. GNUInstallDirs
# gives CMAKE_INSTALL_FULL_SYSCONFDIR = /etc for --prefix /usr (its special
# case), <prefix>/etc otherwise.
include(GNUInstallDirs)
set(REGD_CONFIG_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/regd)
set(REGD_UNIT_DIR lib/systemd/system CACHE STRING
    "regd.service install directory, relative to the prefix")
configure_file(regd.service.in ${CMAKE_CURRENT_BINARY_DIR}/regd.service @ONLY)
# regd.ini is the commented example tests/regd loads as it is; the installed
# copy is it with @REGD_CONFIG_DIR@ and the like filled in (comments only).
configure_file(regd.ini ${CMAKE_CURRENT_BINARY_DIR}/regd.ini @ONLY)
install(TARGETS regd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/regd.ini DESTINATION ${REGD_CONFIG_DIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/regd.service DESTINATION ${REGD_UNIT_DIR})
install(FILES regd.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
install(FILES ${PROJECT_SOURCE_DIR}/docs/regd.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

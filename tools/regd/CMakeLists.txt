# regd: the registration daemon (Linux). Everything but main.c is a static
# library, regd_lib, so that tests/regd can test the config loader, the state
# file and the pipeline directly. regd_lib is private to the daemon and its
# tests: not exported, not installed (its headers are not a public API).
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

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

add_executable(regd main.c)
target_link_libraries(regd PRIVATE regd_lib)
radreg_strict(regd)

include(GNUInstallDirs)
install(TARGETS regd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES regd.ini DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/regd)
install(FILES regd.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/docs/regd.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

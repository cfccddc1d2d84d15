cmake_minimum_required(VERSION 3.16)
project(radreg
    VERSION 0.1.0
    DESCRIPTION "Radar bias registration for shipborne sensor fusion (IGMSR)"
    LANGUAGES C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# ---- ABI-relevant build choices (baked into the installed rr_build.h) ------
option(RADREG_REAL_FLOAT "rr_real is float (default: double)" OFF)
option(RADREG_CAN_REAL_FLOAT "The CAN codec's rr_can_real is float (default: double; the firmware presets use float)" OFF)
set(RADREG_MAX_RADARS 8 CACHE STRING "Radars per pairing engine, main radar included")
set(RADREG_MAX_TRACKS 64 CACHE STRING "Main-radar tracks held by the pairing engine (PROTOCOL.md design load: 64 per radar)")
set(RADREG_IGMSR_MAX_WINDOW 512 CACHE STRING "Largest IGMSR / IGMSR-T window W (samples)")
set(RADREG_MSR_MAX_WINDOW 1024 CACHE STRING "MSR baseline window (samples): the largest the build allows")
option(RADREG_IGMSRA_ENSEMBLE "IGMSR-A holds its ensemble members (IGMSR, IGMSR-T, CVKF, KF); OFF: its bank alone, for small RAM (the firmware presets)" ON)
set(RADREG_MAX_PENDING 2048 CACHE STRING "Plots of non-main radars waiting for time alignment (design load: 7 radars x 64 tracks waiting up to one main scan)")

# ---- What to build ----------------------------------------------------------
option(RADREG_CORE_ONLY "Only the OS-free libraries (core and CAN codec), e.g. for a microcontroller" OFF)
option(RADREG_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(RADREG_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(CMAKE_CROSSCOMPILING OR RADREG_CORE_ONLY)
    set(_radreg_host OFF)
else()
    set(_radreg_host ON)
endif()
option(RADREG_BUILD_TESTS "Build the Check unit tests" ${_radreg_host})
option(RADREG_BUILD_SHARED "Also build libradreg.so (for the Python bindings)" ${_radreg_host})
option(RADREG_BUILD_BENCH "Build the benchmarks" ${_radreg_host})
option(RADREG_BUILD_DAEMON "Build the SocketCAN driver and regd (Linux)" ${_radreg_host})

if(RADREG_REAL_FLOAT)
    set(RR_REAL_IS_FLOAT 1)
else()
    set(RR_REAL_IS_FLOAT 0)
endif()
if(RADREG_IGMSRA_ENSEMBLE)
    set(RR_IGMSRA_ENSEMBLE_VALUE 1)
else()
    set(RR_IGMSRA_ENSEMBLE_VALUE 0)
endif()
if(RADREG_CAN_REAL_FLOAT)
    set(RR_CAN_REAL_IS_FLOAT 1)
else()
    set(RR_CAN_REAL_IS_FLOAT 0)
endif()
configure_file(include/radreg/rr_build.h.in
    ${PROJECT_BINARY_DIR}/include/radreg/rr_build.h @ONLY)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(RadregStrict)
include(GNUInstallDirs) # before the targets: their INSTALL_INTERFACE paths use it
include(RadregDoxygen)  # target doc: the API reference from the public headers

if(RADREG_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(drivers/can)
if(RADREG_BUILD_DAEMON)
    add_subdirectory(drivers/socketcan)
    add_subdirectory(tools/regd)
endif()
if(RADREG_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(RADREG_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
# Cross builds for a board (cmake/arm-none-eabi-cortex-m4f.cmake, -m7.cmake,
# CMakePresets.json): board support, the example firmware, on-target tests.
if(RADREG_BOARD)
    enable_testing()
    add_subdirectory(firmware)
    add_subdirectory(tests/target)
endif()

# ---- Install: headers, libraries, CMake package, pkg-config ------------------
# Every exported library is radreg::<name> (radreg, can, canio, socketcan,
# shared) in the CMake package and radreg[-<name>].pc for pkg-config.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/radreg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/radreg/rr_build.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/radreg)
get_property(_radreg_export GLOBAL PROPERTY RADREG_EXPORTED_TARGETS)
# NAMELINK: libradreg.so -> libradreg.so.<major> -> libradreg.so.<version>
install(TARGETS ${_radreg_export} EXPORT radregTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT radregTargets NAMESPACE radreg::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radreg)
# What the config file must recreate (find_dependency) and announce.
set(RADREG_EXPORTED_NAMES "")
foreach(t ${_radreg_export})
    get_target_property(_n ${t} EXPORT_NAME)
    if(NOT _n)
        set(_n ${t})
    endif()
    list(APPEND RADREG_EXPORTED_NAMES ${_n})
endforeach()
if(TARGET radreg_socketcan)
    set(RADREG_HAS_SOCKETCAN 1)
else()
    set(RADREG_HAS_SOCKETCAN 0)
endif()
configure_package_config_file(cmake/radregConfig.cmake.in
    ${PROJECT_BINARY_DIR}/radregConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radreg)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/radregConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/radregConfig.cmake
    ${PROJECT_BINARY_DIR}/radregConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/radreg)
# pkg-config: one module per library (cmake/pc/*.pc.in).
set(_radreg_pc radreg)
if(TARGET radreg_can)
    list(APPEND _radreg_pc radreg-can)
endif()
if(TARGET radreg_canio)
    list(APPEND _radreg_pc radreg-canio)
endif()
if(TARGET radreg_socketcan)
    list(APPEND _radreg_pc radreg-socketcan)
endif()
foreach(pc ${_radreg_pc})
    configure_file(cmake/pc/${pc}.pc.in ${PROJECT_BINARY_DIR}/pkgconfig/${pc}.pc @ONLY)
    install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/${pc}.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

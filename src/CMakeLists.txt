# libradreg: the OS-free registration core. Static by default; a shared copy
# (same objects, position independent) serves the Python bindings.
set(RADREG_CORE_SOURCES
    status.c
    geometry.c
    sample.c
    meanshift.c
    igmsr.c
    msr.c
    igmsrt.c
    ls.c
    kf.c
    cvkf.c
    igmsra.c
    estimator.c
    params.c
    pairing.c
    platform.c
    pairing_platform.c
    abi.c
)
list(TRANSFORM RADREG_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(RADREG_CORE_SOURCES ${RADREG_CORE_SOURCES} PARENT_SCOPE)

add_library(radreg_objects OBJECT ${RADREG_CORE_SOURCES})
set_target_properties(radreg_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(radreg_objects PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
radreg_strict(radreg_objects)
# Bit-identical results on every x86-64 clone (SSE2, AVX2, AVX-512), at every
# optimisation level and with sanitizers: no fused multiply-add contraction
# (clang contracts by default). Every operation is then rounded as written.
target_compile_options(radreg_objects PRIVATE -ffp-contract=off)

add_library(radreg STATIC $<TARGET_OBJECTS:radreg_objects>)
add_library(radreg::radreg ALIAS radreg)
target_include_directories(radreg PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# libm by name, never a path found at configure time: the exported target
# then says "m", which the consumer's own toolchain resolves (glibc on the
# host, newlib's libm in a cross build).
target_link_libraries(radreg PUBLIC m)
radreg_export(radreg)

if(RADREG_BUILD_SHARED)
    add_library(radreg_shared SHARED $<TARGET_OBJECTS:radreg_objects>)
    set_target_properties(radreg_shared PROPERTIES OUTPUT_NAME radreg
        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
    target_include_directories(radreg_shared PUBLIC
        $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
        $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(radreg_shared PUBLIC m)
    # Installed as libradreg.so.<version> with the libradreg.so.<major>
    # (SONAME) and libradreg.so links; exported as radreg::shared.
    set_target_properties(radreg_shared PROPERTIES EXPORT_NAME shared)
    add_library(radreg::shared ALIAS radreg_shared)
    radreg_export(radreg_shared)
endif()

# The mean-shift inner loops are written to vectorise (structure of arrays,
# explicit partial-sum lanes, a polynomial exp); -O3 lets GCC do it at its
# full cost model, and -fno-trapping-math lets it if-convert the exp's
# underflow clamp (we never enable FP traps; values and NaN/inf handling are
# unchanged). Never -ffast-math: it would drop the NaN/inf input checks.
set_source_files_properties(meanshift.c PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")

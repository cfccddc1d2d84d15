# libradreg: the OS-free registration core. Static by default; a shared copy
# (same objects, position independent) serves the Python bindings.
set(RADREG_CORE_SOURCES
    status.c
)
list(TRANSFORM RADREG_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

add_library(radreg_objects OBJECT ${RADREG_CORE_SOURCES})
set_target_properties(radreg_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(radreg_objects PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
radreg_strict(radreg_objects)

add_library(radreg STATIC $<TARGET_OBJECTS:radreg_objects>)
add_library(radreg::radreg ALIAS radreg)
target_include_directories(radreg PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_library(RADREG_LIBM m)
if(RADREG_LIBM)
    target_link_libraries(radreg PUBLIC ${RADREG_LIBM})
endif()
radreg_export(radreg)

if(RADREG_BUILD_SHARED)
    add_library(radreg_shared SHARED $<TARGET_OBJECTS:radreg_objects>)
    set_target_properties(radreg_shared PROPERTIES OUTPUT_NAME radreg
        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
    target_include_directories(radreg_shared PUBLIC
        $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
        $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
    if(RADREG_LIBM)
        target_link_libraries(radreg_shared PUBLIC ${RADREG_LIBM})
    endif()
endif()

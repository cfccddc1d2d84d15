# Unit tests (Check, found by pkg-config) and build checks, all run by ctest.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)

# radreg_check_test(<name> SOURCES <files...> LIBS <targets...>)
# One Check suite executable, registered with ctest under <name>.
function(radreg_check_test name)
    cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${A_SOURCES})
    target_link_libraries(${name} PRIVATE ${A_LIBS} PkgConfig::CHECK)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    radreg_strict(${name})
    # Tests compute their references in double on purpose, also in float builds.
    target_compile_options(${name} PRIVATE -Wno-double-promotion -Wno-float-conversion)
    add_test(NAME ${name} COMMAND ${name})
    # CK_FORK=no keeps sanitizer reports in the test's own output.
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "CK_FORK=no")
endfunction()

foreach(sub core can socketcan regd docs fuzz)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
        add_subdirectory(${sub})
    endif()
endforeach()

# Target `doc`: the API reference (HTML) from the public headers, by
# Debian's doxygen (tools/bootstrap.sh installs it). Fails when a public
# symbol is undocumented (WARN_AS_ERROR = FAIL_ON_WARNINGS in
# cmake/Doxyfile.in), listing every warning.
#   cmake --build build --target doc   ->  build/doc/html/index.html
find_program(RADREG_DOXYGEN doxygen)
if(RADREG_DOXYGEN)
    set(RADREG_DOC_DIR ${PROJECT_BINARY_DIR}/doc)
    configure_file(${CMAKE_CURRENT_LIST_DIR}/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
    add_custom_target(doc
        COMMAND ${CMAKE_COMMAND} -E make_directory ${RADREG_DOC_DIR}
        COMMAND ${RADREG_DOXYGEN} ${PROJECT_BINARY_DIR}/Doxyfile
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
        COMMENT "API reference: ${RADREG_DOC_DIR}/html/index.html (warnings fail it)"
        VERBATIM)
endif()

# Check tests of the registration core.
foreach(t geometry)
    radreg_check_test(test_${t} SOURCES test_${t}.c LIBS radreg)
endforeach()

# Check tests of the registration core.
foreach(t geometry sample estimators pairing)
    radreg_check_test(test_${t} SOURCES test_${t}.c LIBS radreg)
endforeach()

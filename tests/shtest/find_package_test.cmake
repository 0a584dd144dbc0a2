# cmake -P: install shadelab from BUILD_DIR into WORK/prefix, configure CONSUMER against it and run
# its ctest: mylib.twice must pass, mylib.broken fail, and -R must select one case.
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${CONSUMER}" -B "${WORK}/build" -G "${GENERATOR}"
                        "-DCMAKE_PREFIX_PATH=${WORK}/prefix"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed:\n${out}\n${err}")
endif()
execute_process(COMMAND "${CMAKE_CTEST_COMMAND}" --test-dir "${WORK}/build" -N
                OUTPUT_VARIABLE listed)
if(NOT listed MATCHES "consumer\\.mylib\\.twice" OR NOT listed MATCHES "consumer\\.mylib\\.broken" OR NOT listed MATCHES "Total Tests: 2")
  message(FATAL_ERROR "expected the two cases as ctest tests:\n${listed}")
endif()
execute_process(COMMAND "${CMAKE_CTEST_COMMAND}" --test-dir "${WORK}/build" -R twice --output-on-failure
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "100% tests passed, 0 tests failed out of 1")
  message(FATAL_ERROR "ctest -R twice should run and pass one test:\n${out}")
endif()
execute_process(COMMAND "${CMAKE_CTEST_COMMAND}" --test-dir "${WORK}/build" --output-on-failure
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "consumer\\.mylib\\.broken \\(Failed\\)" OR NOT out MATCHES "lib\\.shtest:4: Failure")
  message(FATAL_ERROR "the broken case should fail ctest with its report:\n${out}")
endif()
if(NOT out MATCHES "Which is: 2")
  message(FATAL_ERROR "missing values in:\n${out}")
endif()
file(REMOVE_RECURSE "${WORK}")
message(STATUS "find_package(shadelab) works from an installed prefix")

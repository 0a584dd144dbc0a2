# Run by ctest (from TEST_INCLUDE_FILES) for one shadelab_add_shader_tests() call: lists the cases
# of each file with `shadelab test --list` and adds one ctest test per case. Inputs: _shtest_* set
# by the generated include file.
# Multi-valued properties (LABELS, ENVIRONMENT) each go in one quoted argument.
macro(_shtest_set_properties test)
  set_tests_properties("${test}" PROPERTIES TIMEOUT "${_shtest_timeout}" LABELS "${_shtest_labels}"
                       WORKING_DIRECTORY "${_shtest_workdir}")
  if(_shtest_environment)
    set_tests_properties("${test}" PROPERTIES ENVIRONMENT "${_shtest_environment}")
  endif()
  if(_shtest_properties)
    set_tests_properties("${test}" PROPERTIES ${_shtest_properties})
  endif()
endmacro()

foreach(_shtest_file IN LISTS _shtest_abs_files)
  get_filename_component(_shtest_base "${_shtest_file}" NAME)
  execute_process(COMMAND "${_shtest_exe}" test --list ${_shtest_run_args} "${_shtest_file}"
                  OUTPUT_VARIABLE _shtest_out ERROR_VARIABLE _shtest_err RESULT_VARIABLE _shtest_rc TIMEOUT 60)
  if(NOT _shtest_rc EQUAL 0)
    # Not silently zero tests: a test that fails with the reason (parse error, executable not built).
    add_test("${_shtest_prefix}${_shtest_base}.NOT_DISCOVERED" "${_shtest_exe}" test --list ${_shtest_run_args} "${_shtest_file}")
    _shtest_set_properties("${_shtest_prefix}${_shtest_base}.NOT_DISCOVERED")
    continue()
  endif()
  string(REPLACE "\n" ";" _shtest_lines "${_shtest_out}")
  set(_shtest_suite "")
  foreach(_shtest_line IN LISTS _shtest_lines)
    string(REGEX REPLACE " *#.*$" "" _shtest_line "${_shtest_line}")
    if(_shtest_line MATCHES "^([A-Za-z_][A-Za-z0-9_]*)\\.$")
      set(_shtest_suite "${CMAKE_MATCH_1}")
    elseif(_shtest_line MATCHES "^  ([A-Za-z_][A-Za-z0-9_]*)$")
      set(_shtest_case "${_shtest_suite}.${CMAKE_MATCH_1}")
      add_test("${_shtest_prefix}${_shtest_case}" "${_shtest_exe}" test ${_shtest_validate} --timeout "${_shtest_watchdog}"
               --filter "${_shtest_case}" ${_shtest_run_args} "${_shtest_file}")
      _shtest_set_properties("${_shtest_prefix}${_shtest_case}")
    endif()
  endforeach()
endforeach()

# shadelab_add_shader_tests(<name> [FILES] file.shtest...
#                           [INCLUDE_DIRS dir...] [DEFINES NAME=VALUE...] [DEVICE sel] [TEST_PREFIX prefix]
#                           [TIMEOUT seconds] [WATCHDOG seconds] [NO_VALIDATE] [LABELS label...]
#                           [ENVIRONMENT VAR=value...] [PROPERTIES name value...])
#
# Registers every TEST / TEST_GRID case of the files with ctest as its own test, named
# <TEST_PREFIX><suite>.<name>, so `ctest -R fresnel` runs the fresnel cases. Each test runs
# `shadelab test --validate --filter <suite>.<name> <file>`; a failed expectation, a validation message or a
# compile error fails it. <name> is added to the LABELS (`ctest -L <name>` runs the group).
#
# Discovery happens when ctest starts (like gtest_discover_tests' PRE_TEST mode): a script added to
# the directory's TEST_INCLUDE_FILES runs `shadelab test --list` on each file. Adding a case to a
# .shtest file needs neither a re-configure nor a rebuild, and the runner's own parser decides what
# a case is (no second parser in CMake). A file that does not parse registers one failing test,
# <prefix><file>.NOT_DISCOVERED, whose output is the parse error.
#
# The shadelab executable: the target shadelab::shadelab (find_package(shadelab)), else the target
# shadelab (inside shadelab's own build), else ${SHADELAB_EXECUTABLE}.
#
# TIMEOUT (default 60) is ctest's per-test limit, a backstop behind shadelab's own watchdog
# (WATCHDOG, default 10 s per case, `--timeout`), so ctest never hangs.

set(_SHADELAB_SHADER_TESTS_DIR "${CMAKE_CURRENT_LIST_DIR}")

function(shadelab_add_shader_tests name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_VALIDATE" "DEVICE;TEST_PREFIX;TIMEOUT;WATCHDOG"
                        "FILES;INCLUDE_DIRS;DEFINES;LABELS;ENVIRONMENT;PROPERTIES")
  set(files ${arg_FILES} ${arg_UNPARSED_ARGUMENTS})
  if(NOT files)
    message(FATAL_ERROR "shadelab_add_shader_tests(${name}): no .shtest files given")
  endif()
  if(TARGET shadelab::shadelab)
    set(exe "$<TARGET_FILE:shadelab::shadelab>")
  elseif(TARGET shadelab)
    set(exe "$<TARGET_FILE:shadelab>")
  elseif(SHADELAB_EXECUTABLE)
    set(exe "${SHADELAB_EXECUTABLE}")
  else()
    message(FATAL_ERROR "shadelab_add_shader_tests(${name}): no shadelab executable (find_package(shadelab) first)")
  endif()

  set(abs_files)
  foreach(f IN LISTS files)
    get_filename_component(f "${f}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${f}")
      message(FATAL_ERROR "shadelab_add_shader_tests(${name}): ${f} does not exist")
    endif()
    list(APPEND abs_files "${f}")
  endforeach()
  set(run_args)
  foreach(d IN LISTS arg_INCLUDE_DIRS)
    get_filename_component(d "${d}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND run_args -I "${d}")
  endforeach()
  foreach(d IN LISTS arg_DEFINES)
    list(APPEND run_args -D "${d}")
  endforeach()
  if(arg_DEVICE)
    list(APPEND run_args --device "${arg_DEVICE}")
  endif()
  if(NOT DEFINED arg_WATCHDOG)
    set(arg_WATCHDOG 10)
  endif()
  if(NOT DEFINED arg_TIMEOUT)
    set(arg_TIMEOUT 60)
  endif()
  set(validate --validate)
  if(arg_NO_VALIDATE)
    set(validate)
  endif()

  # Written at generate time (the executable's path is a generator expression), read by ctest.
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_shtest_include.cmake")
  set(content "")
  foreach(var IN ITEMS abs_files run_args validate)
    string(APPEND content "set(_shtest_${var} [==[${${var}}]==])\n")
  endforeach()
  string(APPEND content "set(_shtest_exe [==[${exe}]==])\n")
  string(APPEND content "set(_shtest_prefix [==[${arg_TEST_PREFIX}]==])\n")
  string(APPEND content "set(_shtest_watchdog [==[${arg_WATCHDOG}]==])\n")
  string(APPEND content "set(_shtest_timeout [==[${arg_TIMEOUT}]==])\n")
  string(APPEND content "set(_shtest_labels [==[${name};${arg_LABELS}]==])\n")
  string(APPEND content "set(_shtest_environment [==[${arg_ENVIRONMENT}]==])\n")
  string(APPEND content "set(_shtest_workdir [==[${CMAKE_CURRENT_BINARY_DIR}]==])\n")
  string(APPEND content "set(_shtest_properties [==[${arg_PROPERTIES}]==])\n")
  string(APPEND content "include([==[${_SHADELAB_SHADER_TESTS_DIR}/ShadelabShaderTestsDiscover.cmake]==])\n")
  get_property(multi GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(multi)
    file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/${name}_shtest_$<CONFIG>.cmake" CONTENT "${content}")
    file(WRITE "${script}" "include(\"${CMAKE_CURRENT_BINARY_DIR}/${name}_shtest_\${CTEST_CONFIGURATION_TYPE}.cmake\")\n")
  else()
    file(GENERATE OUTPUT "${script}" CONTENT "${content}")
  endif()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

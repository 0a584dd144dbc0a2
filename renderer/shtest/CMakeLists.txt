target_sources(shadelab_renderer PRIVATE expectation.cpp filter.cpp parse.cpp report.cpp runner.cpp)

# The CMake package that lets another project run .shtest files with the installed binary:
# find_package(shadelab) then shadelab_add_shader_tests(). Lives here because it is this module's
# interface; the executable itself is installed by tools/.
include(CMakePackageConfigHelpers)
set(CMAKE_INSTALL_BINDIR bin)
set(SHADELAB_CMAKE_DIR lib/cmake/shadelab)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/shadelabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/package/shadelabConfig.cmake
  INSTALL_DESTINATION ${SHADELAB_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/shadelabConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/shadelabConfig.cmake ${PROJECT_BINARY_DIR}/package/shadelabConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/ShadelabShaderTests.cmake ${PROJECT_SOURCE_DIR}/cmake/ShadelabShaderTestsDiscover.cmake
  DESTINATION ${SHADELAB_CMAKE_DIR})

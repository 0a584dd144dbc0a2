shadelab_add_gtest(test_shtest test_parse.cpp test_runner.cpp)
target_link_libraries(test_shtest PRIVATE nlohmann_json::nlohmann_json)

# shadelab's own shader code, one ctest test per case (ctest -R fresnel).
include(ShadelabShaderTests)
shadelab_add_shader_tests(shader_unit_tests
  ${PROJECT_SOURCE_DIR}/shaders/common/math.shtest
  ${PROJECT_SOURCE_DIR}/shaders/common/fresnel.shtest
  ${PROJECT_SOURCE_DIR}/shaders/common/microfacet.shtest
  ${PROJECT_SOURCE_DIR}/shaders/common/sampling.shtest
  ENVIRONMENT "MESA_SHADER_CACHE_DIR=${PROJECT_BINARY_DIR}/mesa-shader-cache")

# A failing case must fail its ctest test: registered with WILL_FAIL, so this passes only if it fails.
shadelab_add_shader_tests(shtest_expected_failure data/expected_failure.shtest TEST_PREFIX shtest_expected_failure.
  PROPERTIES WILL_FAIL TRUE)

# Another project uses the installed package: cmake --install into a temporary prefix, then configure
# and ctest a tiny project that calls find_package(shadelab) and shadelab_add_shader_tests().
add_test(NAME shtest_find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCONSUMER=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/find_package -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.cmake)
set_tests_properties(shtest_find_package PROPERTIES TIMEOUT 300 LABELS shtest)

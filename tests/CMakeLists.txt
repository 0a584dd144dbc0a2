find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Where the shared corpus lives; tests read SHADELAB_CORPUS at run time and skip when it is absent.
set(SHADELAB_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "Shared test corpus")

# Helpers every test links: the headless Vulkan fixture with validation on, corpus lookup.
add_library(shadelab_testing STATIC testing/gpu_fixture.cpp testing/corpus.cpp testing/run.cpp)
target_include_directories(shadelab_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shadelab_testing PUBLIC shadelab::renderer GTest::gtest shadelab::warnings)
target_compile_definitions(shadelab_testing PUBLIC SHADELAB_CORPUS_DEFAULT="${SHADELAB_CORPUS_DIR}"
  SHADELAB_BINARY="$<TARGET_FILE:shadelab>")

# shadelab_add_gtest(NAME SOURCES...): one executable, every TEST registered with ctest.
function(shadelab_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE shadelab_testing GTest::gtest_main shadelab::warnings)
  add_dependencies(${name} shadelab)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300
    ENVIRONMENT "MESA_SHADER_CACHE_DIR=${PROJECT_BINARY_DIR}/mesa-shader-cache")
endfunction()

add_subdirectory(vk)
add_subdirectory(shader)
add_subdirectory(scene)
add_subdirectory(brdf)
add_subdirectory(brdf_files)
add_subdirectory(render)
add_subdirectory(image)
add_subdirectory(cli)
add_subdirectory(bench)
add_subdirectory(shtest)
add_subdirectory(scene_render)

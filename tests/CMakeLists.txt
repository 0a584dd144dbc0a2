find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Where the shared corpus lives; tests read SHADELAB_CORPUS at run time and skip when it is absent.
set(SHADELAB_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "Shared test corpus")

# Corpus lookup, for every test (no GPU, no renderer).
add_library(shadelab_testing_corpus STATIC testing/corpus.cpp)
target_include_directories(shadelab_testing_corpus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shadelab_testing_corpus PRIVATE shadelab::warnings)
target_compile_definitions(shadelab_testing_corpus PRIVATE SHADELAB_CORPUS_DEFAULT="${SHADELAB_CORPUS_DIR}")

# The glTF writer of the loader and scene render tests (CPU; the sanitize-loader preset builds it).
add_library(shadelab_testing_gltf STATIC testing/gltf_writer.cpp)
target_include_directories(shadelab_testing_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shadelab_testing_gltf PUBLIC shadelab::scene nlohmann_json::nlohmann_json glm::glm
  PRIVATE shadelab::warnings)

# Helpers the renderer's tests link: the headless Vulkan fixture with validation on, running the
# shadelab binary, corpus lookup, the models and directions of the lighting-model tests.
add_library(shadelab_testing STATIC testing/gpu_fixture.cpp testing/run.cpp testing/directions.cpp testing/models.cpp)
target_include_directories(shadelab_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shadelab_testing PUBLIC shadelab_testing_corpus shadelab::renderer GTest::gtest shadelab::warnings)
target_compile_definitions(shadelab_testing PUBLIC SHADELAB_CORPUS_DEFAULT="${SHADELAB_CORPUS_DIR}"
  SHADELAB_BINARY="$<TARGET_FILE:shadelab>")

# shadelab_add_gtest(NAME [LINK LIBS...] [LABEL LABEL] SOURCES...): one executable, every TEST
# registered with ctest. Without LINK it links shadelab_testing (the whole renderer) and waits for
# the shadelab binary; with LINK it links only LIBS (and gtest), e.g. shadelab::scene and
# shadelab_testing_corpus for tests that need neither the GPU nor the binary. LABEL: a ctest label
# on every test (`loader`: what the sanitize-loader presets run).
function(shadelab_add_gtest name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LABEL" "LINK")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  if(arg_LINK)
    target_link_libraries(${name} PRIVATE ${arg_LINK} GTest::gtest GTest::gtest_main shadelab::warnings)
  else()
    target_link_libraries(${name} PRIVATE shadelab_testing GTest::gtest_main shadelab::warnings)
    add_dependencies(${name} shadelab)
  endif()
  set(properties TIMEOUT 300 ENVIRONMENT "MESA_SHADER_CACHE_DIR=${PROJECT_BINARY_DIR}/mesa-shader-cache")
  if(arg_LABEL)
    list(APPEND properties LABELS ${arg_LABEL})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

add_subdirectory(vk)
add_subdirectory(shader)
add_subdirectory(scene)
add_subdirectory(fuzz)
add_subdirectory(brdf)
add_subdirectory(brdf_files)
add_subdirectory(merl)
add_subdirectory(render)
add_subdirectory(raytrace)
add_subdirectory(image)
add_subdirectory(cli)
add_subdirectory(bench)
add_subdirectory(shtest)
add_subdirectory(scene_render)
add_subdirectory(gallery)
add_subdirectory(plot)
add_subdirectory(tiles)
add_subdirectory(farm)

# The large-scene generator of the loading benchmark (docs/gltf.md, "Large scenes").
add_executable(shadelab_make_large_scene tools/make_large_scene.cpp)
target_link_libraries(shadelab_make_large_scene PRIVATE shadelab_testing_gltf shadelab::warnings)

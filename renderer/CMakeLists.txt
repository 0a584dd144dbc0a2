# Three static libraries, one folder per module; each folder's CMakeLists adds its own sources.
#   shadelab_core      error.cpp: shadelab::Error, checkVk (needs only the Vulkan headers)
#   shadelab_scene     renderer/scene: the Scene, built-in meshes, the glTF loader (no Vulkan, no
#                      glslang, no OpenEXR), so the loader's tests, sanitizer and fuzz builds need
#                      only this
#   shadelab_renderer  everything else; links the two above PUBLIC (shadelab::renderer)
add_library(shadelab_core STATIC error.cpp)
add_library(shadelab::core ALIAS shadelab_core)
target_include_directories(shadelab_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(shadelab_core PRIVATE shadelab::warnings Vulkan::Headers)
# Definitions every shadelab translation unit sees, so glm and vulkan.hpp types are the same
# everywhere. vulkan.hpp: no dispatch loader dance, exceptions on failure, designated initialisers.
target_compile_definitions(shadelab_core PUBLIC VULKAN_HPP_NO_CONSTRUCTORS
  GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)
# Clang 14 cannot compile libstdc++ 12's <source_location>, which error.h includes: give it a
# placeholder (checkVk messages then lack file:line). Only for clang < 15; gcc is unaffected.
target_compile_options(shadelab_core PUBLIC
  "$<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:Clang>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,15>>:SHELL:-include ${PROJECT_SOURCE_DIR}/cmake/source_location_shim.h>")

add_library(shadelab_scene STATIC)
add_library(shadelab::scene ALIAS shadelab_scene)
target_link_libraries(shadelab_scene
  PUBLIC shadelab::core glm::glm
  PRIVATE shadelab::warnings TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_include_directories(shadelab_scene SYSTEM PRIVATE /usr/include/stb)
if(SHADELAB_FUZZ)
  # Coverage for libFuzzer in the loader itself; the sanitizer runtime (SHADELAB_SANITIZE, required
  # with SHADELAB_FUZZ) provides the callbacks in binaries that are not fuzzers.
  target_compile_options(shadelab_scene PRIVATE -fsanitize=fuzzer-no-link)
endif()

add_library(shadelab_renderer STATIC)
add_library(shadelab::renderer ALIAS shadelab_renderer)
target_include_directories(shadelab_renderer PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/shaders>)
target_link_libraries(shadelab_renderer
  PUBLIC shadelab::scene shadelab::core Vulkan::Vulkan glm::glm
  PRIVATE shadelab::warnings glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          SPIRV-Tools-static OpenEXR::OpenEXR nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(shadelab_renderer SYSTEM PRIVATE /usr/include/stb)
target_precompile_headers(shadelab_renderer PUBLIC $<$<COMPILE_LANGUAGE:CXX>:<vulkan/vulkan_raii.hpp$<ANGLE-R>>)

add_subdirectory(vk)
add_subdirectory(shader)
add_subdirectory(scene)
add_subdirectory(brdf)
add_subdirectory(render)
add_subdirectory(image)
add_subdirectory(shtest)
add_subdirectory(bench)
shadelab_embed_shaders(shadelab_renderer ${PROJECT_SOURCE_DIR}/shaders)

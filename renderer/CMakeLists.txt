# Three libraries, one folder per module; each folder's CMakeLists adds its own sources.
#   shadelab_core      error.h: shadelab::Error, and the definitions every target sees (header only)
#   shadelab_scene     renderer/scene: the Scene, built-in meshes, the glTF loader (no Vulkan, no
#                      glslang, no OpenEXR), so the loader's tests, sanitizer and fuzz builds need
#                      only this
#   shadelab_renderer  everything else; links the two above PUBLIC (shadelab::renderer)
add_library(shadelab_core INTERFACE)
add_library(shadelab::core ALIAS shadelab_core)
target_include_directories(shadelab_core INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
# Definitions every shadelab translation unit sees, so glm and vulkan.hpp types are the same
# everywhere. vulkan.hpp: no dispatch loader dance, exceptions on failure, designated initialisers.
target_compile_definitions(shadelab_core INTERFACE VULKAN_HPP_NO_CONSTRUCTORS
  GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)

add_library(shadelab_scene STATIC)
add_library(shadelab::scene ALIAS shadelab_scene)
target_link_libraries(shadelab_scene
  PUBLIC shadelab::core glm::glm
  PRIVATE shadelab::warnings TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json TBB::tbb)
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
          SPIRV-Tools-static OpenEXR::OpenEXR nlohmann_json::nlohmann_json Threads::Threads TBB::tbb ZLIB::ZLIB)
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
add_subdirectory(plot)
shadelab_embed_shaders(shadelab_renderer ${PROJECT_SOURCE_DIR}/shaders)

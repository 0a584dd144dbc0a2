# One static library, one folder per module; each folder's CMakeLists adds its own sources.
add_library(shadelab_renderer STATIC)
add_library(shadelab::renderer ALIAS shadelab_renderer)
target_include_directories(shadelab_renderer PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/shaders>)
target_link_libraries(shadelab_renderer
  PUBLIC Vulkan::Vulkan glm::glm
  PRIVATE shadelab::warnings glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          SPIRV-Tools-static OpenEXR::OpenEXR TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json Threads::Threads)
# vulkan.hpp: no dispatch loader dance, exceptions on failure, designated initialisers.
target_compile_definitions(shadelab_renderer PUBLIC VULKAN_HPP_NO_CONSTRUCTORS
  GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)
target_include_directories(shadelab_renderer SYSTEM PRIVATE /usr/include/stb)
target_precompile_headers(shadelab_renderer PUBLIC $<$<COMPILE_LANGUAGE:CXX>:<vulkan/vulkan_raii.hpp$<ANGLE-R>>)

target_sources(shadelab_renderer PRIVATE error.cpp)
add_subdirectory(vk)
add_subdirectory(shader)
add_subdirectory(scene)
add_subdirectory(brdf)
add_subdirectory(render)
add_subdirectory(image)
add_subdirectory(shtest)
add_subdirectory(bench)
shadelab_embed_shaders(shadelab_renderer ${PROJECT_SOURCE_DIR}/shaders)

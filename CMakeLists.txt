cmake_minimum_required(VERSION 3.25)
project(shadelab VERSION 0.1.0 DESCRIPTION "Lighting-model renderer on Vulkan" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SHADELAB_BUILD_TESTS "Build the test suite" ON)
option(SHADELAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHADELAB_FUZZ "Build the libFuzzer target for the glTF loader (clang, with SHADELAB_SANITIZE)" OFF)
if(SHADELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SHADELAB_FUZZ needs clang: use the sanitize preset (cmake --preset sanitize)")
  endif()
  if(NOT SHADELAB_SANITIZE)
    message(FATAL_ERROR "SHADELAB_FUZZ needs SHADELAB_SANITIZE=ON: use the sanitize preset (cmake --preset sanitize)")
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ShadelabWarnings)
include(ShadelabEmbed)

find_package(Vulkan 1.3 REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(SPIRV-Tools CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(ZLIB REQUIRED)

if(SHADELAB_SANITIZE)
  # No vptr check: Debian builds glslang without RTTI, which that check needs to link.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

# Version and git hash, baked into the binary (EXR headers, bench reports).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE SHADELAB_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHADELAB_GIT_HASH)
  set(SHADELAB_GIT_HASH unknown)
endif()
# A commit or checkout moves HEAD or the branch it names: configure again then, so the hash is the
# built commit's, not the one the tree was first configured at.
execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE SHADELAB_GIT_BRANCH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
foreach(ref HEAD ${SHADELAB_GIT_BRANCH} packed-refs)
  execute_process(COMMAND git rev-parse --path-format=absolute --git-path ${ref} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(path AND EXISTS "${path}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${path}")
  endif()
endforeach()
configure_file(cmake/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/shadelab/version.h @ONLY)

add_subdirectory(renderer)
add_subdirectory(tools)

if(SHADELAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

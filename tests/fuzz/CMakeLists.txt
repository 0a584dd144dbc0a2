# The glTF loader's fuzz target. shadelab_fuzz_replay (any compiler) runs the entry point over the
# corpus and deterministic mutations of it in the normal suite; shadelab_fuzz_gltf (clang with
# -DSHADELAB_FUZZ=ON) is the libFuzzer binary, with a 30 s run registered as a test.
option(SHADELAB_FUZZ "Build the libFuzzer target for the glTF loader (clang only)" OFF)

add_executable(shadelab_fuzz_replay fuzz_gltf.cpp replay_main.cpp)
target_link_libraries(shadelab_fuzz_replay PRIVATE shadelab::renderer shadelab::warnings)
add_test(NAME fuzz_gltf_replay COMMAND shadelab_fuzz_replay ${SHADELAB_CORPUS_DIR}/gltf ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(fuzz_gltf_replay PROPERTIES TIMEOUT 300)

if(SHADELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SHADELAB_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # The loader's sources compiled into the fuzzer itself, so libFuzzer's coverage instruments them.
  set(scene ${PROJECT_SOURCE_DIR}/renderer/scene)
  add_executable(shadelab_fuzz_gltf fuzz_gltf.cpp ${scene}/gltf.cpp ${scene}/gltf_glb.cpp ${scene}/gltf_uri.cpp
    ${scene}/gltf_validate.cpp ${scene}/gltf_accessors.cpp ${scene}/gltf_tinygltf.cpp ${scene}/tangents.cpp
    ${scene}/stb_image_impl.cpp ${scene}/scene.cpp)
  target_include_directories(shadelab_fuzz_gltf PRIVATE ${PROJECT_SOURCE_DIR}/renderer)
  target_include_directories(shadelab_fuzz_gltf SYSTEM PRIVATE /usr/include/stb)
  target_link_libraries(shadelab_fuzz_gltf PRIVATE glm::glm TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
  target_compile_definitions(shadelab_fuzz_gltf PRIVATE GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)
  target_compile_options(shadelab_fuzz_gltf PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/source_location_shim.h -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(shadelab_fuzz_gltf PRIVATE -fsanitize=fuzzer,address,undefined)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
  add_test(NAME fuzz_gltf_short COMMAND shadelab_fuzz_gltf -max_total_time=30 -timeout=10 -rss_limit_mb=2048
    ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus ${SHADELAB_CORPUS_DIR}/gltf ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  set_tests_properties(fuzz_gltf_short PROPERTIES TIMEOUT 120)
endif()

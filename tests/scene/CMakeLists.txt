# The glTF loader's tests: the shared corpus, generated files, hostile files, a 1M-triangle scene.
shadelab_add_gtest(scene_gltf_test gltf_corpus_test.cpp gltf_generated_test.cpp gltf_hostile_test.cpp
  gltf_large_test.cpp gltf_writer.cpp)
target_link_libraries(scene_gltf_test PRIVATE nlohmann_json::nlohmann_json)

# The fuzz target and its replay over the corpus (tests/fuzz); included from here until
# tests/CMakeLists.txt adds it (then delete these lines).
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../fuzz ${CMAKE_CURRENT_BINARY_DIR}/../fuzz)

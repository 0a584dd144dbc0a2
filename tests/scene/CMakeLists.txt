# The glTF loader's tests: the shared corpus, generated files, hostile files, a 1M-triangle scene.
# CPU only: they link the scene library, not the renderer, so the sanitize preset builds them alone.
shadelab_add_gtest(scene_gltf_test gltf_corpus_test.cpp gltf_generated_test.cpp gltf_hostile_test.cpp
  gltf_large_test.cpp
  LINK shadelab::scene shadelab_testing_corpus shadelab_testing_gltf nlohmann_json::nlohmann_json
  LABEL loader)

# The built-in procedural meshes (CPU only).
shadelab_add_gtest(scene_meshes_test meshes_test.cpp LINK shadelab::scene)

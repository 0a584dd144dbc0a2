# The scene module is its own library, shadelab_scene (see renderer/CMakeLists.txt).
target_sources(shadelab_scene PRIVATE scene.cpp meshes.cpp builtin.cpp
  gltf.cpp gltf_glb.cpp gltf_uri.cpp gltf_validate.cpp gltf_image.cpp gltf_accessors.cpp gltf_tinygltf.cpp tangents.cpp stream.cpp stb_image_impl.cpp)

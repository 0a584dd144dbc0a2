target_sources(shadelab_renderer PRIVATE atomic_file.cpp exr.cpp exr_merge.cpp png.cpp)

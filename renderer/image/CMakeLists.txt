target_sources(shadelab_renderer PRIVATE atomic_file.cpp environment.cpp exr.cpp exr_merge.cpp png.cpp)

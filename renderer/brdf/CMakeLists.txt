target_sources(shadelab_renderer PRIVATE model.cpp compat.cpp)

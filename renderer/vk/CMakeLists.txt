target_sources(shadelab_renderer PRIVATE context.cpp resources.cpp)

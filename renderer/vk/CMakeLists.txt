target_sources(shadelab_renderer PRIVATE context.cpp fatal_signal.cpp resources.cpp)

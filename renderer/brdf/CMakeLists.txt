target_sources(shadelab_renderer PRIVATE model.cpp model_glsl.cpp compat.cpp merl.cpp)

target_sources(shadelab_renderer PRIVATE camera.cpp gpu_scene.cpp raster.cpp variant.cpp brdf_eval.cpp)

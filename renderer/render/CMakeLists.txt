target_sources(shadelab_renderer PRIVATE camera.cpp draw_groups.cpp gpu_scene.cpp pipeline_key.cpp raster.cpp variant.cpp brdf_eval.cpp
  bvh.cpp pixel_filter.cpp ray_culling.cpp ray_scene.cpp ray_tracer.cpp aov.cpp loop_report.cpp measured_buffer.cpp
  env_distribution.cpp)

target_sources(shadelab_renderer PRIVATE statistics.cpp report.cpp compare.cpp runner.cpp host_info.cpp bench_scene.cpp)

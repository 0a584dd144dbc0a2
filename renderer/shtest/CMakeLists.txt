target_sources(shadelab_renderer PRIVATE expectation.cpp filter.cpp parse.cpp report.cpp runner.cpp)

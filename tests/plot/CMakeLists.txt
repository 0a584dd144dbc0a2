# brdf plot through the CLI: samples against brdf eval, known shapes, formats, bad input.
shadelab_add_gtest(test_plot test_plot.cpp)
target_include_directories(test_plot SYSTEM PRIVATE /usr/include/stb)

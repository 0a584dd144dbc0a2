# A project outside shadelab that tests its GLSL with the installed shadelab.
cmake_minimum_required(VERSION 3.25)
project(shadelab_consumer NONE)
find_package(shadelab 0.1 REQUIRED)
enable_testing()
shadelab_add_shader_tests(consumer_tests FILES lib.shtest INCLUDE_DIRS include TEST_PREFIX consumer.)

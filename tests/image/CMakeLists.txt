shadelab_add_gtest(test_image test_exr.cpp test_output_writer.cpp test_environment.cpp)
target_include_directories(test_image SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(test_image PRIVATE OpenEXR::OpenEXR)

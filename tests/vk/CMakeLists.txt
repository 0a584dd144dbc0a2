shadelab_add_gtest(test_vk test_context.cpp)

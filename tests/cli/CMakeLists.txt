shadelab_add_gtest(test_cli test_cli.cpp)

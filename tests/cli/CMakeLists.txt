shadelab_add_gtest(test_cli test_cli.cpp test_outputs.cpp test_inputs.cpp test_ray_cli.cpp test_aa_cli.cpp test_degenerate.cpp)
target_link_libraries(test_cli PRIVATE shadelab_testing_gltf)

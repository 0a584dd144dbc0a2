shadelab_add_gtest(test_render test_default_scene.cpp test_shading.cpp test_draw_data.cpp test_readback.cpp test_bake_policy.cpp test_antialias.cpp test_aov.cpp test_streams.cpp
  test_env_distribution.cpp)

find_package(embree 3 CONFIG REQUIRED)
shadelab_add_gtest(test_bvh test_bvh.cpp LINK shadelab::renderer)
shadelab_add_gtest(test_ray_culling test_ray_culling.cpp LINK shadelab::renderer)
# Embree is the independent intersection oracle of the ray tracer's tests (never linked by shadelab).
shadelab_add_gtest(test_ray_tracer test_ray_tracer.cpp test_intersection.cpp)
target_link_libraries(test_ray_tracer PRIVATE embree TBB::tbb)

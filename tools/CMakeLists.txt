add_executable(shadelab main.cpp cmd_render.cpp cmd_devices.cpp cmd_brdfs.cpp)
target_sources(shadelab PRIVATE cmd_info.cpp)
target_sources(shadelab PRIVATE cmd_brdf.cpp cmd_plot.cpp cmd_merge.cpp)
target_sources(shadelab PRIVATE cmd_test.cpp)
target_sources(shadelab PRIVATE cmd_bench.cpp options.cpp)
target_sources(shadelab PRIVATE cmd_farm.cpp slurm_script.cpp frame_sequence.cpp)
target_link_libraries(shadelab PRIVATE shadelab::renderer shadelab::plot shadelab::warnings CLI11::CLI11)
set_target_properties(shadelab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS shadelab RUNTIME DESTINATION bin)

# The bare-driver baselines of shadelab bench's overhead measurements (docs/bench.md).
add_executable(shadelab_bare_loop bare_loop.cpp)
target_link_libraries(shadelab_bare_loop PRIVATE shadelab::renderer shadelab::warnings)
set_target_properties(shadelab_bare_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

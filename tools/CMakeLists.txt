add_executable(shadelab main.cpp cmd_render.cpp cmd_devices.cpp cmd_brdfs.cpp)
target_link_libraries(shadelab PRIVATE shadelab::renderer shadelab::warnings CLI11::CLI11)
set_target_properties(shadelab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS shadelab RUNTIME DESTINATION bin)

# brdf plot's figures: its own library, so PLplot links only into the binary that draws them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
add_library(shadelab_plot STATIC plot_data.cpp plot_figure.cpp)
add_library(shadelab::plot ALIAS shadelab_plot)
target_link_libraries(shadelab_plot PUBLIC shadelab::renderer PRIVATE shadelab::warnings PkgConfig::PLPLOT)

# Warnings for shadelab's own targets only (third-party headers are included as SYSTEM).
add_library(shadelab_warnings INTERFACE)
add_library(shadelab::warnings ALIAS shadelab_warnings)
target_compile_options(shadelab_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
